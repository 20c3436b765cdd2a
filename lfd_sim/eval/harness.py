"""The evaluation harness: many trials of many methods, parallel, resumable, with statistics.

Every method sees the same demonstrations and the same placements. Trial ``i``'s placement comes
from child ``i`` of ``numpy.random.SeedSequence([seed, 1])`` (as :func:`lfd_sim.eval.experiment.trial_placements`
draws them), so a trial is reproducible alone and a run gives the same records whatever the number
of workers. Each finished trial is appended to ``DIR/trials.jsonl`` by one ``os.write`` of the whole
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
from lfd_sim.eval.trials import TASKS, TrialSpec, get_method, method_available, run_trial_spec

DEFAULT_METHODS = ("full", "joint-only", "task-only", "homoscedastic", "no-dtw", "nearest-demo")
FIGURE_EIGHT_DEFAULT_METHODS = ("full", "homoscedastic", "no-dtw")
TRIALS_FILE, RUN_FILE, DEMOS_FILE = "trials.jsonl", "run.json", "demos.npz"


@dataclass(frozen=True)
class EvalConfig:
    """One evaluation. demos: a number of demonstrations to record (with ``seed``) or a .npz file
    (grasp-empty); for figure-eight, the number recorded for each trial. scheduler: None (local
    processes), "local" (a Dask LocalCluster of ``workers``) or a Dask scheduler address."""

    task: str = "grasp-empty"
    methods: tuple[str, ...] = DEFAULT_METHODS
    trials: int = 20
    seed: int = 0
    demos: int | str = 4
    workers: int = 2
    scheduler: str | None = None

    def __post_init__(self) -> None:
        if self.task not in TASKS:
            raise InputError(f"task {self.task!r}: expected one of {TASKS}")
        for m in self.methods:
            get_method(self.task, m)
        if len(set(self.methods)) != len(self.methods) or not self.methods:
            raise InputError(f"methods {list(self.methods)}: expected a non-empty list without repeats")
        if self.trials < 1 or self.seed < 0 or self.workers < 1:
            raise InputError(f"expected trials >= 1, seed >= 0, workers >= 1; got trials={self.trials}, "
                             f"seed={self.seed}, workers={self.workers}")
        if isinstance(self.demos, int) and self.demos < 2:
            raise InputError(f"demos: expected at least 2 demonstrations, got {self.demos}")
        if self.task == "figure-eight" and not isinstance(self.demos, int):
            raise InputError("demos: figure-eight records new demonstrations for every trial; give a number, not a file")

    def identity(self) -> dict[str, Any]:
        """What a resumed run must share with the one it continues."""
        return {"task": self.task, "seed": self.seed, "demos": self.demos}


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
    """Record (or load) the demonstrations every grasp method shares; return their file and the set."""
    if config.task == "figure-eight":
        return None, None
    from lfd_sim.data.demofile import load_demonstrations, save_demonstrations

    if isinstance(config.demos, str):
        path = Path(config.demos).resolve()
        demos = load_demonstrations(path)
        if demos.task != config.task:
            raise InputError(f"{path}: holds {demos.task!r} demonstrations; this evaluation needs {config.task!r}")
        return str(path), demos
    path = out / DEMOS_FILE
    if path.exists():
        demos = load_demonstrations(path)
        if demos.seed == config.seed and len(demos.demos) == config.demos:
            return str(path.resolve()), demos
    from lfd_sim.teach.grasp_empty import demonstrations

    log(f"[evaluate] recording {config.demos} demonstrations (seed {config.seed})")
    demos = demonstrations(config.demos, seed=config.seed)
    return str(save_demonstrations(path, demos).resolve()), demos


def plan(config: EvalConfig, demos_path: str | None, demos: Any) -> tuple[list[TrialSpec], dict[str, str]]:
    """The trials of every runnable method, and the methods skipped with the reason."""
    specs: list[TrialSpec] = []
    skipped: dict[str, str] = {}
    if config.task == "grasp-empty":
        from lfd_sim.eval.experiment import trial_placements

        placements = trial_placements(config.trials, config.seed, True, demos)
    else:
        children = np.random.SeedSequence([config.seed, 2]).spawn(config.trials)
        demo_seeds = [int(c.generate_state(1)[0]) for c in children]
    for name in config.methods:
        method = get_method(config.task, name)
        why = method_available(method)
        if why is not None:
            skipped[name] = why
            continue
        if config.task == "figure-eight":
            specs += [TrialSpec(config.task, name, i, config.seed, demo_seed=demo_seeds[i], n_demos=int(config.demos))
                      for i in range(config.trials)]
        elif method.kind == "replay":
            specs += [TrialSpec(config.task, name, i, config.seed, demos_path) for i in range(len(demos.demos))]
        else:
            specs += [TrialSpec(config.task, name, i, config.seed, demos_path,
                                tuple(map(float, p.cup_xy)), tuple(map(float, p.trash_xy)))
                      for i, p in enumerate(placements)]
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
             limit: int | None = None) -> EvalResult:
    """Run (or continue, ``resume``) an evaluation into ``out``; write the summary, table and plots.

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
    return EvalResult(out, records, summary, skipped)
