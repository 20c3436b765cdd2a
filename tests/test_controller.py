"""A controller instead of a plan: closed-loop trials scored as plan trials are, failures named,
determinism; and the environments' honest observations (an object is observed as it is perceived)."""

import numpy as np
import pytest

from lfd_sim import tasks
from lfd_sim.sim.model import body_id
from lfd_sim.tasks.conditions import HARD

envs = pytest.importorskip("lfd_sim.envs")


@pytest.mark.parametrize("name", [n for n in tasks.names() if tasks.get(n).objects])
def test_under_perception_error_no_object_observation_is_the_true_position(name):
    task = tasks.get(name)
    cond = task.vary(task.fixed_condition(), HARD, np.random.default_rng(1))
    env = envs.load(task, condition=cond)
    model, data = env.physics.model.ptr, env.physics.data.ptr
    obs = [env.reset().observation]
    hold = np.append(obs[0]["joints"], obs[0]["gripper"])
    obs += [env.step(hold).observation for _ in range(5)]
    told = task.objects_for(cond)  # what a plan method is told: the same perceived places
    for name in task.objects:
        true = data.xpos[body_id(model, name)]
        assert all(not np.allclose(o[f"{name}_pos"][:2], true[:2], atol=1e-5) for o in obs)
        np.testing.assert_allclose(obs[-1][f"{name}_pos"][:2], told[name][:2], rtol=0, atol=1e-5)  # the cup settles by um
        # the drawn error, exactly what a plan method is told, carried along with the object
        np.testing.assert_allclose(obs[-1][f"{name}_pos"][:2] - true[:2],
                                   np.asarray(cond[f"perceived_{name}_xy"]) - cond[f"{name}_xy"][:2], rtol=0, atol=1e-12)
        assert obs[-1][f"{name}_pos"][2] == true[2]  # perceived on the table: the error is horizontal
    if "cup" not in task.objects:
        return
    # the played model is the condition's (the cup's realised mass), not the nominal one
    cup = body_id(model, "cup")
    assert model.body_mass[cup] == pytest.approx(task.model().body_mass[cup] * cond["cup_mass_scale"])


def test_at_nominal_the_observation_is_the_true_position_and_noise_is_seeded():
    task = tasks.get("grasp-empty")
    env = envs.load(task, condition="nominal")
    model, data = env.physics.model.ptr, env.physics.data.ptr
    obs = env.reset().observation
    for name in task.objects:
        assert np.array_equal(obs[f"{name}_pos"], data.xpos[body_id(model, name)])
    first = [envs.load(task, perception_noise_m=0.003, seed=s).reset().observation["cup_pos"] for s in (4, 4, 5)]
    assert np.array_equal(first[0], first[1]) and not np.array_equal(first[0], first[2])
    noise = first[0] - data.xpos[body_id(model, "cup")]
    assert 0 < np.abs(noise[:2]).max() < 5 * 0.003 and noise[2] == 0.0  # horizontal only
    with pytest.raises(Exception, match="perception_noise_m -1"):
        envs.load(task, perception_noise_m=-1)


# --- controllers through the harness ----------------------------------------------------------------

BROKEN = {
    "plugin_methods:learn_controller_raises": ("controller error",
                                               "act at step 7 (t = 0.07 s) raised RuntimeError: this controller is broken"),
    "plugin_methods:learn_controller_nan": ("invalid action", "act at step 3 (t = 0.03 s) returned a non-finite value nan"),
    "plugin_methods:learn_controller_wrong_shape": ("invalid action", "act at step 0 (t = 0.00 s) returned shape (5,); "
                                                    "expected (6,)"),
}


