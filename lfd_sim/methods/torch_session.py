"""Torch for the learners (:mod:`lfd_sim.methods.bc`, :mod:`lfd_sim.methods.lerobot_policies`): seeded,
deterministic, on one CPU thread, the host process's torch state restored after; and triton kept away
from Mesa's EGL. torch is imported inside each function: it is an optional extra, and this module must
import without it."""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator


def hide_triton_beside_mesa() -> None:
    """Keep torch from importing triton where MuJoCo renders through Mesa (``MUJOCO_GL`` egl or osmesa).

    dm_control opens its EGL display when it is imported, and triton's compiled LLVM (``triton._C``),
    which torchvision's import pulls in through torch, then segfaults on loading beside Mesa's llvmpipe
    (measured with torch 2.14.1 and triton in robomimic's venv: ``import lfd_sim.envs; import torchvision``
    crashes; imported before MuJoCo, or without triton, it does not). Training here runs on the CPU and
    never uses triton (the GPU kernel compiler), so, if triton is not imported yet, ``import triton`` is
    made to fail for this process (``sys.modules["triton"] = None``), which torch treats as triton absent."""
    if os.environ.get("MUJOCO_GL", "").strip().lower() in ("egl", "osmesa") and "triton" not in sys.modules:
        sys.modules["triton"] = None  # type: ignore[assignment]


@contextlib.contextmanager
def one_thread() -> Iterator[None]:
    """Torch on one CPU thread, the host's thread count restored after."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(threads)


@contextlib.contextmanager
def torch_session(seed: int) -> Iterator[None]:
    """Torch seeded with ``seed`` on one deterministic CPU thread; the host's torch state restored after."""
    import torch

    deterministic = torch.are_deterministic_algorithms_enabled()
    with torch.random.fork_rng(devices=[]), one_thread():
        torch.manual_seed(seed)
        torch.use_deterministic_algorithms(True)
        try:
            yield
        finally:
            torch.use_deterministic_algorithms(deterministic)


__all__ = ["hide_triton_beside_mesa", "one_thread", "torch_session"]
