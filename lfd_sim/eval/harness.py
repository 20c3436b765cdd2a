"""The evaluation harness: many trials of many methods, parallel, resumable, with statistics.

Every method sees the same demonstrations and the same conditions: the task draws trial ``i``'s
condition (a placement, or the seed of the trial's own demonstrations) from its own child of the
seed (:meth:`lfd_sim.tasks.base.Task.conditions`), so a trial is reproducible alone and a run gives
the same records whatever the number of workers.

Demonstration sets are the unit of replication (``demo_sets`` K): set k has a teacher seed of its own
(:func:`set_seed`: set 0 is the master seed itself, so one set is today's evaluation, and the others
are drawn from it), its own demonstrations and its own ``trials`` new placements; set k of a run is
exactly the one-set run at seed ``set_seed(seed, k)``. Every method is played on the same sets and
placements, and the summary gives each method's rate per set and an interval over sets and placements
(:mod:`lfd_sim.stats.clustered`). Tasks and methods come from their registries
(:mod:`lfd_sim.tasks`, :mod:`lfd_sim.methods`); a method may be an outside one, ``module:function``. Each finished trial is appended to ``DIR/trials.jsonl`` by one ``os.write`` of the whole
line on an ``O_APPEND`` descriptor, then ``fsync``: a kill loses only the trials in flight, and
``resume=True`` skips the (method, trial) pairs already there. At the end :mod:`lfd_sim.eval.report`
writes ``summary.json``, ``summary.md`` and the plots.
"""

from __future__ import annotations

import json
import os
import sys
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator

import numpy as np

from lfd_sim.core.cli import Progress, atomic_write_json, atomic_write_text
from lfd_sim.core.errors import InputError
from lfd_sim import methods as method_registry
from lfd_sim import tasks as task_registry
from lfd_sim.eval.trials import TrialSpec, run_trial_spec
from lfd_sim.tasks.conditions import NOMINAL, Level
import functools
from lfd_sim.core.parallel import run_as_completed
from lfd_sim.sim.log import log_into, logging_into
from lfd_sim.core.versions import differences, versions
from lfd_sim.data.demofile import load_demonstrations, save_demonstrations
from lfd_sim.eval.html_report import write_html_report
from lfd_sim.eval.report import write_report

TRIALS_FILE, RUN_FILE, DEMOS_FILE = "trials.jsonl", "run.json", "demos.npz"
MAX_DEMO_SETS = 1000


def set_seed(seed: int, k: int) -> int:
    """The teacher's (and placements') seed of demonstration set ``k`` of a run at master ``seed``: the
    master seed for set 0, else the first word of SeedSequence([seed, 31, k]) (sets independent, each
    reproducible alone)."""
    if k == 0:
        return int(seed)
    return int(np.random.SeedSequence([int(seed), 31, int(k)]).generate_state(1)[0])


def demos_file(k: int) -> str:
    """The demonstrations file of set ``k`` in a run's folder (set 0: ``demos.npz``, as a one-set run)."""
    return DEMOS_FILE if k == 0 else f"demos_set{k:02d}.npz"


