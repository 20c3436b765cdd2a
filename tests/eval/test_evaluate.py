"""The evaluation harness: determinism across worker counts, resume after a kill, the Dask path."""

import json
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lfd_sim.core.errors import InputError
from lfd_sim.eval.harness import EvalConfig, TrialStore, evaluate, plan, set_seed
from lfd_sim.data.demofile import load_demonstrations, save_demonstrations
from lfd_sim.eval.trials import run_trial_spec

ROOT = Path(__file__).resolve().parents[2]
METHODS = ("full", "nearest-demo")
pytestmark = pytest.mark.filterwarnings("ignore:only 2 demonstrations")


@pytest.fixture(scope="module")
def demos_file(tmp_path_factory):
    from lfd_sim.tasks.grasp_empty.teacher import demonstrations

    return str(save_demonstrations(tmp_path_factory.mktemp("demos") / "demos2.npz", demonstrations(2, seed=5)))


def config(demos_file, **kw):
    return EvalConfig(**{"methods": METHODS, "trials": 2, "seed": 1, "demos": demos_file, "workers": 1, **kw})


def untimed(records):
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in records]


def read_trials(out):
    return sorted(untimed(TrialStore(Path(out) / "trials.jsonl").load().values()),
                  key=lambda r: (r["method"], r["set"], r["trial"]))


def untimed_summary(out):
    s = json.loads((Path(out) / "summary.json").read_text())
    for m in s["methods"].values():
        m.pop("mean_wall_time_s")
    s.pop("versions")  # the same build, but lfd_sim_source names the checkout's commit
    return s


@pytest.fixture(scope="module")
def reference(demos_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("ref")
    evaluate(config(demos_file), out, plots=False, log=lambda s: None)
    return out


def test_reference_run_writes_everything(reference):
    recs = read_trials(reference)
    assert [(r["method"], r["trial"]) for r in recs] == [(m, i) for m in sorted(METHODS) for i in range(2)]
    s = json.loads((reference / "summary.json").read_text())
    assert set(s["methods"]) == set(METHODS)
    full = s["methods"]["full"]
    assert full["n"] == 2 and 0 <= full["wilson95"][0] <= full["wilson95"][1] <= 1
    assert set(s["vs_full"]) == {"nearest-demo"} and 0 <= s["vs_full"]["nearest-demo"]["mcnemar_exact_p"] <= 1
    assert "| full |" in (reference / "summary.md").read_text()


def test_same_placements_for_all_methods_and_any_trial_count(demos_file):
    demos = load_demonstrations(demos_file)
    two, _ = plan(config(demos_file), [(demos_file, demos)])
    three, _ = plan(config(demos_file, trials=3), [(demos_file, demos)])
    by = lambda specs, m: [s.condition for s in specs if s.method == m]  # noqa: E731
    assert by(two, "full") == by(two, "nearest-demo") == by(three, "full")[:2]
    assert by(two, "full")[0] != by(two, "full")[1]


def test_a_trial_is_reproducible_alone(demos_file, reference):
    specs, _ = plan(config(demos_file), [(demos_file, load_demonstrations(demos_file))])
    spec = next(s for s in specs if s.key == ("full", 0, 1))
    alone = untimed([run_trial_spec(spec)])[0]
    assert alone == next(r for r in read_trials(reference) if (r["method"], r["trial"]) == ("full", 1))


def test_workers_1_and_2_give_identical_records(demos_file, reference, tmp_path):
    evaluate(config(demos_file, workers=2), tmp_path, plots=False, log=lambda s: None)
    assert read_trials(tmp_path) == read_trials(reference)
    assert untimed_summary(tmp_path) == untimed_summary(reference)


def test_interrupted_and_resumed_with_a_torn_line_gives_the_same_summary(demos_file, reference, tmp_path):
    evaluate(config(demos_file), tmp_path, plots=False, log=lambda s: None, limit=1)
    assert len(read_trials(tmp_path)) == 1
    with open(tmp_path / "trials.jsonl", "ab") as f:  # a kill in the middle of a write
        f.write(b'{"method": "full", "trial": 1, "succ')
    evaluate(config(demos_file), tmp_path, resume=True, plots=False, log=lambda s: None)
    lines = (tmp_path / "trials.jsonl").read_text().splitlines()
    assert len(lines) == 4 and all(json.loads(line) for line in lines)
    assert untimed_summary(tmp_path) == untimed_summary(reference)


def test_resume_refuses_other_settings(demos_file, reference):
    with pytest.raises(InputError, match="seed"):
        evaluate(config(demos_file, seed=2), reference, resume=True, plots=False, log=lambda s: None)


def test_bad_method_names_the_choices(demos_file):
    with pytest.raises(InputError, match="expected one of.*nearest-demo"):
        config(demos_file, methods=("full", "best"))


# Run the real command line, but SIGKILL its whole process group right after the first trial record
# is on file: a real kill, at a point fixed by construction rather than by a race with a poll.
_KILL_AFTER_FIRST_RECORD = """
import os, runpy, signal, sys
from lfd_sim.eval.harness import TrialStore
append = TrialStore.append
def append_then_die(self, record):
    append(self, record)
    os.killpg(0, signal.SIGKILL)
TrialStore.append = append_then_die
sys.argv = sys.argv[1:]
runpy.run_path(sys.argv[0], run_name="__main__")
"""


@pytest.mark.slow
def test_sigkill_then_resume_gives_the_same_summary(demos_file, reference, tmp_path):
    cmd = [sys.executable, "-c", _KILL_AFTER_FIRST_RECORD, str(ROOT / "experiments" / "evaluate.py"),
           "--methods", *METHODS, "--trials", "2", "--seed", "1", "--demos", demos_file, "--workers", "1",
           "--out", str(tmp_path), "--no-plots"]
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True,
                          timeout=300)
    assert proc.returncode == -signal.SIGKILL, proc.stderr.decode()
    assert len(read_trials(tmp_path)) == 1  # killed with one trial of four on file
    evaluate(config(demos_file), tmp_path, resume=True, plots=False, log=lambda s: None)
    assert read_trials(tmp_path) == read_trials(reference)
    assert untimed_summary(tmp_path) == untimed_summary(reference)


