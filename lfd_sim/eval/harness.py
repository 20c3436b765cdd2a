"""The evaluation harness: many trials of many methods, parallel, resumable, with statistics.

Every method sees the same demonstrations and the same conditions: the task draws trial ``i``'s
condition (a placement, or the seed of the trial's own demonstrations) from its own child of the
seed (:meth:`lfd_sim.tasks.base.Task.conditions`), so a trial is reproducible alone and a run gives
the same records whatever the number of workers. Tasks and methods come from their registries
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


from lfd_sim.core.cli import Progress, atomic_write_json, atomic_write_text
from lfd_sim.core.errors import InputError
from lfd_sim import methods as method_registry
from lfd_sim import tasks as task_registry
from lfd_sim.eval.trials import TrialSpec, run_trial_spec
from lfd_sim.tasks.conditions import NOMINAL, Level

TRIALS_FILE, RUN_FILE, DEMOS_FILE = "trials.jsonl", "run.json", "demos.npz"


@dataclass(frozen=True)
class EvalConfig:
    """One evaluation. task: a registered task's name; methods: registered names or import paths
    ``module:function`` (None: the task's defaults); demos: a number of demonstrations to record (with
    ``seed``) or a .npz file, or for a task whose trials record their own, the number each records.
    scheduler: None (local processes), "local" (a Dask LocalCluster of ``workers``) or a Dask address."""

    task: str = task_registry.DEFAULT
    methods: tuple[str, ...] | None = None
    trials: int = 20
    seed: int = 0
    demos: int | str = 4
    workers: int = 2
    scheduler: str | None = None
    condition: Level = NOMINAL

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
        if isinstance(self.demos, int) and self.demos < 2:
            raise InputError(f"demos: expected at least 2 demonstrations, got {self.demos}")
        if task.trial_demonstrations and not isinstance(self.demos, int):
            raise InputError(f"demos: {self.task} records new demonstrations for every trial; give a number, not a file")

    def identity(self) -> dict[str, Any]:
        """What a resumed run must share with the one it continues."""
        out: dict[str, Any] = {"task": self.task, "seed": self.seed, "demos": self.demos}
        if self.condition != NOMINAL:  # a nominal run resumes one from before the levels existed
            out["condition"] = self.condition.to_dict()
        return out


@dataclass(frozen=True)
class EvalResult:
    out: Path
    records: list[dict[str, Any]]
    summary: dict[str, Any]
    skipped: dict[str, str] = field(default_factory=dict)


def key_of(record: dict[str, Any]) -> tuple[str, int]:
    return (str(record["method"]), int(record["trial"]))


class TrialStore:
    """``DIR/trials.jsonl``: one JSON record per line, appended atomically, read back tolerantly."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)

    def load(self) -> dict[tuple[str, int], dict[str, Any]]:
        """The records on file, by (method, trial). A torn last line (no newline or unparsable) is
        dropped and the file rewritten without it (temporary file + rename); a bad line elsewhere is an error."""
        if not self.path.exists():
            return {}
        raw = self.path.read_bytes()
        lines = raw.split(b"\n")
        complete, tail = lines[:-1], lines[-1]  # tail: bytes after the last newline (b"" if none)
        records: dict[tuple[str, int], dict[str, Any]] = {}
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
            atomic_write_text(self.path, "".join(self._line(r) for r in records.values()))
        return records

    @staticmethod
    def _line(record: dict[str, Any]) -> str:
        return json.dumps(record, sort_keys=True, allow_nan=True) + "\n"

    def reset(self) -> None:
        atomic_write_text(self.path, "")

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


def prepare_demos(config: EvalConfig, out: Path, log: Callable[[str], None]) -> tuple[str | None, Any]:
    """Record (or load) the demonstrations every trial shares; return their file and the set
    (None, None for a task whose trials record their own)."""
    task = task_registry.get(config.task)
    if task.trial_demonstrations:
        return None, None
    from lfd_sim.data.demofile import load_demonstrations, save_demonstrations

    if isinstance(config.demos, str):
        path = Path(config.demos).resolve()
        demos = load_demonstrations(path)
        if demos.task != config.task:
            raise InputError(f"{path}: holds {demos.task!r} demonstrations; this evaluation needs {config.task!r}")
        return str(path), demos
    path = out / DEMOS_FILE
    teacher = task.teacher_options(config.condition)
    profile = teacher.get("profile", "proficient")
    if path.exists():
        demos = load_demonstrations(path)
        if demos.seed == config.seed and len(demos.demos) == config.demos and demos.teacher_profile == profile:
            return str(path.resolve()), demos
    log(f"[evaluate] recording {config.demos} demonstrations (seed {config.seed}, teacher {profile})")
    demos = task.demonstrations(config.demos, seed=config.seed, **teacher)
    return str(save_demonstrations(path, demos).resolve()), demos


