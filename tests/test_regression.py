"""End-to-end regression of both experiments on fixed seeds (CI guards the success rate).

Thresholds come from measurements reported in the README:
- figure eight, 8 sets of demonstrations: reproduction rms 0.64-0.94 of the best demonstration's,
  Hausdorff 4.0-8.6 mm. Asserted: rms below the best demonstration's (the thesis's claim) and
  Hausdorff under 10 mm (the issue's target is 20 mm).
- grasp and empty, seed 0: 49/50 and 50/50 successes on random new placements in two runs.
  Asserted: at least 8 of 10 placements, a floor 18 points under the measured 98-100% so that a
  single unlucky placement does not fail CI but a broken pipeline does.
"""

import numpy as np
import pytest

from lfd_sim import tasks
from lfd_sim.eval.trials import play_trial
from lfd_sim.methods.gp_policy import learn
from lfd_sim.methods.thesis import GPPlanner

pytestmark = pytest.mark.slow

GRASP_FLOOR = 0.8
HAUSDORFF_CEILING = 0.010  # [m]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_figure_eight_beats_every_demonstration(seed):
    task = tasks.get("figure-eight")
    demos = task.demonstrations(4, seed=seed)
    record = play_trial(task, GPPlanner(learn(demos, seed=seed)), {}, demos)
    assert record["failure"] != "diverged", record["detail"]
    assert record["rms_error_m"] < record["best_demo_rms_m"], record
    assert record["hausdorff_m"] < HAUSDORFF_CEILING


@pytest.fixture(scope="module")
def grasp():
    task = tasks.get("grasp-empty")
    demos = task.demonstrations(4, seed=0)
    return task, demos, learn(demos, seed=0)


def test_grasp_and_empty_success_rate_on_new_placements(grasp):
    from lfd_sim.tasks.conditions import level

    task, demos, policy = grasp
    assert all(d.outcome["success"] for d in demos.demos)
    conditions = task.conditions(10, 0, demos)
    assert conditions[:5] == task.conditions(5, 0, demos, level("nominal"))  # the nominal level's trials 0-4
    records = [play_trial(task, GPPlanner(policy), c, demos) for c in conditions]
    rate = np.mean([r["success"] for r in records])
    assert rate >= GRASP_FLOOR, [(r["failure"], r["detail"]) for r in records if not r["success"]]
    # held by friction: every success lifted the cup at least 5 cm while both pads touched it
    assert all(r["lifted"] and r["max_lift_m"] >= 0.05 for r in records if r["success"])


def test_joint_only_fails_when_objects_move(grasp):
    """The thesis's point: the joint-space policy alone cannot follow moved objects (a result, not a bug)."""
    task, demos, policy = grasp
    conditions = task.conditions(4, 0, demos)
    rates = {mode: np.mean([play_trial(task, GPPlanner(policy, mode), c, demos)["success"] for c in conditions])
             for mode in ("joint", "joint+task")}
    assert rates["joint+task"] > rates["joint"]


# --- the condition levels (issue 13) at 5 trials of the thesis method -------------------------------
# Measured over 5 demonstration sets of 10 on the pads at solref 0.01, a resized cup's collision boxes
# refitted, the scene on the implicit integrator (docs/results/discrimination.md): nominal 50/50,
# realistic 48/50 (96%; set 0's trials 0-4, which run here, 4 of 5), hard 31/50 (62%; set 0's trials 0-4
# 2 of 5). The 5 trials here are trials 0-4 of set 0 (the same seed gives the same conditions). Asserted: within LEVEL_MARGIN of the measured rate; the binomial SD of a
# rate on 5 trials is up to 22 points, so a margin of 35 points fails on a broken level (or one that
# became trivial) rather than on chance. Nominal is the grasp regression above: its conditions are the
# nominal level's (the first 5 of its 10 are this test's 5 at nominal), so it does not run twice.
LEVEL_RATES = {"realistic": 0.96, "hard": 0.62}
LEVEL_MARGIN = 0.35


@pytest.mark.parametrize("name", sorted(LEVEL_RATES))
def test_every_level_keeps_its_measured_rate(name, tmp_path):
    from lfd_sim.eval.harness import EvalConfig, evaluate
    from lfd_sim.tasks.conditions import level

    lv = level(name)
    result = evaluate(EvalConfig(methods=("full",), trials=5, workers=2, condition=lv), tmp_path, plots=False,
                      log=lambda s: None)
    s = result.summary
    assert s["condition"] == lv.to_dict()
    rate = s["methods"]["full"]["rate"]
    assert abs(rate - LEVEL_RATES[name]) <= LEVEL_MARGIN, (name, rate, s["methods"]["full"]["failures"])
    from lfd_sim.data.demofile import load_demonstrations

    teacher = load_demonstrations(tmp_path / "demos.npz").task_params.get("teacher")
    assert teacher["profile"] == lv.teacher and teacher["attempts"] >= 4  # a profiled teacher keeps its failures out


# --- peg in hole: the thesis method at nominal -----------------------------------------------------
# Measured (lfd_sim/tasks/peg_in_hole/page.md): 13/15 over 3 sets of 5 (seed 0; 4/5, 4/5, 5/5), the failures
# jammed, under implicitfast and again under the scene's implicit integrator; the 4 trials here are
# trials 0-3 of set 0 (3 of 4 succeeded there in both runs, trial 3 jammed). Asserted:
# at least 2 of 4, a floor 37 points under the measured 87%: a rate of 87% gives 1 or fewer of 4 with
# probability 0.8%, so a broken pipeline (0-1 of 4) fails it and chance does not.
PEG_FLOOR = 0.5


def test_peg_in_hole_full_keeps_its_measured_rate(tmp_path):
    from lfd_sim.data.demofile import load_demonstrations
    from lfd_sim.eval.harness import EvalConfig, evaluate

    result = evaluate(EvalConfig(task="peg-in-hole", methods=("full",), trials=4, workers=1), tmp_path, plots=False,
                      log=lambda s: None)
    assert all(d.outcome["success"] for d in load_demonstrations(tmp_path / "demos.npz").demos)
    records = result.records
    assert not any(r["failure"] == "diverged" for r in records), [r["detail"] for r in records]
    rate = np.mean([r["success"] for r in records])
    assert rate >= PEG_FLOOR, [(r["failure"], r["detail"]) for r in records if not r["success"]]
