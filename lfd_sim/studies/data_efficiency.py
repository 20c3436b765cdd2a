"""How much data each method needs: success against the number of demonstrations, over demonstration sets.

For each level and each demonstration set k (the harness's teacher seed for set k,
:func:`lfd_sim.eval.harness.set_seed`), the level's teacher records ``max(counts)`` demonstrations once,
and the set of n demonstrations is its first n: the sets are nested, so a curve says what more
demonstrations from the same operator add, not what another draw of them does. (A profiled teacher
retries a failed slot with a seed that depends on the set's size, so the first n of 200 need not be the
n that ``task.demonstrations(n, seed)`` records alone; the file says which it is, ``subset_of``.)

The trial placements of set k are the same at every n: ``trials`` drawn by the task
(:meth:`~lfd_sim.tasks.base.Task.conditions`) under the novelty rule
(:data:`~lfd_sim.tasks.grasp_empty.scene.NOVELTY_DEMOS`) with n the study's smallest count: new to set k's first
``min(counts[0], NOVELTY_DEMOS)`` demonstrations, which every n holds (its first one for the default
counts). At larger n a placement may lie among demonstrated ones, as it would in use.

Each (level, n, method, set) is one *group*: the method learns once (timed: ``learn_s``) and plays the
set's placements (each trial timed: ``wall_time_s``). Records go to ``out/<level>/n<NNN>/trials.jsonl``
(the harness's :class:`~lfd_sim.eval.harness.TrialStore`), so a rerun resumes; groups run on
``workers`` spawned processes and give the same records whatever their number.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable, NamedTuple

import numpy as np

from lfd_sim import methods as method_registry
from lfd_sim import tasks as task_registry
from lfd_sim.core.errors import InputError
from lfd_sim.stats.clustered import MIN_SETS_FOR_INTERVAL, cmh_test  # noqa: F401  (re-exported: the study's tables use it)
from lfd_sim.tasks.conditions import Level
from lfd_sim.core.parallel import run_as_completed
from lfd_sim.core.cli import Progress
from lfd_sim.core.versions import versions
from lfd_sim.data.demofile import load_demonstrations, save_demonstrations
from lfd_sim.eval.harness import TrialStore, set_seed
from lfd_sim.eval.report import method_summary
from lfd_sim.eval.trials import play_trial, policy_for
from lfd_sim.studies.sweeps import subset
from lfd_sim.viz.sweep_plots import plot_data_efficiency

COUNTS = (1, 3, 10, 30, 100, 200)  # log-spaced from 1 to 200 (about half a decade apart)
METHODS = ("full", "task-only", "gmr", "examples.dmp:learn", "bc", "bc-rnn")
MAX_COUNT = 1000


@dataclass(frozen=True)
class Study:
    """One data-efficiency study: ``task`` (a registered task with objects on the table), ``methods``
    (registered names or ``module:function``), ``counts`` (numbers of demonstrations, increasing),
    ``levels``, ``demo_sets`` K, ``trials`` placements per set, the master ``seed``."""

    task: str = task_registry.DEFAULT
    methods: tuple[str, ...] = METHODS
    counts: tuple[int, ...] = COUNTS
    levels: tuple[Level, ...] = ()
    demo_sets: int = 3
    trials: int = 5
    seed: int = 0

    def __post_init__(self) -> None:
        task = task_registry.get(self.task)
        if task.trial_demonstrations or not task.objects:
            raise InputError(f"task {self.task!r}: its trials record their own demonstrations; the data-efficiency "
                             f"study needs a task whose trials share a set (one of "
                             f"{[n for n in task_registry.names() if not task_registry.get(n).trial_demonstrations]})")
        for m in self.methods:
            method_registry.get(m)
        counts = list(self.counts)
        if not counts or counts != sorted(set(counts)) or counts[0] < 1 or counts[-1] > MAX_COUNT:
            raise InputError(f"counts {counts}: expected increasing numbers of demonstrations in [1, {MAX_COUNT}]")
        if not self.levels:
            raise InputError("levels: expected at least one level")
        if self.demo_sets < 1 or self.trials < 1 or self.seed < 0:
            raise InputError(f"expected demo_sets >= 1, trials >= 1, seed >= 0; got {self.demo_sets}, {self.trials}, "
                             f"{self.seed}")


class Group(NamedTuple):
    """One method learning from one set's first ``n`` demonstrations and playing the set's placements.
    conditions: (trial index, condition) of the trials still to run."""

    task: str
    level: str
    n: int
    method: str
    demo_set: int
    seed: int
    demos_path: str
    conditions: tuple[tuple[int, dict[str, Any]], ...]


def run_group(group: Group) -> list[dict[str, Any]]:
    """Learn once (timed) and play every trial of ``group``; the records (the harness's fields, and
    ``n_demos``, ``level`` and ``learn_s`` [s])."""

    task = task_registry.get(group.task)
    method = method_registry.get(group.method)
    why = method.available()
    if why is not None:
        raise InputError(f"method {method.name!r} cannot run: {why}")
    demos = load_demonstrations(group.demos_path)
    start = time.perf_counter()
    policy = policy_for(method, demos, group.demos_path, group.seed)
    learn_s = time.perf_counter() - start
    out = []
    for i, condition in group.conditions:
        start = time.perf_counter()
        record = play_trial(task, policy, condition, demos)
        out.append({"method": group.method, "set": group.demo_set, "trial": i, "task": group.task, "seed": group.seed,
                    "level": group.level, "n_demos": group.n, **record, "learn_s": learn_s,
                    "wall_time_s": time.perf_counter() - start})
    return out


def level_folder(out: Path, level: Level) -> Path:
    return Path(out) / level.name.replace("+", "__").replace("=", "-")


def count_folder(out: Path, level: Level, n: int) -> Path:
    return level_folder(out, level) / f"n{n:03d}"


def record_sets(study: Study, level: Level, out: Path, log: Callable[[str], None],
                workers: int) -> set[tuple[int, int]]:
    """Each set's ``max(counts)`` demonstrations by the level's teacher (recorded once, reused when on
    file) and its nested subsets, saved as ``set<K>_n<NNN>.npz``; the (count, set) whose files changed.

    A folder may hold an earlier study's files: a largest set of another size, seed or teacher is
    recorded again, and a subset that is not the first n of this study's largest (an earlier study's
    largest set of n, or the subset of a set recorded again) is written again. The (count, set) pairs
    returned are those whose demonstrations changed, so that their trials on file are not reused (a
    set added to a study leaves the other sets' trials on file)."""

    task = task_registry.get(study.task)
    teacher = task.teacher_options(level)
    profile = teacher.get("profile", "proficient")
    top = study.counts[-1]
    folder = level_folder(out, level)
    folder.mkdir(parents=True, exist_ok=True)
    changed: set[tuple[int, int]] = set()
    for k in range(study.demo_sets):
        seed = set_seed(study.seed, k)
        path = folder / f"set{k:02d}_n{top:03d}.npz"
        demos = load_demonstrations(path) if path.exists() else None
        fresh = (demos is None or demos.seed != seed or len(demos.demos) != top or demos.teacher_profile != profile
                 or "subset_of" in demos.task_params)
        if fresh:
            log(f"[data-efficiency] {level.name}: set {k + 1}/{study.demo_sets}: recording {top} demonstrations "
                f"(seed {seed}, teacher {profile})")
            demos = task.demonstrations(top, seed=seed, progress=Progress("teach", top), workers=workers, **teacher)
            save_demonstrations(path, demos)
            changed.add((top, k))
        for n in study.counts[:-1]:
            sub = folder / f"set{k:02d}_n{n:03d}.npz"
            tag = {"file": path.name, "first": n, "of": top}
            if fresh or not sub.exists() or load_demonstrations(sub).task_params.get("subset_of") != tag:
                params = {**demos.task_params, "subset_of": tag}
                save_demonstrations(sub, replace(demos, demos=tuple(demos.demos[:n]), task_params=params))
                changed.add((n, k))
    return changed


def set_conditions(study: Study, level: Level, largest: Any, seed: int) -> list[dict[str, Any]]:
    """The ``trials`` conditions of the set whose largest demonstrations are ``largest`` (teacher seed
    ``seed``), played at every n: new to its first ``counts[0]`` demonstrations (the novelty rule,
    :data:`~lfd_sim.tasks.grasp_empty.scene.NOVELTY_DEMOS`, keeps them new to at most that many).
    ``largest``: a :class:`~lfd_sim.data.demofile.DemonstrationSet`."""

    return task_registry.get(study.task).conditions(study.trials, seed, subset(largest, study.counts[0]), level)


def plan_groups(study: Study, level: Level, out: Path, done: dict[int, set]) -> list[Group]:
    """Every (n, method, set) group of ``level`` with the trials not yet in ``done`` (n -> keys on file)."""

    top = study.counts[-1]
    groups = []
    for k in range(study.demo_sets):
        seed = set_seed(study.seed, k)
        largest = load_demonstrations(level_folder(out, level) / f"set{k:02d}_n{top:03d}.npz")
        conditions = set_conditions(study, level, largest, seed)
        for n in study.counts:
            path = level_folder(out, level) / f"set{k:02d}_n{n:03d}.npz"
            for m in study.methods:
                todo = tuple((i, c) for i, c in enumerate(conditions) if (m, k, i) not in done.get(n, set()))
                if todo:
                    groups.append(Group(study.task, level.name, n, m, k, seed, str(path.resolve()), todo))
    return groups


def _execute(groups: list[Group], workers: int) -> Any:
    """Run ``groups``; yield each group's records as it finishes (in this process with one worker)."""
    if workers <= 1 or len(groups) <= 1:
        yield from run_as_completed(run_group, groups)
        return
    # the costliest first (large n, learners that train): the pool ends with the short ones
    yield from run_as_completed(run_group, sorted(groups, key=lambda g: -g.n), workers)


def run_study(study: Study, out: Path, workers: int = 1, resume: bool = True,
              log: Callable[[str], None] = print) -> dict[str, Any]:
    """Run (or continue) ``study`` into ``out``; return the results (JSON-ready, :func:`summarize`)."""

    out = Path(out)
    records: dict[str, dict[int, list[dict[str, Any]]]] = {}

    def in_study(r: dict[str, Any]) -> bool:  # a folder may hold another study's methods, sets or placements, kept on file
        return r["method"] in study.methods and r["set"] < study.demo_sets and r["trial"] < study.trials

    for level in study.levels:
        changed = record_sets(study, level, out, log, workers)
        stores = {}
        done: dict[int, set] = {}
        for n in study.counts:
            folder = count_folder(out, level, n)
            folder.mkdir(parents=True, exist_ok=True)
            stores[n] = TrialStore(folder / "trials.jsonl")
            on_file = stores[n].load() if resume else {}
            kept = {key: r for key, r in on_file.items() if (n, r["set"]) not in changed}
            if len(kept) < len(on_file):
                sets = sorted({r["set"] for r in on_file.values() if (n, r["set"]) in changed})
                log(f"[data-efficiency] {level.name}: n={n}: the demonstrations of set(s) {sets} changed, their "
                    "trials on file are played again")
            if len(kept) < len(on_file) or not resume:
                stores[n].rewrite(kept.values())  # the other sets' trials kept, in one atomic write
            done[n] = {key for key, r in kept.items() if in_study(r)}
        groups = plan_groups(study, level, out, done)
        if done and any(done.values()):
            log(f"[data-efficiency] {level.name}: resuming, {sum(len(v) for v in done.values())} trials on file")
        progress = Progress(f"data-efficiency {level.name}", len(groups))
        for i, recs in enumerate(_execute(groups, workers), start=1):
            for r in recs:
                stores[r["n_demos"]].append(r)
            r0 = recs[0]
            progress(i, extra=f"{r0['method']} n={r0['n_demos']} set {r0['set']}: "
                              f"{sum(r['success'] for r in recs)}/{len(recs)}, learn {r0['learn_s']:.1f} s")
        records[level.name] = {n: sorted(filter(in_study, stores[n].load().values()),
                                         key=lambda r: (r["method"], r["set"], r["trial"])) for n in study.counts}
    return summarize(study, records)


def summarize(study: Study, records: dict[str, dict[int, list[dict[str, Any]]]]) -> dict[str, Any]:
    """Per level, n and method: the harness's method summary (rate, per set, interval over sets,
    failures), the mean learn time over sets [s], the mean play time per trial [s], and the CMH p-value
    against ``full`` stratified by set (where full is in the study)."""

    levels: dict[str, Any] = {}
    for level in study.levels:
        by_n: dict[str, Any] = {}
        for n in study.counts:
            rs = records[level.name][n]
            cells = {}
            for m in study.methods:
                mine = [r for r in rs if r["method"] == m]
                if not mine:
                    continue
                cell = method_summary(mine)
                learn = {}
                for r in mine:
                    learn.setdefault(r["set"], r["learn_s"])
                cell["mean_learn_s"] = float(np.mean(list(learn.values())))
                errors = [r["detail"] for r in mine if r["failure"] == "learn error"]
                if errors:
                    cell["learn_error"] = errors[0]
                if m != "full" and "full" in study.methods:
                    ref = _outcomes_by_set([r for r in rs if r["method"] == "full"])
                    other = _outcomes_by_set(mine)
                    common = sorted(set(ref) & set(other))
                    if common:
                        cell["cmh_p"] = cmh_test([ref[k] for k in common], [other[k] for k in common])
                cells[m] = cell
            by_n[str(n)] = cells
        levels[level.name] = by_n
    return {"task": study.task, "methods": list(study.methods), "counts": list(study.counts),
            "levels": {lv.name: lv.to_dict() for lv in study.levels}, "demo_sets": study.demo_sets,
            "trials": study.trials, "seed": study.seed, "results": levels, "versions": versions()}


def _outcomes_by_set(records: list[dict[str, Any]]) -> dict[int, list[bool]]:
    by: dict[int, dict[int, bool]] = {}
    for r in records:
        by.setdefault(int(r["set"]), {})[int(r["trial"])] = bool(r["success"])
    return {k: [v[i] for i in sorted(v)] for k, v in by.items()}


def cannot_learn(cell: dict[str, Any]) -> bool:
    """Every trial of the cell failed as ``learn error``: the method cannot learn from so few (say, GPs
    that need two demonstrations for a variance); the table says so rather than 0%."""
    return bool(cell["n"]) and cell["failures"].get("learn error", 0) == cell["n"]


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.0f}%"


