"""The experiments' figures, drawn by a server process that loads matplotlib while the experiment runs.

A command pays about 0.4 s of CPU to import matplotlib. :class:`FigureServer` forks at once, before the
command imports MuJoCo, SciPy and the learning code, and loads matplotlib and :mod:`lfd_sim.viz.plots` in
the other core's idle time; each figure is then drawn in a fork of the server as soon as its data
exist (:meth:`FigureServer.draw`), side by side with the rest of the run. So that the server never
needs those heavy modules, a figure's inputs travel as plain values (:func:`plain`).

This module imports no third-party package at import time: it is safe to load first.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path
from types import SimpleNamespace
from typing import Any

from lfd_sim.core.parallel import ForkServer

_SCALARS = (str, bytes, int, float, bool, complex, type(None), Path)


def plain(obj: Any) -> Any:
    """A copy of ``obj`` built only of builtins, paths and NumPy arrays, with the same attribute access.

    Dataclasses and named tuples become :class:`types.SimpleNamespace` holding their fields and their
    properties (evaluated now); mappings become dicts; lists and tuples are copied with plain contents. Unpickling the
    result imports nothing but NumPy, whatever modules defined the original classes. Methods are
    not carried: pass their results instead.

    Raises:
        TypeError: an object of another kind (say, a MuJoCo model), which has no plain form.
    """
    if isinstance(obj, _SCALARS):
        return obj
    if type(obj).__module__.split(".")[0] == "numpy":  # arrays and NumPy scalars pickle by value
        return obj
    if isinstance(obj, Mapping):  # dicts, and read-only views of them
        return {k: plain(v) for k, v in obj.items()}
    if isinstance(obj, SimpleNamespace):
        return SimpleNamespace(**{k: plain(v) for k, v in vars(obj).items()})
    if isinstance(obj, (list, tuple)) and not hasattr(obj, "_fields"):
        return type(obj)(plain(v) for v in obj)
    if hasattr(obj, "_asdict"):
        fields = dict(obj._asdict())
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        fields = {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}
    else:
        raise TypeError(f"plain: a {type(obj).__module__}.{type(obj).__qualname__} has no plain form; "
                        "pass its arrays instead")
    for cls in type(obj).__mro__:
        for name, member in vars(cls).items():
            if isinstance(member, property) and name not in fields:
                fields[name] = getattr(obj, name)
    return SimpleNamespace(**{k: plain(v) for k, v in fields.items()})


def _load() -> None:
    """The server's preparation: matplotlib and the figures."""
    import lfd_sim.viz.plots  # noqa: F401


def _draw(name: str, *args: Any) -> Path:
    from lfd_sim.viz import plots  # matplotlib in the figure process only (0.3 s of start-up)

    return getattr(plots, name)(*args)


class FigureServer:
    """Draws :mod:`lfd_sim.viz.plots` figures in forks of a process that has matplotlib loaded.

    Start it first thing in a command (it forks at once); :meth:`draw` starts a figure, :meth:`results`
    waits for all of them and returns their paths in order. Without ``fork`` (not Linux) the figures
    are drawn in this process, in :meth:`results`. Use as a context manager, or call :meth:`close`.
    """

    def __init__(self) -> None:
        self._server = ForkServer(initializer=_load)

    def draw(self, name: str, *args: Any) -> None:
        """Start ``lfd_sim.viz.plots.<name>(*args)``; the arguments are sent as :func:`plain` copies."""
        self._server.submit(_draw, name, *(plain(a) for a in args))

    def results(self) -> list[Path]:
        """Wait for every figure started so far; their paths in the order they were started."""
        return self._server.results()

    def close(self) -> None:
        self._server.close()

    def __enter__(self) -> FigureServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