def plan(config: EvalConfig, demos_path: str | None, demos: Any) -> tuple[list[TrialSpec], dict[str, str]]:
    """The trials of every runnable method, and the methods skipped with the reason."""
    task = task_registry.get(config.task)
    specs: list[TrialSpec] = []
    skipped: dict[str, str] = {}
    new = task.conditions(config.trials, config.seed, config.demos if task.trial_demonstrations else demos,
                          config.condition)
    for name in config.methods:
        method = method_registry.get(name)
        why = method.available()
        if why is not None:
            skipped[name] = why
            continue
        conditions = new if method.conditions == "new" else task.varied(task.demonstrated_conditions(demos),
                                                                          config.seed, config.condition)
        specs += [TrialSpec(config.task, name, i, config.seed, demos_path, c) for i, c in enumerate(conditions)]
    return specs, skipped


def execute(specs: list[TrialSpec], workers: int = 1, scheduler: str | None = None) -> Iterator[dict[str, Any]]:
    """Run ``specs``; yield each record as it finishes (in completion order).

    workers = 1 without a scheduler runs in this process; otherwise a ProcessPoolExecutor ("spawn":
    fresh interpreters, each loading the model once) or Dask (``scheduler`` "local" or an address).
    Leaving the generator early (an interrupt) cancels what has not started.
    """
    if not specs:
        return
    if scheduler is not None:
        from lfd_sim.eval.dask_backend import execute_dask

        yield from execute_dask(specs, workers, scheduler)
        return
    if workers == 1:
        for spec in specs:
            yield run_trial_spec(spec)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    from lfd_sim.core.parallel import die_with_parent

    pool = ProcessPoolExecutor(max_workers=min(workers, len(specs)), mp_context=multiprocessing.get_context("spawn"),
                               initializer=die_with_parent)
    try:
        futures = [pool.submit(run_trial_spec, s) for s in specs]
        for fut in as_completed(futures):
            yield fut.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _progress_line(records: dict[tuple[str, int], dict[str, Any]], methods: Iterable[str]) -> str:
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
    summary then covers the trials done so far.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    store = TrialStore(out / TRIALS_FILE)
    run_file = out / RUN_FILE
    if resume and run_file.exists():
        before = json.loads(run_file.read_text())["identity"]
        if before != config.identity():
            diff = {k: (before.get(k), v) for k, v in config.identity().items() if before.get(k) != v}
            raise InputError(f"{out}: --resume with other settings than the run there (was, now): {diff}; "
                             f"use the same --task/--seed/--demos or another --out")
    done = store.load() if resume else {}
    if not resume:
        store.reset()
    atomic_write_json(run_file, {"identity": config.identity(), "config": asdict(config)})
    demos_path, demos = prepare_demos(config, out, log)
    if demos is not None and len(demos.demos) == 2:
        warnings.warn("only 2 demonstrations: the GP variances (the constraint weights) are unreliable", stacklevel=2)
    specs, skipped = plan(config, demos_path, demos)
    for name, why in skipped.items():
        log(f"[evaluate] method {name!r} skipped: {why}")
    planned = {s.key for s in specs}
    todo = [s for s in specs if s.key not in done]
    if limit is not None:
        todo = todo[:limit]
    if done:
        log(f"[evaluate] resuming: {len(planned & done.keys())} of {len(specs)} trials already in {store.path}")
    progress = Progress("evaluate", len(todo))
    for n_done, record in enumerate(execute(todo, config.workers, config.scheduler), start=1):
        store.append(record)
        done[key_of(record)] = record
        progress(n_done, extra=_progress_line(done, config.methods))
    records = sorted((r for k, r in done.items() if k in planned), key=key_of)
    from lfd_sim.eval.report import write_report

    summary = write_report(out, config, records, skipped, plots=plots)
    from lfd_sim.eval.html_report import write_html_report

    write_html_report(out, config, summary, records, {s.key: s for s in specs}, videos=report_videos,
                      no_videos=None if plots else "run with --no-plots (no figures, no rendering)")
    return EvalResult(out, records, summary, skipped)