def markdown(found: dict[str, Any]) -> str:
    """Per level: a table of rates (95% over sets) with a row per method and a column per number of
    demonstrations, and a table of the cost (learn once per set [s] / play per trial [s])."""
    counts = [str(n) for n in found["counts"]]
    lines = [f"# Data efficiency on {found['task']}", "",
             f"{found['demo_sets']} demonstration sets x {found['trials']} placements per set, seed {found['seed']}; "
             "the sets of n demonstrations are the first n of each set's largest.", ""]
    for level, by_n in found["results"].items():
        what = "95% over sets" if found["demo_sets"] >= MIN_SETS_FOR_INTERVAL else "each set's rate"
        lines += [f"## {level}: success ({what})", "", "| method | " + " | ".join(counts) + " |",
                  "|---|" + "---|" * len(counts)]
        for m in found["methods"]:
            row = []
            for n in counts:
                c = by_n.get(n, {}).get(m)
                if c is None:
                    row.append("-")
                    continue
                if cannot_learn(c):
                    row.append("cannot learn")
                    continue
                lo, hi = c["interval95"]
                base = by_n.get(n, {}).get("full")
                compared = "cmh_p" in c and not (base is not None and cannot_learn(base))  # no p against a method that cannot learn
                p = f", p={c['cmh_p']:.2g}" if compared else ""
                spread = (f"{_pct(lo)}-{_pct(hi)}" if found["demo_sets"] >= MIN_SETS_FOR_INTERVAL else
                          "per set " + ", ".join(_pct(r) for r in c["per_set"]))
                row.append(f"{c['successes']}/{c['n']} ({spread}){p}")
            lines.append(f"| {m} | " + " | ".join(row) + " |")
        lines += ["", f"## {level}: cost (learn per set / play per trial, seconds)", "",
                  "| method | " + " | ".join(counts) + " |", "|---|" + "---|" * len(counts)]
        for m in found["methods"]:
            row = []
            for n in counts:
                c = by_n.get(n, {}).get(m)
                row.append("-" if c is None else f"{c['mean_learn_s']:.1f} / {c['mean_wall_time_s']:.1f}")
            lines.append(f"| {m} | " + " | ".join(row) + " |")
        lines.append("")
    reasons = sorted({r for by_n in found["results"].values() for cells in by_n.values() for m, c in cells.items()
                      if cannot_learn(c) for r in [f"{m}: {c.get('learn_error', 'learn error')}"]})
    if reasons:
        lines += ["cannot learn: " + "; ".join(reasons), ""]
    return "\n".join(lines)


def plot(found: dict[str, Any], path: Path) -> Path:
    """The study's figure (:func:`lfd_sim.viz.sweep_plots.plot_data_efficiency`)."""

    return plot_data_efficiency(found, path)