@dataclass(frozen=True)
class EvalConfig:
    """One evaluation. task: a registered task's name; methods: registered names or import paths
    ``module:function`` (None: the task's defaults); demos: a number of demonstrations to record (with
    ``seed``) or a .npz file, or for a task whose trials record their own, the number each records.
    scheduler: None (local processes), "local" (a Dask LocalCluster of ``workers``) or a Dask address.
    demo_sets: K independent demonstration sets, each evaluated on its own ``trials`` placements
    (``trials`` is per set); a demonstrations file is one set, so it needs ``demo_sets`` = 1.
    only_trial: run only trial i (< ``trials``) of each method and set: the same record as in the full
    run, alone (a report's rerun command)."""

    task: str = task_registry.DEFAULT
    methods: tuple[str, ...] | None = None
    trials: int = 20
    seed: int = 0
    demos: int | str = 4
    workers: int = 2
    scheduler: str | None = None
    condition: Level = NOMINAL
    demo_sets: int = 1
    only_trial: int | None = None

    def __post_init__(self) -> None:
        task = task_registry.get(self.task)
        if not isinstance(self.condition, Level):
            raise InputError(f"condition: expected a lfd_sim.tasks.conditions.Level, got {self.condition!r}")
        if self.methods is None:
            object.__setattr__(self, "methods", tuple(task.default_methods))
        object.__setattr__(self, "methods", tuple(self.methods))
        for m in self.methods:
            method_registry.get(m)
        if len(set(self.methods)) != len(self.methods) or not self.methods:
            raise InputError(f"methods {list(self.methods)}: expected a non-empty list without repeats")
        if self.trials < 1 or self.seed < 0 or self.workers < 1:
            raise InputError(f"expected trials >= 1, seed >= 0, workers >= 1; got trials={self.trials}, "
                             f"seed={self.seed}, workers={self.workers}")
        if not isinstance(self.demo_sets, int) or not 1 <= self.demo_sets <= MAX_DEMO_SETS:
            raise InputError(f"demo_sets: expected an integer in [1, {MAX_DEMO_SETS}], got {self.demo_sets!r}")
        if self.demo_sets > 1 and not isinstance(self.demos, int):
            raise InputError(f"demos: a file {self.demos!r} is one demonstration set; --demo-sets {self.demo_sets} "
                             f"records {self.demo_sets} sets (give a number of demonstrations)")
        if self.only_trial is not None and not 0 <= self.only_trial < self.trials:
            raise InputError(f"only_trial: expected a trial index in [0, {self.trials - 1}] (trials={self.trials}), "
                             f"got {self.only_trial}")
        if isinstance(self.demos, int) and self.demos < 2:
            raise InputError(f"demos: expected at least 2 demonstrations, got {self.demos}")
        if task.trial_demonstrations and not isinstance(self.demos, int):
            raise InputError(f"demos: {self.task} records new demonstrations for every trial; give a number, not a file")

    def identity(self) -> dict[str, Any]:
        """What a resumed run must share with the one it continues."""
        out: dict[str, Any] = {"task": self.task, "seed": self.seed, "demos": self.demos}
        if self.condition != NOMINAL:  # a nominal run resumes one from before the levels existed
            out["condition"] = self.condition.to_dict()
        if self.demo_sets > 1:  # a one-set run resumes one from before the sets existed
            out["demo_sets"] = self.demo_sets
        if self.only_trial is not None:
            out["only_trial"] = self.only_trial
        return out

    def set_seeds(self) -> list[int]:
        """The seed of each demonstration set (:func:`set_seed`)."""
        return [set_seed(self.seed, k) for k in range(self.demo_sets)]


@dataclass(frozen=True)
class EvalResult:
    out: Path
    records: list[dict[str, Any]]
    summary: dict[str, Any]
    skipped: dict[str, str] = field(default_factory=dict)


def key_of(record: dict[str, Any]) -> tuple[str, int, int]:
    """(method, demonstration set, trial within the set); a record from before the sets is of set 0."""
    return (str(record["method"]), int(record.get("set", 0)), int(record["trial"]))


