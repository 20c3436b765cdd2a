"""The suite (lfd_sim.studies.suite, experiments/suite.py): every task x the methods at a level, one table."""

import json
import sys
from pathlib import Path

import pytest

from lfd_sim.studies.suite import markdown, means

ROOT = Path(__file__).resolve().parents[2]


def _results():
    cell = lambda rate, applies=True: {"n": 10, "successes": round(10 * rate), "rate": rate, "wilson95": [0, 1],  # noqa: E731
                                       "interval95": [max(0, rate - 0.2), min(1, rate + 0.2)], "per_set": [rate, rate],
                                       "failures": {}, "cmh_p": 0.5, "applies": applies}
    return {"condition": {"name": "hard"}, "demo_sets": 2, "trials": 5, "seed": 0, "methods": ["full", "task-only"],
            "tasks": {"a": {"full": cell(0.8), "task-only": cell(0.6)},
                      "b": {"full": cell(0.4), "task-only": {**cell(0.0, False), "why": "needs object frames"}}}}


def test_the_mean_is_over_the_tasks_where_a_method_applies_and_the_table_says_na():
    r = _results()
    r["mean_over_tasks"] = means(r)
    assert r["mean_over_tasks"]["full"] == {"mean_rate": pytest.approx(0.6), "tasks": 2}
    assert r["mean_over_tasks"]["task-only"] == {"mean_rate": pytest.approx(0.6), "tasks": 1}
    text = markdown(r)
    assert "| task-only | 6/10 (40-80%), p = 0.5 | n/a | 60% (1 task) |" in text
    assert "| method | a | b | mean over tasks |" in text and "Suite at hard" in text


@pytest.mark.slow
def test_the_command_runs_a_small_suite_and_resumes(tmp_path, capsys):
    sys.path.insert(0, str(ROOT / "experiments"))
    try:
        import suite as script
    finally:
        sys.path.pop(0)
    from lfd_sim.core.cli import run

    args = ["--tasks", "figure-eight", "--methods", "full", "no-dtw", "--demo-sets", "2", "--trials", "1",
            "--workers", "1", "--out", str(tmp_path)]
    assert run(script.main, args) == 0
    found = json.loads((tmp_path / "suite_nominal.json").read_text())
    cell = found["tasks"]["figure-eight"]["full"]
    assert cell["n"] == 2 and len(cell["per_set"]) == 2 and (tmp_path / "suite_nominal.png").is_file()
    assert "| full |" in (tmp_path / "suite_nominal.md").read_text()
    capsys.readouterr()
    assert run(script.main, args) == 0  # resumes: nothing new to run
    assert "resuming: 4 of 4 trials" in capsys.readouterr().err
    assert run(script.main, ["--tasks", "nope", "--out", str(tmp_path)]) == 1
    assert "--tasks: unknown task 'nope'" in capsys.readouterr().err