@pytest.mark.slow
def test_dask_local_cluster_gives_identical_records(demos_file, reference, tmp_path):
    pytest.importorskip("dask.distributed")
    evaluate(config(demos_file, workers=2, scheduler="local"), tmp_path, plots=False, log=lambda s: None)
    assert read_trials(tmp_path) == read_trials(reference)
    assert untimed_summary(tmp_path) == untimed_summary(reference)


def test_cli_names_bad_arguments(capsys, tmp_path):
    sys.path.insert(0, str(ROOT / "experiments"))
    try:
        import evaluate as script
    finally:
        sys.path.pop(0)
    from lfd_sim.core.cli import run

    assert run(script.main, ["--methods", "full", "best", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "best" in err and "nearest-demo" in err and err.count("\n") == 1
    assert run(script.main, ["--trials", "0", "--out", str(tmp_path)]) == 1
    assert "--trials" in capsys.readouterr().err


# --- demonstration sets: the unit of replication ---------------------------------------------------

@pytest.fixture(scope="module")
def two_sets(tmp_path_factory):
    out = tmp_path_factory.mktemp("sets")
    cfg = EvalConfig(methods=METHODS, trials=1, seed=1, demos=2, workers=1, demo_sets=2)
    return cfg, out, evaluate(cfg, out, plots=False, log=lambda s: None)


def test_every_method_is_played_on_every_set_and_the_summary_gives_each_sets_rate(two_sets):
    cfg, out, result = two_sets
    recs = read_trials(out)
    assert [(r["method"], r["set"], r["trial"]) for r in recs] == [
        (m, k, 0) for m in sorted(METHODS) for k in range(2)]
    assert [r["seed"] for r in recs if r["method"] == "full"] == [1, set_seed(1, 1)]
    s = json.loads((out / "summary.json").read_text())
    assert s["demo_sets"] == 2 and s["set_seeds"] == [1, set_seed(1, 1)]
    for name, m in s["methods"].items():
        assert len(m["per_set"]) == 2 and m["per_set_n"] == [1, 1]
        assert np.isclose(np.mean(m["per_set"]), m["rate"])  # equal sets: the pooled rate is their mean
        assert m["interval95"] is None and "too few for an interval over sets" in m["interval95_why"]  # 2 sets
    cmp = s["vs_full"]["nearest-demo"]
    assert len(cmp["per_set_difference"]) == 2 and 0 <= cmp["cmh_p"] <= 1
    t_p = cmp["t_p_over_sets"]  # one trial a set: the sets' differences may agree, and then the test says so
    assert (t_p is None and cmp["t_over_sets_why"]) or 0 < t_p <= 1
    assert s["versions"]["mujoco"] and "per set" in (out / "summary.md").read_text()
    assert (out / "demos.npz").exists() and (out / "demos_set01.npz").exists()


def test_a_set_of_a_run_is_the_one_set_run_at_its_seed(two_sets, tmp_path):
    cfg, out, _ = two_sets
    alone = EvalConfig(methods=("nearest-demo",), trials=1, seed=set_seed(1, 1), demos=2, workers=1)
    evaluate(alone, tmp_path, plots=False, log=lambda s: None)
    one = [{k: v for k, v in r.items() if k != "set"} for r in read_trials(tmp_path)]
    in_run = [{k: v for k, v in r.items() if k != "set"} for r in read_trials(out)
              if r["method"] == "nearest-demo" and r["set"] == 1]
    assert one == in_run
    assert (tmp_path / "demos.npz").read_bytes() == (out / "demos_set01.npz").read_bytes()


def test_demo_sets_refuse_a_file_and_a_resume_with_another_count(demos_file, two_sets):
    cfg, out, _ = two_sets
    with pytest.raises(InputError, match="one demonstration set"):
        config(demos_file, demo_sets=2)
    with pytest.raises(InputError, match="demo_sets"):
        EvalConfig(methods=METHODS, demo_sets=0)
    with pytest.raises(InputError, match="demo_sets"):
        evaluate(EvalConfig(methods=METHODS, trials=1, seed=1, demos=2, workers=1, demo_sets=3), out, resume=True,
                 plots=False, log=lambda s: None)


def test_resume_refuses_another_build(demos_file, reference, tmp_path):
    evaluate(config(demos_file), tmp_path, plots=False, log=lambda s: None, limit=1)
    run = json.loads((tmp_path / "run.json").read_text())
    run["versions"]["mujoco"] = "0.0.1"
    (tmp_path / "run.json").write_text(json.dumps(run))
    with pytest.raises(InputError, match="another build.*mujoco"):
        evaluate(config(demos_file), tmp_path, resume=True, plots=False, log=lambda s: None)


def test_cli_refuses_an_out_folder_with_results_unless_resume_or_fresh(capsys, tmp_path, demos_file):
    sys.path.insert(0, str(ROOT / "experiments"))
    try:
        import evaluate as script
    finally:
        sys.path.pop(0)
    from lfd_sim.core.cli import run

    (tmp_path / "trials.jsonl").write_text('{"method": "full", "trial": 0, "success": true}\n')
    args = ["--methods", "nearest-demo", "--trials", "1", "--demos", demos_file, "--workers", "1", "--no-plots",
            "--out", str(tmp_path)]
    assert run(script.main, args) == 1
    err = capsys.readouterr().err
    assert "--resume" in err and "--fresh" in err and "1 trials" in err and err.count("\n") == 1
    assert not (tmp_path / "summary.json").exists()
    assert run(script.main, [*args, "--fresh"]) == 0
    assert json.loads((tmp_path / "summary.json").read_text())["methods"]["nearest-demo"]["n"] == 1


def test_a_fresh_run_with_fewer_sets_removes_the_files_of_the_sets_it_no_longer_has(tmp_path):
    from lfd_sim.eval.harness import remove_stale_sets

    for name in ("demos.npz", "demos_set01.npz", "demos_set02.npz", "demos_set10.npz", "demos_setx.npz"):
        (tmp_path / name).write_bytes(b"")
    gone = remove_stale_sets(tmp_path, keep=2)
    assert sorted(p.name for p in gone) == ["demos_set02.npz", "demos_set10.npz"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demos.npz", "demos_set01.npz", "demos_setx.npz"]
