"""lfd-sim compare: several runs, or several levels run for it, in one method-by-run table."""

import json

import pytest

from lfd_sim.commands.compare import main
from lfd_sim.core.cli import CliError
from lfd_sim.core.cli import run as run_cli
from lfd_sim.eval.harness import EvalConfig
from lfd_sim.eval.report import summarize
from lfd_sim.tasks.conditions import LEVELS


def _run(folder, level, per_set_full, per_set_other, task="grasp-empty"):
    config = EvalConfig(task=task, methods=("full", "nearest-demo"), trials=5, seed=0, demos=3,
                        demo_sets=len(per_set_full), condition=LEVELS[level])
    records = [{"method": m, "set": k, "trial": i, "seed": k, "success": i < s, "failure": None if i < s else "dropped",
                "wall_time_s": 1.0} for m, per in (("full", per_set_full), ("nearest-demo", per_set_other))
               for k, s in enumerate(per) for i in range(5)]
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "summary.json").write_text(json.dumps(summarize(config, records, {})))
    return folder


def test_three_levels_in_one_table(tmp_path, capsys):
    runs = [_run(tmp_path / "a", "nominal", [5, 5, 5], [3, 4, 2]), _run(tmp_path / "b", "realistic", [5, 4, 5], [2, 1, 2]),
            _run(tmp_path / "c", "hard", [3, 4, 2], [0, 0, 1])]
    assert run_cli(main, [*map(str, runs), "--out", str(tmp_path / "cmp")]) == 0
    table = (tmp_path / "cmp" / "compare.md").read_text()
    rows = {line.split(" | ")[0]: line for line in table.splitlines() if line.startswith("| ")}
    assert rows["| method"] == "| method | nominal | realistic | hard |"
    assert rows["| full"].startswith("| full | 15/15 (") and "| 14/15 (" in rows["| full"] and "| 9/15 (" in rows["| full"]
    assert "9/15" in rows["| nearest-demo"] and "p = " in rows["| nearest-demo"] and "dropped 6" in rows["| nearest-demo"]
    result = json.loads((tmp_path / "cmp" / "compare.json").read_text())
    assert [c["level"] for c in result["columns"]] == ["nominal", "realistic", "hard"]
    assert (tmp_path / "cmp" / "compare.png").stat().st_size > 5000
    assert "| full |" in capsys.readouterr().out


def test_two_runs_at_one_level_are_told_apart_by_folder_and_two_sets_have_no_interval(tmp_path):
    runs = [_run(tmp_path / "seed0", "nominal", [5, 5], [3, 3]), _run(tmp_path / "seed1", "nominal", [4, 5], [3, 2])]
    assert run_cli(main, [*map(str, runs), "--out", str(tmp_path / "cmp")]) == 0
    table = (tmp_path / "cmp" / "compare.md").read_text()
    assert "| method | nominal (seed0) | nominal (seed1) |" in table and "no interval: 2 sets" in table


def test_bad_runs_are_named(tmp_path):
    with pytest.raises(CliError, match="no summary.json"):
        main([str(tmp_path / "absent"), "--out", str(tmp_path / "cmp")])
    other = _run(tmp_path / "pp", "nominal", [5], [3], task="pick-place")
    with pytest.raises(CliError, match="different tasks"):
        main([str(_run(tmp_path / "ge", "nominal", [5], [3])), str(other), "--out", str(tmp_path / "cmp")])
    with pytest.raises(CliError, match="one of the two"):
        main(["--out", str(tmp_path / "cmp")])


def test_levels_runs_the_harness_once_per_level_then_compares(tmp_path, monkeypatch):
    """--levels: one evaluation per level into OUT/<level> with the options given (the harness itself
    replaced by one that writes a summary: its own tests run it)."""
    from lfd_sim.eval import harness

    seen = []

    def evaluate(config, out, resume=False, plots=True, **kw):
        seen.append((config.condition.name, config.methods, config.trials, config.demo_sets, out.name, plots))
        _run(out, config.condition.name, [5] * config.demo_sets, [2] * config.demo_sets)

    monkeypatch.setattr(harness, "evaluate", evaluate)
    assert main(["--levels", "nominal", "realistic", "hard", "--methods", "full", "nearest-demo", "--trials", "5",
                 "--demo-sets", "2", "--no-plots", "--out", str(tmp_path)]) == 0
    assert seen == [(lv, ("full", "nearest-demo"), 5, 2, lv, False) for lv in ("nominal", "realistic", "hard")]
    assert "| method | nominal | realistic | hard |" in (tmp_path / "compare.md").read_text()
