"""The build that made a result: the versions of everything that changes a trial bit for bit.

A success rate is a statement about a method under a simulator build: MuJoCo 4.0.1 and 4.1.0 gave
different tables from the same code. :func:`versions` is written next to every result
(``summary.json["versions"]``, ``metrics.json["versions"]``), and a resumed evaluation refuses to mix
records of two builds (:func:`differences`).
"""

from __future__ import annotations

import hashlib
import platform
import re
import subprocess
import sys
from functools import lru_cache
from importlib import metadata
from pathlib import Path
from typing import Any, Callable

VERSION = "0.1.0"  # lfd_sim's own (``lfd_sim.__version__``; pyproject.toml's, kept equal by tests/test_package.py)

# distributions whose version changes a trial's numbers (the physics, the numerics, the environments)
PACKAGES = ("mujoco", "dm_control", "numpy", "scipy")
# what a resumed run must share with the run it continues (the platform may differ: same numbers)
SAME_BUILD = ("lfd_sim", "mujoco", "numpy", "scipy", "scenes")


def _version(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def _source() -> str | None:
    """``git describe --always --dirty`` of the checkout lfd_sim runs from, None for an installed wheel."""
    root = Path(__file__).resolve().parents[2]
    if not (root / ".git").exists():
        return None
    try:
        out = subprocess.run(["git", "-C", str(root), "describe", "--always", "--dirty", "--abbrev=12"],
                             capture_output=True, text=True, timeout=10, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None


INCLUDE = re.compile(rb'<include\s+file="([^"]+)"\s*/>')
NOT_PHYSICS = re.compile(rb"<!--.*?-->|<camera\b[^>]*/>", re.S)  # comments and cameras change no trial


def expand(name: str, read: Callable[[str], bytes], seen: tuple[str, ...] = ()) -> bytes:
    """The MJCF file ``name`` (``read(name)`` gives its bytes) with every ``<include file=...>`` replaced by
    that file's, recursively. ``read`` resolves each name against the main file's folder, as MuJoCo does
    for every include, nested ones too."""
    if name in seen:
        raise ValueError(f"{name}: includes itself through {list(seen)}")
    return INCLUDE.sub(lambda m: expand(m.group(1).decode(), read, (*seen, name)), read(name))


def scene_hash(expanded: bytes) -> str:
    """The first 12 hex digits of the SHA-256 of an expanded MJCF without its comments and cameras, its
    white space collapsed (a camera, like a comment or an indent, changes no trial: adding one for the
    image observations keeps the hash)."""
    return hashlib.sha256(re.sub(rb"\s+", b" ", NOT_PHYSICS.sub(b"", expanded)).strip()).hexdigest()[:12]


SCENE_FILES = ("assets/*.xml", "tasks/*/*.xml")  # the shipped MJCF files, relative to the package lfd_sim


@lru_cache(maxsize=1)
def scenes() -> dict[str, str]:
    """Each shipped scene (:data:`SCENE_FILES`: ``lfd_sim/assets/*.xml`` and a task's ``lfd_sim/tasks/*/*.xml``,
    by stem) -> :func:`scene_hash` of its MJCF with the included files expanded: a change to a scene, or to
    a file it includes (the arm), changes its hash. No MuJoCo needed."""
    from importlib import resources

    package = Path(str(resources.files("lfd_sim")))
    files = sorted((p for pattern in SCENE_FILES for p in package.glob(pattern)), key=lambda p: p.stem)
    return {p.stem: scene_hash(expand(p.name, lambda n, folder=p.parent: (folder / n).read_bytes())) for p in files}


@lru_cache(maxsize=1)
def versions() -> dict[str, Any]:
    """lfd_sim (its version and, in a git checkout, the commit), MuJoCo, dm_control, numpy, scipy, the
    scenes' hashes (:func:`scenes`), Python and the platform, as a JSON-ready dict (computed once per
    process)."""
    out: dict[str, Any] = {"lfd_sim": VERSION, "lfd_sim_source": _source()}
    for dist in PACKAGES:
        out[dist] = _version(dist)
    out["scenes"] = scenes()
    out["python"] = platform.python_version()
    out["implementation"] = sys.implementation.name
    out["platform"] = platform.platform()
    out["machine"] = platform.machine()
    return out


def differences(before: dict[str, Any], now: dict[str, Any]) -> dict[str, tuple[Any, Any]]:
    """The :data:`SAME_BUILD` entries that differ between two :func:`versions` (was, now)."""
    return {k: (before.get(k), now.get(k)) for k in SAME_BUILD if before.get(k) != now.get(k)}
