"""How often each teacher profile's demonstrations succeed on a task: the teacher tables of the task pages.

A profiled teacher keeps its failed demonstrations out of the set and counts them
(:func:`lfd_sim.teach.operator.profiled`); the scripted (proficient) teacher keeps every demonstration and
its outcome says whether it succeeded. One row per (profile, seed), from the demonstrations file's own
metadata.
"""

from __future__ import annotations

from collections import Counter
from typing import Any, Callable

from lfd_sim import tasks as task_registry
from lfd_sim.core.errors import InputError
from lfd_sim.core.versions import versions
from lfd_sim.teach.profiles import NAMES

PROFILES = ("proficient", "okay", "worse", "mixed")


def _why(entry: dict[str, Any]) -> str:
    """A discarded demonstration's reason, in a word or two."""
    if "unreachable" in entry:
        return "unreachable"
    outcome = entry.get("outcome", {})
    named = [k.replace("_", " ") for k, v in outcome.items() if v is True and k not in ("success", "lifted")]
    return named[0] if named else "failed"


def teacher_row(task_name: str, profile: str, n: int, seed: int, workers: int | None = None,
                progress: Callable[[int, int], None] | None = None) -> dict[str, Any]:
    """``n`` demonstrations of ``task_name`` by ``profile``'s teacher from ``seed``: kept, tries, why the
    discarded ones failed (a profiled teacher) or how many succeeded (the scripted one)."""
    if profile not in NAMES:
        raise InputError(f"profile {profile!r}: expected one of {list(NAMES)}")
    if n < 1:
        raise InputError(f"demonstrations: expected >= 1, got {n}")
    task = task_registry.get(task_name)
    options: dict[str, Any] = {} if profile == "proficient" else {"profile": profile}
    if workers is not None:
        options["workers"] = workers
    demos = task.demonstrations(n, seed=seed, progress=progress, **options)
    meta = demos.teacher
    if not meta:  # the scripted teacher keeps every demonstration
        ok = sum(bool(d.outcome.get("success")) for d in demos.demos)
        return {"profile": profile, "seed": seed, "kept": n, "tries": n, "succeeded": ok, "discarded": {}}
    return {"profile": profile, "seed": seed, "kept": n, "tries": int(meta["attempts"]), "succeeded": n,
            "discarded": dict(Counter(_why(e) for e in meta["discarded"]))}


def run_teachers(task_name: str, counts: dict[str, int], seeds: tuple[int, ...] = (0,), workers: int | None = None,
                 log: Callable[[str], None] = print) -> dict[str, Any]:
    """One :func:`teacher_row` per profile in ``counts`` (profile -> n) and seed; JSON-ready, with the build."""
    rows = []
    for profile, n in counts.items():
        for seed in seeds:
            log(f"[teachers] {task_name}: {profile}, seed {seed}, {n} demonstrations")
            rows.append(teacher_row(task_name, profile, n, seed, workers))
    return {"task": task_name, "rows": rows, "versions": versions()}


def markdown(found: dict[str, Any]) -> str:
    """The teacher table: per profile and seed, kept of tries and why the others were discarded."""
    lines = [f"Teachers of {found['task']}: demonstrations kept of tries (a profiled teacher keeps its failures "
             "out of the set; the scripted one keeps every demonstration).", "",
             "| teacher | seed | kept of tries | success | discarded |", "|---|---|---|---|---|"]
    for r in found["rows"]:
        why = ", ".join(f"{k} {v}" for k, v in sorted(r["discarded"].items(), key=lambda kv: -kv[1])) or "-"
        rate = r["succeeded"] / r["tries"]
        lines.append(f"| {r['profile']} | {r['seed']} | {r['kept']} of {r['tries']} | {100 * rate:.0f}% | {why} |")
    return "\n".join(lines) + "\n"
