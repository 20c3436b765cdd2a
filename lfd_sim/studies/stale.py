"""Which results pages this build makes stale: each page's numbers against the build that made them.

A results page declares where its numbers come from in an HTML comment, one line, anywhere in the page::
    <!-- results: docs/figures/data_efficiency.json docs/figures/data_efficiency_pick_place.json -->

each path relative to the repository, a JSON file that a study wrote with its ``versions``
(:func:`lfd_sim.core.versions.versions`: ``summary.json``, ``data_efficiency.json``, ...). A page is
**current** when every source was measured on this build: the same lfd_sim version, MuJoCo, dm_control,
numpy and scipy as this environment or as one of the checkout's tested sets (``constraints*.txt``: the
environment with LeRobot pins numpy and scipy of its own), and the same scenes (the hash of each scene
its task plays, includes expanded). A source
written before the scenes' hashes were recorded is checked against the scenes at its commit
(``lfd_sim_source``, read with ``git show`` where the checkout has git). A page is **stale** when a source
differs (each difference named), and **unchecked** when it names no source or a source records no build:
its numbers cannot be tied to any build. Between ``<!-- build -->`` and ``<!-- /build -->`` a page
carries the build line that :func:`build_line` writes (``lfd-sim stale --write``).
"""

from __future__ import annotations

import json
import posixpath
import re
import subprocess
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path, PurePosixPath
from typing import Any

from lfd_sim.core.versions import SCENE_FILES, expand, scene_hash, versions
from lfd_sim import tasks as registry
from lfd_sim.core.cli import atomic_write_text

SOURCES = re.compile(r"<!--\s*results:\s*(?P<paths>[^>]*?)\s*-->")
BUILD = re.compile(r"<!-- build -->.*?<!-- /build -->", re.S)
CHECKED = ("lfd_sim", "mujoco", "dm_control", "numpy", "scipy")
PAGES = ("README.md", "docs/results/*.md", "docs/tasks/index.md", "lfd_sim/tasks/*/page.md",  # a task's page: in its package
         "docs/topics/conditions.md")


@dataclass
class Page:
    """A results page's verdict: ``state`` "current", "stale" or "unchecked", with the reasons and its
    sources' builds (path -> versions, or None where the source records none)."""

    path: str
    state: str
    reasons: list[str] = field(default_factory=list)
    sources: dict[str, dict[str, Any] | None] = field(default_factory=dict)


