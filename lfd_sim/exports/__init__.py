"""Dataset formats of the field, by name: ``export(demos, format, path)`` and ``import_(format, path)``.

FORMATS: "robomimic" (one HDF5 file, :mod:`lfd_sim.exports.robomimic`), "lerobot" (a LeRobot v3.0 folder,
:mod:`lfd_sim.exports.lerobot`). h5py and pyarrow are the optional extra ``[export]``. Either format can
carry camera images beside the state (``cameras``: robomimic's ``obs/<camera>_image``, LeRobot's
``observation.images.<camera>``), rendered while each demonstration is replayed.
"""

from __future__ import annotations

import importlib
import os
from pathlib import Path

from lfd_sim.core.errors import InputError
from lfd_sim.data.demofile import DemonstrationSet

FORMATS: dict[str, str] = {"robomimic": "lfd_sim.exports.robomimic", "lerobot": "lfd_sim.exports.lerobot"}


def _module(fmt: str):  # noqa: ANN202
    if fmt not in FORMATS:
        raise InputError(f"format {fmt!r}: expected one of {list(FORMATS)}")
    return importlib.import_module(FORMATS[fmt])


def export(demos: DemonstrationSet, fmt: str, path: str | os.PathLike[str], cameras: tuple[str, ...] = (),
           image_size: int | tuple[int, int] = 84) -> Path:
    """Write ``demos`` in the format ``fmt`` to ``path`` (a file or a folder, as the format is), with the
    images of ``cameras`` (default none; say ``("agentview", "wrist")``) at ``image_size`` pixels (an
    integer for square images, or (height, width)). A camera the scene lacks is the environment's
    :class:`~lfd_sim.core.errors.ModelError` listing the scene's cameras; nothing is written then."""
    return getattr(_module(fmt), f"export_{fmt}")(demos, path, cameras=cameras, image_size=image_size)


def import_(fmt: str, path: str | os.PathLike[str]) -> DemonstrationSet:
    """Read the demonstrations an :func:`export` in ``fmt`` wrote to ``path``, bit for bit."""
    return getattr(_module(fmt), f"import_{fmt}")(path)
