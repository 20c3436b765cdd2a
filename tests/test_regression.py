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

from lfd_sim.eval.experiment import trial_placements
from lfd_sim.eval.pipeline import figure_eight_trial, grasp_trial
from lfd_sim.methods.gp_policy import learn
from lfd_sim.sim.model import load_model
from lfd_sim.tasks.figure_eight import FigureEight, score_path
from lfd_sim.teach import figure_eight, grasp_empty

pytestmark = pytest.mark.slow

GRASP_FLOOR = 0.8
HAUSDORFF_CEILING = 0.010  # [m]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_figure_eight_beats_every_demonstration(seed):
    demos = figure_eight.demonstrations(4, seed=seed)
    task = FigureEight()
    result = figure_eight_trial(learn(demos, seed=seed), load_model("figure_eight"), task)
    best = min(score_path(d.tcp_pos, task).rms_error_m for d in demos.demos)
    assert result.log.diverged is None
    assert result.score.rms_error_m < best, (result.score.rms_error_m, best)
    assert result.score.hausdorff_m < HAUSDORFF_CEILING


def test_grasp_and_empty_success_rate_on_new_placements():
    demos = grasp_empty.demonstrations(4, seed=0)
    assert all(d.outcome["success"] for d in demos.demos)
    policy = learn(demos, seed=0)
    model = load_model("cup_trash")
    scores = [grasp_trial(policy, model, p).score for p in trial_placements(10, 0, True, demos)]
    rate = np.mean([s.success for s in scores])
    assert rate >= GRASP_FLOOR, [(s.failure, s.detail) for s in scores if not s.success]
    # held by friction: every success lifted the cup at least 5 cm while both pads touched it
    assert all(s.lifted and s.max_lift_m >= 0.05 for s in scores if s.success)


def test_joint_only_fails_when_objects_move():
    """The thesis's point: the joint-space policy alone cannot follow moved objects (a result, not a bug)."""
    demos = grasp_empty.demonstrations(4, seed=0)
    policy = learn(demos, seed=0)
    model = load_model("cup_trash")
    placements = trial_placements(6, 0, True, demos)
    rates = {mode: np.mean([grasp_trial(policy, model, p, mode=mode).score.success for p in placements])
             for mode in ("joint", "joint+task")}
    assert rates["joint+task"] > rates["joint"]