class TrialStore:
    """``DIR/trials.jsonl``: one JSON record per line, appended atomically, read back tolerantly."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)

    def load(self) -> dict[tuple[str, int, int], dict[str, Any]]:
        """The records on file, by (method, trial). A torn last line (no newline or unparsable) is
        dropped and the file rewritten without it (temporary file + rename); a bad line elsewhere is an error."""
        if not self.path.exists():
            return {}
        raw = self.path.read_bytes()
        lines = raw.split(b"\n")
        complete, tail = lines[:-1], lines[-1]  # tail: bytes after the last newline (b"" if none)
        records: dict[tuple[str, int, int], dict[str, Any]] = {}
        torn = bool(tail.strip())
        for no, line in enumerate(complete, start=1):
            if not line.strip():
                continue
            try:
                rec = json.loads(line)
                key = key_of(rec)
            except (ValueError, KeyError, TypeError) as exc:
                if no == len(complete) and not tail.strip():
                    torn = True  # the last line ends in a newline but is cut (a partial page)
                    continue
                raise InputError(f"{self.path}: line {no} is not a trial record ({exc}); "
                                 f"delete the line or start a new --out folder") from exc
            records[key] = rec
        if torn:
            self.rewrite(records.values())
        return records

    @staticmethod
    def _line(record: dict[str, Any]) -> str:
        return json.dumps(record, sort_keys=True, allow_nan=True) + "\n"

    def reset(self) -> None:
        self.rewrite(())

    def rewrite(self, records: Iterable[dict[str, Any]]) -> None:
        """The file replaced whole by ``records`` (temporary file + rename: never half-written)."""
        atomic_write_text(self.path, "".join(self._line(r) for r in records))

    def append(self, record: dict[str, Any]) -> None:
        """Append one record: the whole line in one ``os.write`` on an O_APPEND descriptor, then fsync."""
        data = self._line(record).encode()
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            written = os.write(fd, data)
            if written != len(data):  # regular files write whole; a short write is reported, not hidden
                raise OSError(f"{self.path}: short write ({written} of {len(data)} bytes)")
            os.fsync(fd)
        finally:
            os.close(fd)


def remove_stale_sets(out: Path, keep: int) -> list[Path]:
    """Delete the demonstration files of sets ``keep`` and beyond that an earlier run left in ``out`` (a
    fresh run with fewer sets would otherwise leave them beside its results); the files removed."""
    gone = []
    for path in sorted(Path(out).glob("demos_set*.npz")):
        tail = path.stem[len("demos_set"):]
        if tail.isdigit() and int(tail) >= keep:
            path.unlink()
            gone.append(path)
    return gone


def prepare_demos(config: EvalConfig, out: Path, log: Callable[[str], None]) -> list[tuple[str | None, Any]]:
    """Record (or load) each demonstration set's demonstrations, which its trials share; return (file,
    set) per set, in set order ((None, None) for a task whose trials record their own)."""
    task = task_registry.get(config.task)
    if task.trial_demonstrations:
        return [(None, None)] * config.demo_sets

    if isinstance(config.demos, str):
        path = Path(config.demos).resolve()
        demos = load_demonstrations(path)
        if demos.task != config.task:
            raise InputError(f"{path}: holds {demos.task!r} demonstrations; this evaluation needs {config.task!r}")
        return [(str(path), demos)]
    teacher = task.teacher_options(config.condition)
    profile = teacher.get("profile", "proficient")
    out_sets = []
    for k, seed in enumerate(config.set_seeds()):
        path = out / demos_file(k)
        if path.exists():
            demos = load_demonstrations(path)
            if demos.seed == seed and len(demos.demos) == config.demos and demos.teacher_profile == profile:
                out_sets.append((str(path.resolve()), demos))
                continue
        which = f"set {k + 1}/{config.demo_sets}: " if config.demo_sets > 1 else ""
        log(f"[evaluate] {which}recording {config.demos} demonstrations (seed {seed}, teacher {profile})")
        demos = task.demonstrations(config.demos, seed=seed, progress=Progress("teach", config.demos, log=log), **teacher)
        out_sets.append((str(save_demonstrations(path, demos).resolve()), demos))
    return out_sets


def plan(config: EvalConfig, demo_sets: list[tuple[str | None, Any]]) -> tuple[list[TrialSpec], dict[str, str]]:
    """The trials of every runnable method on every demonstration set (``demo_sets``: what
    :func:`prepare_demos` returns), and the methods skipped with the reason."""
    task = task_registry.get(config.task)
    specs: list[TrialSpec] = []
    skipped: dict[str, str] = {}
    methods = []
    for name in config.methods:
        why = method_registry.get(name).available()
        if why is not None:
            skipped[name] = why
        else:
            methods.append(name)
    for k, ((demos_path, demos), seed) in enumerate(zip(demo_sets, config.set_seeds())):
        new = task.conditions(config.trials, seed, config.demos if task.trial_demonstrations else demos,
                              config.condition)
        for name in methods:
            conditions = (new if method_registry.get(name).conditions == "new"
                          else task.varied(task.demonstrated_conditions(demos), seed, config.condition))
            specs += [TrialSpec(config.task, name, i, seed, demos_path, c, k) for i, c in enumerate(conditions)]
    if config.only_trial is not None:
        specs = [s for s in specs if s.trial == config.only_trial]
    specs.sort(key=lambda s: (config.methods.index(s.method), s.demo_set, s.trial))
    return specs, skipped


def execute(specs: list[TrialSpec], workers: int = 1, scheduler: str | None = None,
            log_dir: Path | None = None) -> Iterator[dict[str, Any]]:
    """Run ``specs``; yield each record as it finishes (in completion order).

    workers = 1 without a scheduler runs in this process; otherwise a ProcessPoolExecutor ("spawn":
    fresh interpreters, each loading the model once) or Dask (``scheduler`` "local" or an address).
    Leaving the generator early (an interrupt) cancels what has not started. ``log_dir``: where the
    pool's workers write MuJoCo's log (:func:`lfd_sim.sim.log.log_into`; Dask workers log where they run).
    """
    then = None if log_dir is None else functools.partial(log_into, str(log_dir))
    yield from run_as_completed(run_trial_spec, specs, workers, scheduler, then)


def _progress_line(records: dict[tuple[str, int, int], dict[str, Any]], methods: Iterable[str]) -> str:
    parts = []
    for m in methods:
        rs = [r for k, r in records.items() if k[0] == m]
        if rs:
            parts.append(f"{m} {sum(r['success'] for r in rs)}/{len(rs)}")
    return "success so far: " + ", ".join(parts)


def evaluate(config: EvalConfig, out: Path, resume: bool = False, plots: bool = True,
             log: Callable[[str], None] = lambda s: print(s, file=sys.stderr, flush=True),
             limit: int | None = None, report_videos: int = 2) -> EvalResult:
    """Run (or continue, ``resume``) an evaluation into ``out``; write the summary, table, plots and
    ``report.html`` (with videos of ``report_videos`` successes and one trial per failure reason;
    none without ``plots``, the page says why).

    limit: stop after this many new trials (for tests and for spreading a run over sessions); the
    summary then covers the trials done so far. MuJoCo's log goes to ``out/MUJOCO_LOG.TXT`` meanwhile,
    in this process and in its workers (:mod:`lfd_sim.sim.log`).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)

    with logging_into(out):
        return _evaluate(config, out, resume, plots, log, limit, report_videos)


