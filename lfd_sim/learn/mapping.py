"""How the numerics run independent jobs without knowing about processes: a map function from the caller.

The learning layer never starts a process pool; a caller that wants the DTW pairs or the GP columns in
parallel passes a map function (for instance :func:`functools.partial` of
:func:`lfd_sim.core.parallel.parallel_map`). The jobs are independent and come back in input order,
so the result is the same whichever map runs them.
"""

from __future__ import annotations

from typing import Any, Callable, Iterable

MapFn = Callable[[Callable[[Any], Any], list], Iterable[Any]]


def map_in_order(map_fn: MapFn | None, fn: Callable[[Any], Any], jobs: list) -> list:
    """``[fn(j) for j in jobs]`` through ``map_fn`` (None: the built-in ``map``)."""
    return list(map(fn, jobs) if map_fn is None else map_fn(fn, jobs))
