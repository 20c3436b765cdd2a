"""A tiny process pool for independent jobs (demonstrations, figures) on a few cores.

Results come back in input order, so what is computed does not depend on the worker count.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
from concurrent.futures import ProcessPoolExecutor
from functools import partial
from typing import Any, Callable, Iterable, TypeVar

T = TypeVar("T")
R = TypeVar("R")


def die_with_parent(then: Callable[[], None] | None = None) -> None:
    """Worker initializer: ask Linux to SIGKILL this worker when its parent dies (a killed run leaves
    no orphans behind), then run ``then``."""
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):
            pass
    if then is not None:
        then()


def default_workers() -> int:
    return max(1, min(2, os.cpu_count() or 1))


def parallel_map(fn: Callable[[T], R], items: Iterable[T], workers: int | None = None,
                 progress: Callable[[int, int], None] | None = None) -> list[R]:
    """``[fn(x) for x in items]``, in ``workers`` forked processes when that can help.

    Forking (not spawning) keeps start-up to milliseconds; it is used only on Linux and only for
    pure computations that hold no OpenGL context. With one worker or one item it runs inline, and
    so it does in a daemonic process (a pool's worker), which may not have children.
    """
    items = list(items)
    workers = default_workers() if workers is None else workers
    if multiprocessing.current_process().daemon:
        workers = 1
    out: list[R] = []
    if workers <= 1 or len(items) <= 1 or "fork" not in multiprocessing.get_all_start_methods():
        results: Iterable[R] = map(fn, items)
        pool = None
    else:
        pool = ProcessPoolExecutor(max_workers=min(workers, len(items)), mp_context=multiprocessing.get_context("fork"),
                                   initializer=die_with_parent)
        results = pool.map(fn, items)
    try:
        for r in results:
            out.append(r)
            if progress:
                progress(len(out), len(items))
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)
    return out


def call(job: tuple[Callable[..., Any], tuple, dict]) -> Any:
    """Run one (function, args, kwargs) job: for parallel_map over heterogeneous calls."""
    fn, args, kwargs = job
    return fn(*args, **kwargs)


def warm_pool(workers: int | None = None, initializer: Callable[[], None] | None = None) -> ProcessPoolExecutor | None:
    """Fork ``workers`` processes now and run ``initializer`` in each (e.g. import matplotlib) while the
    caller works on; submit to it later with ``pool.map``. None where forking is unavailable."""
    workers = default_workers() if workers is None else workers
    if workers <= 1 or "fork" not in multiprocessing.get_all_start_methods():
        return None
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("fork"),
                               initializer=partial(die_with_parent, initializer))
    for i in range(workers):  # fork the workers now (the pool forks lazily); do not wait for them
        pool.submit(_noop, i)
    return pool


def _noop(_: int) -> None:
    return None
