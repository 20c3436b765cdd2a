"""A controller instead of a plan: closed-loop trials scored as plan trials are, failures named,
determinism, whether the learn function or the policy (for its placement) returns the controller; an
action's gripper entry as a plan's playback commands it (toolkit.gripper_action); and the environments'
honest observations (an object is observed as it is perceived)."""

import mujoco
import numpy as np
import pytest

import lfd_sim
from lfd_sim import tasks, toolkit
from lfd_sim.core.errors import InputError
from lfd_sim.eval import trials
from lfd_sim.eval.replay import scene_for
from lfd_sim.sim.model import arm_index, body_id, home_qpos
from lfd_sim.sim.plan import gripper_command, servo_trajectory
from lfd_sim.sim.playback import at_rest, play
from lfd_sim.sim.states import get_state, load_states
from lfd_sim.tasks.conditions import HARD

envs = pytest.importorskip("lfd_sim.envs")
from lfd_sim.envs.controller import step_limit  # noqa: E402  (after the environments' own skip)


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

    root = Path(__file__).resolve().parents[2]
    cmd = [sys.executable, "experiments/evaluate.py", "--task", "figure-eight", "--methods", "full",
           "examples.servo_controller:learn", "--trials", "1", "--demos", "2", "--workers", "1", "--no-plots",
           "--out", str(tmp_path)]
    proc = subprocess.run(cmd, cwd=root, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    ours = summary["methods"]["examples.servo_controller:learn"]
    assert ours["n"] == 1 and set(ours) == set(summary["methods"]["full"])


# --- a policy that returns a controller for its placement ------------------------------------------

EIGHT = "figure-eight"


def eight_spec(method, trial):
    """Trial ``trial`` of ``method`` on the figure eight at seed 7 (2 demonstrations, recorded once a process)."""
    return trials.TrialSpec(EIGHT, method, trial, 7, None, tasks.get(EIGHT).conditions(2, 7, 2)[trial])


def test_a_policy_that_returns_a_controller_for_its_placement_is_played_and_scored(tmp_path):
    """The how-to's tracker (plugin_controllers, run from the page): 2/2 on the figure eight, the record
    of a learned controller's, and the same trial again, saving its states, gives the same record."""
    records = [trials.run_trial_spec(eight_spec("plugin_controllers:learn", i)) for i in range(2)]
    assert all(r["success"] and r["failure"] is None for r in records), records
    learned = trials.run_trial_spec(eight_spec("plugin_methods:learn_replay_controller", 0))
    assert set(records[0]) == set(learned)
    again = trials.record_trial_states(eight_spec("plugin_controllers:learn", 0), tmp_path / "t.npz")
    assert again == {k: v for k, v in records[0].items() if k not in ("method", "set", "trial", "task", "seed",
                                                                        "wall_time_s")}
    saved = load_states(tmp_path / "t.npz")
    steps = step_limit(tasks.get(EIGHT))
    assert len(saved.states) == steps + 1 and saved.info["record"] == again  # t = 0 and every control step
    # a controller's action is held for its control step, so the saved states alone step on bit for bit
    # (the control each state holds, applied from the state before; what the diagnosis re-simulates with)
    assert saved.inputs is None
    model, data = scene_for(saved.info)
    held = mujoco.MjData(model)
    for i in (0, steps // 2, steps - 1):
        mujoco.mj_setState(model, held, saved.states[i + 1], saved.spec)
        mujoco.mj_setState(model, data, saved.states[i], saved.spec)
        data.ctrl[:] = held.ctrl
        for _ in range(int(round(0.01 / model.opt.timestep))):
            mujoco.mj_step(model, data)
        assert np.array_equal(get_state(model, data, saved.spec), saved.states[i + 1]), i


class Counting:
    """Counts its calls in ``calls`` (never reset) and returns NaN at the third: a fresh copy fails at
    step 2 (t = 0.02 s), one that a trial before it had used would fail elsewhere or never."""

    def __init__(self, told=None):
        self.calls, self.told = 0, told

    def reset(self, observation):
        pass

    def act(self, observation):
        self.calls += 1
        return np.full(6, np.nan) if self.calls == 3 else np.append(observation["joints"], observation["gripper"])


def test_a_controller_a_policy_returns_is_fresh_in_every_trial_whether_made_anew_or_handed_out_again():
    task = tasks.get(EIGHT)
    shared = Counting()
    policies = {"shared": lambda objects: shared, "made anew": lambda objects: Counting()}
    for name, policy in policies.items():
        for condition in task.conditions(2, 7, 2):
            r = trials.play_trial(task, policy, condition, None)
            assert r["failure"] == "invalid action" and r["detail"].startswith(
                "act at step 2 (t = 0.02 s) returned a non-finite value nan"), (name, r)
    assert shared.calls == 0  # the trials played copies


def test_a_policy_is_told_the_objects_it_would_plan_from_and_its_controller_fails_by_name():
    """grasp-empty under a perception error: the controller is made from the perceived places (what a
    plan is made from); its failures and the policy's own are named as for any controller or policy."""
    task = tasks.get("grasp-empty")
    cond = task.vary(task.fixed_condition(), HARD, np.random.default_rng(1))
    told = []

    class RaisesInReset(Counting):
        def reset(self, observation):
            raise RuntimeError("cannot start here")

    def policy(objects):
        told.append(objects)
        return RaisesInReset()

    r = trials.play_trial(task, policy, cond, None)
    assert r["failure"] == "controller error" and "reset raised RuntimeError: cannot start here" in r["detail"], r
    expected = task.objects_for(cond)
    assert len(told) == 1 and set(told[0]) == set(expected)
    for name in expected:
        assert np.array_equal(told[0][name], expected[name])

    def raises(objects):
        raise ValueError("no controller for this placement")

    r = trials.play_trial(task, raises, cond, None)
    assert r["failure"] == "policy error" and r["detail"] == "ValueError: no controller for this placement"


class HalfAController:
    """``act`` without ``reset``: neither a Plan nor a controller."""

    def act(self, observation):
        return np.zeros(6)


def test_a_policy_that_returns_neither_a_plan_nor_a_controller_fails_as_an_invalid_plan_saying_both():
    task = tasks.get(EIGHT)
    for made in (HalfAController(), (np.zeros(3), np.zeros((3, 5)), np.zeros(3))):
        r = trials.play_trial(task, lambda objects, made=made: made, {}, None)
        assert r["failure"] == "invalid plan" and r["detail"] == (
            f"the policy returned a {type(made).__name__}; expected an lfd_sim.Plan or a controller (an object "
            "with reset(observation) and act(observation) -> action (6,), lfd_sim.envs.controller.Controller)"), r


# --- the gripper entry of an action ----------------------------------------------------------------

def test_gripper_action_is_the_plans_finger_command_as_playback_sends_it():
    t = np.arange(101) * 0.01  # (T,) [s] a second at the demonstrations' rate
    opening = 0.045 - 0.013 * np.sin(np.pi * t) ** 2  # (T,) [m] open, closing on a cup past 0.033 m, open again
    np.testing.assert_array_equal(toolkit.gripper_action(opening), gripper_command(opening, 0.045))
    np.testing.assert_array_equal(toolkit.gripper_action(opening, open_gap=0.05), gripper_command(opening, 0.05))
    one_at_a_time = [toolkit.gripper_action(g, open_gap=opening.max()) for g in opening]
    assert all(isinstance(a, float) for a in one_at_a_time)
    np.testing.assert_array_equal(one_at_a_time, toolkit.gripper_action(opening))
    assert toolkit.gripper_action(0.045, 0.045) == 0.045 and toolkit.gripper_action(0.033, 0.045) == 0.0
    assert toolkit.gripper_action(0.07, 0.07) == 0.06  # clipped to the fingers' travel
    assert toolkit.gripper_action(0.03, 0.03) == 0.03  # the figure eight holds its 0.03 m opening

    # what a plan's playback sends the finger servo: its trajectory, and the servo's control at every sample
    model = tasks.get(EIGHT).model()
    q = home_qpos(model)
    plan = lfd_sim.Plan(t, np.tile(q, (len(t), 1)), opening)
    np.testing.assert_array_equal(servo_trajectory(plan).gripper, toolkit.gripper_action(plan.gripper))
    index = arm_index(model)
    sent = []
    play(model, at_rest(model, q, opening[0]), servo_trajectory(plan),
         on_step=lambda data: sent.append(float(data.ctrl[index.gripper_actuator])))
    every = int(round(0.01 / model.opt.timestep))  # physics steps per sample
    at_samples = np.array(sent)[every - 1::every]  # (T - 1,) the control at t = 0.01, 0.02, ... s
    np.testing.assert_allclose(at_samples, toolkit.gripper_action(opening)[1:], rtol=0, atol=1e-12)

    with pytest.raises(InputError, match=r"an opening of shape \(\) needs open_gap"):
        toolkit.gripper_action(0.033)
    with pytest.raises(InputError, match="non-finite value nan at flat index 2"):
        toolkit.gripper_action([0.045, 0.04, np.nan])
    with pytest.raises(InputError, match="open_gap nan; expected a finite opening"):
        toolkit.gripper_action(0.033, open_gap=float("nan"))
    with pytest.raises(InputError, match="opening 'wide' is not numbers"):
        toolkit.gripper_action("wide", open_gap=0.045)