def _git(root: Path, *args: str) -> bytes | None:
    try:
        out = subprocess.run(["git", "-C", str(root), *args], capture_output=True, timeout=30, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout if out.returncode == 0 else None


def scenes_at(root: Path, commit: str) -> dict[str, str] | None:
    """The scenes' hashes (as :func:`lfd_sim.core.versions.scenes`) at ``commit`` of the checkout
    ``root``, from where a scene lay then: ``lfd_sim/assets/`` and (since the move) ``lfd_sim/tasks/*/``;
    None without git, without that commit or without scenes in it."""
    names = _git(root, "ls-tree", "-r", "--name-only", commit, "--", "lfd_sim/assets", "lfd_sim/tasks")
    if names is None:
        return None
    files = [f for f in map(PurePosixPath, names.decode().split()) if any(f.match(f"lfd_sim/{p}") for p in SCENE_FILES)]

    def read(folder: PurePosixPath, name: str) -> bytes:  # an include is relative to the main file's folder
        return _git(root, "show", f"{commit}:{posixpath.normpath(folder / name)}") or b""  # git show takes no ".."

    return {f.stem: scene_hash(expand(f.name, partial(read, f.parent))) for f in files} or None


def _tasks_of(data: Any) -> list[str]:
    """The tasks a source's numbers are of: its ``task``, or a suite's tasks; [] where it names none."""
    if isinstance(data, dict):
        if isinstance(data.get("task"), str):
            return [data["task"]]
        if isinstance(data.get("tasks"), dict):
            return list(data["tasks"])
        if isinstance(data.get("tasks"), list):
            return [t for t in data["tasks"] if isinstance(t, str)]
    return []


def _scenes_for(tasks: list[str]) -> list[str] | None:
    """The scenes these tasks play; None (all scenes) where a task is unknown or none is named."""

    try:
        return sorted({registry.get(t).scene for t in tasks}) if tasks else None
    except Exception:  # noqa: BLE001  (a task renamed since: check every scene)
        return None


def _builds(data: Any) -> list[dict[str, Any]]:
    """The builds a source records: its top-level ``versions``, or else every ``versions`` nested in it
    (a factor study's points, a suite's tasks), distinct ones once."""
    if isinstance(data, dict) and isinstance(data.get("versions"), dict):
        return [data["versions"]]
    found: list[dict[str, Any]] = []

    def walk(x: Any) -> None:
        if isinstance(x, dict):
            for k, v in x.items():
                if k == "versions" and isinstance(v, dict):
                    if v not in found:
                        found.append(v)
                else:
                    walk(v)
        elif isinstance(x, list):
            for v in x:
                walk(v)

    walk(data)
    return found


def tested_sets(root: Path, now: dict[str, Any]) -> list[dict[str, Any]]:
    """This build's package sets: ``now`` and, for each ``constraints*.txt`` of ``root``, ``now`` with that
    file's pins of the checked packages (``numpy==2.2.6``; dm-control spelled either way)."""
    sets = [now]
    for path in sorted(root.glob("constraints*.txt")):
        pins = {}
        for line in path.read_text().splitlines():
            name, sep, version = line.split("#", 1)[0].strip().partition("==")
            key = name.strip().lower().replace("-", "_")
            if sep and key in CHECKED:
                pins[key] = version.strip()
        if pins:
            sets.append({**now, **pins})
    return sets


def _differences(built: dict[str, Any], sets: list[dict[str, Any]], rel: str) -> list[str]:
    """What of ``built``'s checked versions differs from this build: none where it matches one of
    ``sets``, else each difference from the first (this environment)."""
    if any(all(built.get(k) == s.get(k) for k in CHECKED) for s in sets):
        return []
    return [f"{rel}: {k} {built.get(k)} -> {sets[0].get(k)}" for k in CHECKED if built.get(k) != sets[0].get(k)]


def check_source(root: Path, rel: str, now: dict[str, Any],
                 sets: list[dict[str, Any]] | None = None) -> tuple[str, list[str], dict[str, Any] | None]:
    """("current" | "stale" | "unchecked", reasons, the source's (first) build) of one source file;
    ``sets``: :func:`tested_sets` of ``root`` (read here if not given)."""
    path = root / rel
    if not path.is_file():
        return "unchecked", [f"{rel}: no such file"], None
    try:
        data = json.loads(path.read_text())
    except ValueError as exc:
        return "unchecked", [f"{rel}: not JSON ({exc})"], None
    builds = _builds(data)
    if not builds:
        return "unchecked", [f"{rel}: records no build (no 'versions')"], None
    changed: list[str] = []  # what differs from this build: the source is stale
    unreadable: list[str] = []  # builds whose scenes cannot be known: the source is unchecked
    wanted = _scenes_for(_tasks_of(data)) or sorted(now["scenes"])
    scenes_then: dict[str, dict[str, str] | None] = {}  # commit -> its scenes (a study's points share one)
    sets = tested_sets(root, now) if sets is None else sets
    for built in builds:
        changed += _differences(built, sets, rel)
        then = built.get("scenes")
        commit = str(built.get("lfd_sim_source") or "").removesuffix("-dirty")
        if then is None and commit:
            if commit not in scenes_then:
                scenes_then[commit] = scenes_at(root, commit)
            then = scenes_then[commit]
        if then is None:
            unreadable.append(f"{rel}: records no scene hashes and its commit cannot be read")
            continue
        changed += [f"{rel}: scene {s} changed ({then.get(s)} -> {now['scenes'].get(s)}, since "
                    f"{built.get('lfd_sim_source')})" for s in wanted if then.get(s) != now["scenes"].get(s)]
    reasons = list(dict.fromkeys(changed + unreadable))
    state = "stale" if changed else "unchecked" if unreadable else "current"
    return state, reasons, builds[0]


def check_page(root: Path, rel: str, now: dict[str, Any] | None = None) -> Page:
    """The verdict on the page ``rel`` (relative to ``root``)."""
    now = now or versions()
    text = (root / rel).read_text()
    sources = [p for m in SOURCES.finditer(text) for p in m.group("paths").split()]
    if not sources:
        return Page(rel, "unchecked", ["names no source (no '<!-- results: FILE ... -->' line)"])
    page = Page(rel, "current")
    sets = tested_sets(root, now)  # the constraints files read once for the page's sources
    for src in sources:
        state, reasons, built = check_source(root, src, now, sets)
        page.sources[src] = built
        page.reasons += reasons
        if state == "stale" or (state == "unchecked" and page.state == "current"):
            page.state = state if page.state != "stale" else "stale"
    return page


def pages(root: Path) -> list[str]:
    """The pages that carry results: the README, docs/results/, the suite's page and each task's own (its
    package's ``page.md``, which the site's docs/tasks/ includes) that names its sources: a task's page
    that quotes no measured number (the figure eight's, which links its results pages) is not one."""
    found = {p for pattern in PAGES for p in root.glob(pattern)}
    return sorted(str(p.relative_to(root)) for p in found
                  if p.name != "page.md" or SOURCES.search(p.read_text()) is not None)


def build_line(page: Page) -> str:
    """The page's build, from its sources' own ``versions``, and its state against this build."""
    if not page.sources:
        return ("<!-- build -->\n**Build of these numbers** (`lfd-sim stale`): not recorded. This page names no "
                "results file that records the build its numbers were measured on; read them as of the commands "
                "and commits it quotes, and rerun those to measure them on this build.\n<!-- /build -->")
    parts = []
    for src, v in page.sources.items():
        if v is None:
            parts.append(f"`{src}`: no build recorded")
            continue
        parts.append(f"`{src}`: lfd_sim {v.get('lfd_sim')} (source {v.get('lfd_sim_source')}), MuJoCo {v.get('mujoco')}, "
                     f"numpy {v.get('numpy')}, scipy {v.get('scipy')}")
    state = {"current": "current with this build", "stale": "stale against this build: " + "; ".join(page.reasons),
             "unchecked": "not checked: " + "; ".join(page.reasons)}[page.state]
    return "<!-- build -->\n**Build of these numbers** (`lfd-sim stale`): " + "; ".join(parts) + f". {state.capitalize()}.\n<!-- /build -->"


def write_build_line(root: Path, page: Page) -> bool:
    """Replace the page's ``<!-- build -->`` block with :func:`build_line` (atomically); False where the
    page has no such block (nothing written)."""

    path = root / page.path
    text = path.read_text()
    if not BUILD.search(text):
        return False
    new = BUILD.sub(lambda m: build_line(page), text, count=1)
    if new != text:
        atomic_write_text(path, new)
    return True
