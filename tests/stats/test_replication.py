"""How many sets a verdict needs (lfd_sim.stats.power, experiments/replication.py): spread, power, coverage."""

import json
import sys
from pathlib import Path

import pytest

from lfd_sim.core.errors import InputError
from lfd_sim.stats.power import coverage_table, power_table, spread

ROOT = Path(__file__).resolve().parents[2]


def _levels(per_full=(0.9, 0.7, 0.9, 0.7, 0.4), sets=5):
    def method(per):
        return {"rate": sum(per) / len(per), "per_set": list(per), "per_set_n": [10] * len(per), "n": 10 * len(per),
                "successes": round(10 * sum(per)), "wilson95": [0, 1], "failures": {}}

    return [{"label": "hard", "demo_sets": sets, "methods": {"full": method(per_full), "gmr": method((0.5,) * sets)}}]


def test_spread_is_measured_per_level_and_method():
    rows = spread(_levels())
    full = next(r for r in rows if r["method"] == "full")
    assert full["sets"] == 5 and full["trials"] == 10 and full["sd_between"] > 0.1
    assert next(r for r in rows if r["method"] == "gmr")["sd_between"] == 0.0
    with pytest.raises(InputError, match="several demonstration sets"):
        spread([{"label": "x", "methods": {"full": {"rate": 1.0, "per_set": [1.0], "per_set_n": [10]}}}])


def test_power_and_coverage_tables_are_reproducible_from_the_seed():
    a = power_table(0.7, 0.15, (0.2,), (3, 10), (10,), seed=1, studies=200)
    assert a == power_table(0.7, 0.15, (0.2,), (3, 10), (10,), seed=1, studies=200)
    assert a[0]["cmh"] < a[1]["cmh"]  # more sets, more power
    c = coverage_table([(0.7, 0.15)], [(5, 10)], seed=1, studies=200)
    assert c[0]["coverage_sets"] > c[0]["coverage_wilson"] and c[0]["width_sets"] > c[0]["width_wilson"]


def test_the_command_writes_its_tables_and_refuses_bad_input(tmp_path, capsys):
    sys.path.insert(0, str(ROOT / "experiments"))
    try:
        import replication as script
    finally:
        sys.path.pop(0)
    from lfd_sim.core.cli import run

    src = tmp_path / "factors.json"
    src.write_text(json.dumps({"levels": _levels()}))
    out = tmp_path / "out"
    assert run(script.main, ["--factors", str(src), "--sets", "3", "5", "--trials", "10", "--studies", "50",
                             "--out", str(out)]) == 0
    text = (out / "replication.md").read_text()
    assert "Power to tell apart" in text and "| 10 pp | 3 | 10 |" in text and "Coverage" in text
    assert json.loads((out / "replication.json").read_text())["reference"]["method"] == "full"
    capsys.readouterr()
    assert run(script.main, ["--factors", str(tmp_path / "missing.json")]) == 1
    assert "does not exist" in capsys.readouterr().err
    assert run(script.main, ["--factors", str(src), "--reference-method", "dmp"]) == 1
    assert "no 'dmp' at 'hard'" in capsys.readouterr().err
    assert not (tmp_path / "replication.md").exists()


def test_the_reference_can_come_from_a_summary_over_more_sets(tmp_path, capsys):
    """Five sets whose rates differ by no more than binomial noise give a spread of 0; the power is then
    simulated from a harness summary over more sets, whose rows join the spread table."""
    sys.path.insert(0, str(ROOT / "experiments"))
    try:
        import replication as script
    finally:
        sys.path.pop(0)
    from lfd_sim.core.cli import run

    src = tmp_path / "factors.json"
    src.write_text(json.dumps({"levels": _levels(per_full=(0.6, 0.6, 0.6, 0.6, 0.6))}))
    wide = _levels(per_full=(0.3, 0.9, 1.0, 0.9, 0.5, 0.6, 0.7, 0.8, 0.7, 0.8), sets=10)[0]
    summary = tmp_path / "summary.json"
    summary.write_text(json.dumps({"condition": {"name": "hard"}, "seed": 1, "methods": wide["methods"]}))
    common = ["--factors", str(src), "--sets", "3", "--trials", "10", "--studies", "50"]
    assert run(script.main, [*common, "--out", str(tmp_path / "a")]) == 0
    assert json.loads((tmp_path / "a" / "replication.json").read_text())["reference"]["sd_between"] == 0.0
    assert run(script.main, [*common, "--reference-summary", str(summary), "--out", str(tmp_path / "b")]) == 0
    back = json.loads((tmp_path / "b" / "replication.json").read_text())
    assert back["reference"]["sets"] == 10 and back["reference"]["sd_between"] > 0.1
    assert back["reference"]["level"] == "hard, seed 1" and back["reference"]["source"].endswith("summary.json")
    assert "| hard, seed 1 | full | 10 x 10 |" in (tmp_path / "b" / "replication.md").read_text()
    capsys.readouterr()
    assert run(script.main, [*common, "--reference-summary", str(summary), "--reference-level", "nominal"]) == 1
    assert "at level 'hard', expected --reference-level 'nominal'" in capsys.readouterr().err
    assert run(script.main, [*common, "--reference-summary", str(tmp_path / "none.json")]) == 1
    assert "does not exist" in capsys.readouterr().err
    (tmp_path / "bad.json").write_text("{")
    assert run(script.main, [*common, "--reference-summary", str(tmp_path / "bad.json")]) == 1
    assert "is not JSON" in capsys.readouterr().err
