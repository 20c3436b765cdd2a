"""The factor study (lfd_sim.studies.factors): points built from the levels, one evaluation per distinct
point, the tables and the plot, the command line's errors."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from lfd_sim.core.errors import InputError
from lfd_sim.studies import factors as F
from lfd_sim.tasks import conditions as cond

ROOT = Path(__file__).resolve().parents[2]


def test_every_knob_of_a_level_belongs_to_exactly_one_factor():
    owned = [k for knobs in F.GROUPS.values() for k in knobs]
    assert sorted(owned) == sorted([*cond.KNOBS, "teacher"])


@pytest.mark.parametrize("factor", [f for f in F.FACTORS if f not in ("levels", "teacher")])
def test_a_factor_sets_its_own_knobs_as_the_levels_do_and_leaves_the_rest_nominal(factor):
    points = F.factor_points(factor)
    assert points[0].condition == cond.NOMINAL
    knobs = F.GROUPS[factor]
    for p, source in zip(points[1:3], (cond.REALISTIC, cond.HARD)):
        for k in [*cond.KNOBS, "teacher"]:
            want = getattr(source, k) if k in knobs else getattr(cond.NOMINAL, k)
            assert getattr(p.condition, k) == pytest.approx(want), (factor, p.label, k)
    for p in points[3:]:  # beyond hard: twice its values
        for k in knobs:
            assert getattr(p.condition, k) == pytest.approx(min(2 * getattr(cond.HARD, k), cond.KNOBS[k][1]))


def test_the_teacher_and_the_levels_points():
    assert [p.condition.teacher for p in F.factor_points("teacher")] == list(cond.TEACHERS)
    assert [p.condition for p in F.factor_points("levels")] == [cond.NOMINAL, cond.REALISTIC, cond.HARD]
    with pytest.raises(InputError, match="expected one of"):
        F.factor_points("weather")


def test_every_point_has_its_own_folder():
    out = Path("x")
    levels = {p.condition for f in F.FACTORS for p in F.factor_points(f)}
    assert len({F.point_dir(out, lv) for lv in levels}) == len(levels)
    assert all("+" not in F.point_dir(out, lv).name and "=" not in F.point_dir(out, lv).name for lv in levels)


def _summary(methods, k):
    return {"methods": {m: {"successes": k, "n": 4, "rate": k / 4, "wilson95": [0.1, 0.9], "failures": {}}
                        for m in methods},
            "vs_full": {m: {"mcnemar_exact_p": 0.5} for m in methods if m != "full"}}


def test_a_point_shared_by_factors_is_evaluated_once(monkeypatch, tmp_path):
    from lfd_sim.eval import harness

    seen = []

    def fake_evaluate(config, out, resume=False, plots=True, log=None, report_videos=2):
        seen.append(config.condition.name)
        return harness.EvalResult(out, [], _summary(config.methods, 2))

    monkeypatch.setattr(F, "evaluate", fake_evaluate)  # the study calls the harness it imported
    res = F.run_factors("grasp-empty", ["dynamics", "teacher"], ["full", "gmr"], tmp_path, trials=4,
                        log=lambda s: None)
    assert seen.count("nominal") == 1 and len(seen) == len(set(seen)) == 1 + 2 + 3
    assert [p["label"] for p in res["teacher"]][0] == "proficient (nominal)"
    assert res["dynamics"][2]["condition"]["gravcomp"] == 0.0
    assert res["dynamics"][1]["mcnemar_vs_full"] == {"gmr": 0.5}
    json.dumps(res)  # JSON-ready


def test_the_tables_and_the_plot(tmp_path):
    from lfd_sim.viz.sweep_plots import plot_factors

    res = {f: [F.point_result(p, _summary(["full", "gmr"], i)) for i, p in enumerate(F.factor_points(f))]
           for f in ("levels", "perception")}
    text = F.markdown(res)
    assert "### levels" in text and "| gmr | 0/4 (10-90%), p=0.5 | 1/4" in text
    assert "as hard (5 mm)" in text
    png = plot_factors(res, tmp_path / "f.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("args, words", [(["--factors", "weather"], "--factors: unknown ['weather']"),
                                         (["--methods", "nosuch"], "--methods"),
                                         (["--trials", "0"], "--trials >= 1")])
def test_bad_options_exit_1_with_one_line(args, words, tmp_path):
    run = subprocess.run([sys.executable, str(ROOT / "experiments" / "factors.py"), *args, "--out", str(tmp_path / "o")],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 1
    assert words in run.stderr and "Traceback" not in run.stderr
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").iterdir())


def test_the_methods_keep_the_order_asked_for_through_the_sorted_json():
    res = {"perception": [F.point_result(p, _summary(["zeta", "full"], 1)) for p in F.factor_points("perception")]}
    back = json.loads(json.dumps(res, sort_keys=True))  # as factors.json is written
    rows = [line.split(" | ")[0] for line in F.markdown(back).splitlines() if line.startswith("| zeta") or line.startswith("| full")]
    assert rows == ["| zeta", "| full"]