def _evaluate(config: EvalConfig, out: Path, resume: bool, plots: bool, log: Callable[[str], None],
              limit: int | None, report_videos: int) -> EvalResult:
    store = TrialStore(out / TRIALS_FILE)
    run_file = out / RUN_FILE

    if resume and run_file.exists():
        run = json.loads(run_file.read_text())
        before = run["identity"]
        if before != config.identity():
            keys = sorted(set(before) | set(config.identity()))
            diff = {k: (before.get(k), config.identity().get(k)) for k in keys if before.get(k) != config.identity().get(k)}
            raise InputError(f"{out}: --resume with other settings than the run there (was, now): {diff}; "
                             f"use the same --task/--seed/--demos/--demo-sets/--condition or another --out")
        built = differences(run.get("versions", {}), versions()) if "versions" in run else {}
        if built:
            raise InputError(f"{out}: --resume under another build than the run there (was, now): {built}; "
                             f"its records would mix two builds: use another --out")
    done = store.load() if resume else {}
    if not resume:
        store.reset()
        remove_stale_sets(out, config.demo_sets if isinstance(config.demos, int) else 0)
    config_json = {**asdict(config), "condition": config.condition.to_dict()}  # a level's own dict (Level.to_dict)
    atomic_write_json(run_file, {"identity": config.identity(), "config": config_json, "versions": versions()})
    demo_sets = prepare_demos(config, out, log)
    if any(d is not None and len(d.demos) == 2 for _, d in demo_sets):
        warnings.warn("only 2 demonstrations: the GP variances (the constraint weights) are unreliable", stacklevel=2)
    specs, skipped = plan(config, demo_sets)
    for name, why in skipped.items():
        log(f"[evaluate] method {name!r} skipped: {why}")
    planned = {s.key for s in specs}
    todo = [s for s in specs if s.key not in done]
    if limit is not None:
        todo = todo[:limit]
    if done:
        log(f"[evaluate] resuming: {len(planned & done.keys())} of {len(specs)} trials already in {store.path}")
    progress = Progress("evaluate", len(todo))
    for n_done, record in enumerate(execute(todo, config.workers, config.scheduler, log_dir=out), start=1):
        store.append(record)
        done[key_of(record)] = record
        progress(n_done, extra=_progress_line(done, config.methods))
    records = sorted((r for k, r in done.items() if k in planned), key=key_of)

    summary = write_report(out, config, records, skipped, plots=plots)

    write_html_report(out, config, summary, records, {s.key: s for s in specs}, videos=report_videos,
                      no_videos=None if plots else "run with --no-plots (no figures, no rendering)")
    return EvalResult(out, records, summary, skipped)
