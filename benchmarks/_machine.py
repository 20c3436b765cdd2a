"""What the benchmarks share: the machine they ran on (for the results files) and a best-of-N timer."""

from __future__ import annotations

import platform
import time
from pathlib import Path
from typing import Callable


def cpu_model() -> str:
    """The CPU's model name from /proc/cpuinfo (Linux), else what platform knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def best_time(fn: Callable[[], object], repeats: int, warmup: bool = False) -> tuple[float, object]:
    """Best wall time [s] of ``repeats`` (at least one) calls of ``fn``, after one untimed call if
    ``warmup``; and the last result."""
    out = fn() if warmup else None
    best = float("inf")
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out