@pytest.mark.filterwarnings("ignore:only 2 demonstrations")
def test_a_controller_is_evaluated_beside_a_plan_method_and_a_broken_one_fails_with_the_reason(tmp_path):
    from lfd_sim.eval.harness import EvalConfig, evaluate

    names = ("plugin_methods:learn_mean", "plugin_methods:learn_replay_controller", *BROKEN)
    config = EvalConfig(task="figure-eight", methods=names, trials=2, seed=2, demos=2, workers=1)
    result = evaluate(config, tmp_path, plots=False, log=lambda s: None, report_videos=0)
    by = {(r["method"], r["trial"]): r for r in result.records}
    assert len(by) == 2 * len(names)  # every trial ran, the broken ones' too
    for i in range(2):
        plan, ctrl = by[("plugin_methods:learn_mean", i)], by[("plugin_methods:learn_replay_controller", i)]
        # the same task record (the plan's own info aside), from the same scorer: the same demonstration,
        # played as a plan from its first sample or as actions from the task's start, draws the same eight
        # (the controller's episode then holds the end to the step limit: more samples, a smaller RMS,
        # so the RMS criterion may differ where the plan is close to the median demonstration's)
        assert set(ctrl) == set(plan) - {"source"}
        assert ctrl["demo_seed"] == plan["demo_seed"] and ctrl["median_demo_rms_m"] == plan["median_demo_rms_m"]
        assert abs(ctrl["hausdorff_m"] - plan["hausdorff_m"]) < 2e-3
        for name, (failure, detail) in BROKEN.items():
            r = by[(name, i)]
            assert not r["success"] and r["failure"] == failure and detail in r["detail"], r
            assert set(r) == set(ctrl)
    methods = result.summary["methods"]
    assert set(methods) == set(names)
    assert set(methods["plugin_methods:learn_replay_controller"]) == set(methods["plugin_methods:learn_mean"])


def test_a_controller_trial_is_deterministic_and_sees_nothing_of_another_trial():
    from lfd_sim.eval import trials

    def spec(i):
        return trials.TrialSpec("figure-eight", "plugin_methods:learn_replay_controller", i, 7, None,
                                tasks.get("figure-eight").conditions(2, 7, 2)[i])

    first = trials.run_trial_spec(spec(0))
    trials.run_trial_spec(spec(1))  # the learned controller is cached; each trial plays a fresh copy
    again = trials.run_trial_spec(spec(0))
    first.pop("wall_time_s"), again.pop("wall_time_s")
    assert first == again


def test_a_grasp_controller_episode_lasts_the_step_limit_and_is_scored_as_the_plan_trial():
    import plugin_methods

    from lfd_sim.envs.controller import run_controller, step_limit

    task = tasks.get("grasp-empty")
    demos = task.demonstrations(1, seed=0, workers=1)
    cond = task.demonstrated_conditions(demos)[0]
    episode = run_controller(task, plugin_methods.learn_replay_controller(demos), cond, demos)
    assert step_limit(task) == 2500 and episode.steps == 2500 and len(episode.log.time) == 2501
    np.testing.assert_allclose(np.diff(episode.log.time), 0.01, atol=1e-9)
    record = task.episode_record(episode.scored, episode.log, cond, demos)
    plan = task.play(plugin_methods.learn_mean(demos)({}), cond, demos).record
    assert set(record) == set(plan) - {"source"}
    assert record["success"] and plan["success"] and record["balls_in_trash"] == plan["balls_in_trash"]


@pytest.mark.slow
def test_the_evaluate_script_runs_the_example_controller_next_to_full(tmp_path):
    """examples/servo_controller.py as a user types it: module:function beside full, the same statistics."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    cmd = [sys.executable, "experiments/evaluate.py", "--task", "figure-eight", "--methods", "full",
           "examples.servo_controller:learn", "--trials", "1", "--demos", "2", "--workers", "1", "--no-plots",
           "--out", str(tmp_path)]
    proc = subprocess.run(cmd, cwd=root, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    ours = summary["methods"]["examples.servo_controller:learn"]
    assert ours["n"] == 1 and set(ours) == set(summary["methods"]["full"])
