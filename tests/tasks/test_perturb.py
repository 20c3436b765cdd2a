"""The teacher's imperfections (monotone warps, smooth hand deviations of the promised size), and the
perturbations of a trial while it runs (a push on the wrist, the cup and the bin moved): their draws and physics."""

import numpy as np
import pytest

from lfd_sim.core.errors import InputError
from lfd_sim.teach.hand import Perturbation, min_jerk, smooth_noise, time_warp


def test_time_warp_is_monotone_onto_and_bounded():
    u = np.linspace(0, 1, 2001)
    for seed in range(50):
        phi = time_warp(np.random.default_rng(seed), 0.35)(u)
        assert phi[0] == 0 and abs(phi[-1] - 1) < 1e-12
        assert np.all(np.diff(phi) > 0)
        assert np.abs(phi - u).max() <= 0.35 / np.pi + 1e-9


def test_smooth_noise_has_the_rms_and_no_high_frequencies():
    t = np.arange(0, 20, 0.01)
    x = smooth_noise(np.random.default_rng(1), t, 3, rms=0.006, max_freq=0.8)
    assert np.sqrt(np.mean(np.sum(x**2, axis=1))) == pytest.approx(0.006, rel=1e-9)
    spectrum = np.abs(np.fft.rfft(x, axis=0)) ** 2
    freqs = np.fft.rfftfreq(t.size, 0.01)
    assert spectrum[freqs > 1.2].sum() < 0.01 * spectrum.sum()


def test_min_jerk_ends():
    assert min_jerk(0.0) == 0 and min_jerk(1.0) == 1 and min_jerk(0.5) == pytest.approx(0.5)


def test_bad_perturbation_parameters():
    with pytest.raises(InputError, match="warp_amplitude"):
        Perturbation(warp_amplitude=1.5)
    with pytest.raises(InputError, match="hand_rms"):
        Perturbation(hand_rms=-1)


# --- perturbations during a trial (lfd_sim.tasks.pushes, lfd_sim.tasks.tabletop.objects) -------

import copy  # noqa: E402
import hashlib  # noqa: E402
import json  # noqa: E402

import mujoco  # noqa: E402

from lfd_sim import tasks  # noqa: E402
from lfd_sim.sim.model import body_id  # noqa: E402
from lfd_sim.sim.plan import Plan  # noqa: E402
from lfd_sim.tasks import conditions as cond  # noqa: E402
from lfd_sim.tasks.pushes import WRIST_BODY  # noqa: E402

NEW_KEYS = {"push_at_s", "push_force_n", "push_duration_s", "cup_shift_at_s", "cup_shift_m",
            "bin_shift_after_lift_s", "bin_shift_m"}
# sha256 of the JSON of grasp-empty's 5 trial conditions at hard (seed 0, the fake demonstrations below),
# as the commit before the perturbations made them: a level without perturbations draws what it drew
HARD_CONDITIONS_SHA256 = "e53d15d8010d92e5b596b1da9823246bdad74203bf7fdf89223ddc2115be50e2"


class _Hold:
    """A controller that holds the arm where the episode starts."""

    def reset(self, observation):
        self.action = np.append(observation["joints"], observation["gripper"])
        self.cups = []

    def act(self, observation):
        if "cup_pos" in observation:
            self.cups.append((len(self.cups) * 0.01, np.array(observation["cup_pos"])))
        return self.action


def _hold_plan(task, condition, seconds):
    q, gap = task.start(condition)
    return Plan(np.array([0.0, seconds]), np.vstack([q, q]), np.array([gap, gap]))


def _fake_demos():
    from lfd_sim.tasks.grasp_empty.task import sample_placement

    class Demo:
        def __init__(self, cup, trash):
            self.objects = {"cup": np.append(cup, 0.0), "trash": np.append(trash, 0.0)}

    class Demos:
        pass

    rng = np.random.default_rng(5)
    demos = Demos()
    demos.demos = [Demo(*sample_placement(rng)) for _ in range(4)]
    return demos


@pytest.mark.parametrize("name", [n for n in tasks.names() if tasks.get(n).objects])  # scored without demonstrations
def test_a_push_fires_at_its_drawn_time_with_its_size_in_a_plan_and_in_a_controller_episode(monkeypatch, name):
    """On every task with objects: a plan's playback and a controller's episode apply the same push."""
    from lfd_sim.envs.controller import run_controller

    task = tasks.get(name)
    monkeypatch.setattr(task, "push_window_s", (0.3, 0.8))  # early, to keep the test short
    lv = cond.level("nominal", ["push_force_n=10", "push_duration_s=0.2"])
    c = task.perturb(task.fixed_condition(), lv, np.random.default_rng(3))
    at = c["push_at_s"]
    assert 0.3 <= at <= 0.8 and c["push_duration_s"] == 0.2
    wrist = body_id(task.model(), WRIST_BODY)
    pushed = []

    def on_step(data):  # called after the perturbation is set for the step
        if np.any(data.xfrc_applied[wrist]):
            pushed.append((float(data.time), data.xfrc_applied[wrist].copy()))

    dt = task.model().opt.timestep
    result = task.play(_hold_plan(task, c, at + 0.5), c, None, on_step=on_step)
    assert at <= pushed[0][0] < at + dt and len(pushed) == round(0.2 / dt)
    for _, f in pushed:
        np.testing.assert_array_equal(f, [*c["push_force_n"], 0.0, 0.0, 0.0])
        assert np.linalg.norm(f[:3]) == pytest.approx(10.0) and f[2] == 0.0
    report = result.record["perturbations"]["push"]
    assert report == {"applied": True, "from_s": pushed[0][0], "steps": len(pushed), "force_n": c["push_force_n"]}
    # real physics: the servos give way under the push and recover
    log = result.log
    rest = log.tcp_pos[np.searchsorted(log.time, at) - 1]
    during = np.abs(log.tcp_pos[(log.time > at) & (log.time < at + 0.4)] - rest).max()
    assert during > 1e-3, during
    # the environment applies it at the same physics step
    episode = run_controller(task, _Hold(), c, steps=int(round((at + 0.5) / 0.01)))
    assert episode.scored["perturbations"]["push"] == report


def test_the_cup_shift_moves_the_cup_and_its_balls_by_the_drawn_distance_and_a_controller_sees_it():
    from lfd_sim.envs.controller import run_controller
    from lfd_sim.tasks.grasp_empty.scene import SceneIds

    task = tasks.get("grasp-empty")
    c = task.perturb(task.fixed_condition(), cond.level("nominal", ["cup_shift_m=0.02"]), np.random.default_rng(0))
    at, shift = c["cup_shift_at_s"], np.array(c["cup_shift_m"])
    assert 0.5 <= at <= 1.5 and np.linalg.norm(shift) == pytest.approx(0.02)
    ids = SceneIds.of(task.model())
    balls = []
    result = task.play(_hold_plan(task, c, at + 0.3), c, None,
                       on_sample=lambda d: balls.append(d.xpos[ids.balls] - d.xpos[ids.cup]))
    log = result.log
    cup = log.bodies["cup"]  # (n, 3)
    before = np.searchsorted(log.time, at) - 1
    np.testing.assert_allclose(cup[-1, :2] - cup[before, :2], shift, atol=1e-3)
    np.testing.assert_allclose(balls[-1], balls[before], atol=3e-3)  # the balls moved with their cup
    report = result.record["perturbations"]["cup_shift"]
    assert report["applied"] and at <= report["at_s"] < at + 0.002
    np.testing.assert_allclose(np.subtract(report["to_xy"], report["from_xy"]), shift, atol=1e-12)
    # a plan method is told where the cup stood at t = 0; a controller sees it move
    np.testing.assert_array_equal(task.objects_for(c)["cup"][:2], c["cup_xy"])
    hold = _Hold()
    run_controller(task, hold, c, steps=int(round((at + 0.3) / 0.01)))
    seen_before = [p for t, p in hold.cups if t < at - 0.01][-1]
    np.testing.assert_allclose(hold.cups[-1][1][:2] - seen_before[:2], shift, atol=1e-3)


def test_the_bin_moves_by_its_shift_after_the_lift_in_the_trials_own_model():
    from lfd_sim.tasks.tabletop.objects import BinShift
    from lfd_sim.tasks.grasp_empty.scene import SceneIds

    task = tasks.get("grasp-empty")
    c = task.perturb(task.fixed_condition(), cond.level("nominal", ["bin_shift_m=0.02"]), np.random.default_rng(1))
    model = task.play_model(c)
    assert model is not task.model()  # the bin is moved in a copy
    ids = SceneIds.of(model)
    data = mujoco.MjData(model)
    task.prepare(model, data, c)
    event, start = BinShift(model, c), model.body_pos[ids.trash].copy()
    event(model, data)
    assert event.lifted_at is None and event.report()["why"] == "the cup was never lifted"
    data.qpos[ids.cup_qpos + 2] += 0.1  # the cup held 10 cm up
    mujoco.mj_forward(model, data)
    data.time = 2.0
    event(model, data)
    data.time = 2.0 + c["bin_shift_after_lift_s"]
    event(model, data)
    np.testing.assert_allclose(model.body_pos[ids.trash, :2] - start[:2], c["bin_shift_m"], atol=1e-15)
    assert event.report()["applied"] and event.report()["lifted_at_s"] == 2.0


@pytest.mark.parametrize("name", ["nominal", "realistic", "hard"])
def test_existing_levels_draw_nothing_new(name):
    lv = cond.LEVELS[name]
    assert not lv.perturbs and not set(lv.to_dict()) & set(cond.PERTURBATION_KNOBS)
    grasp = tasks.get("grasp-empty").fixed_condition()
    for task_name, c in (("grasp-empty", grasp), ("figure-eight", {"demo_seed": 1})):
        rng = np.random.default_rng(7)
        assert tasks.get(task_name).perturb(dict(c), lv, rng) == c
        assert rng.random() == np.random.default_rng(7).random()  # not one draw taken


def test_a_hard_condition_is_the_base_commits_and_perturbed_is_realistic_plus_the_perturbations():
    g = tasks.get("grasp-empty")
    hard = g.conditions(5, 0, _fake_demos(), cond.HARD)
    assert hashlib.sha256(json.dumps(hard, sort_keys=True).encode()).hexdigest() == HARD_CONDITIONS_SHA256
    realistic = g.conditions(5, 0, _fake_demos(), cond.REALISTIC)
    perturbed = g.conditions(5, 0, _fake_demos(), cond.PERTURBED)
    for r, p in zip(realistic, perturbed):
        assert set(p) - set(r) == NEW_KEYS and {k: v for k, v in p.items() if k not in NEW_KEYS} == r


def test_describe_condition_says_each_perturbation():
    g = tasks.get("grasp-empty")
    c = g.varied([g.fixed_condition()], 0, cond.PERTURBED)[0]
    text = g.describe_condition(c)
    assert "push 10 N toward" in text and "for 0.2 s at t = " in text
    assert "cup moved 20.0 mm toward" in text and "bin moved 20.0 mm toward" in text and "after the lift" in text
    assert "push force" not in text and "cup shift" not in text


@pytest.mark.parametrize("settings, words", [
    (["push_force_n=-1"], "push_force_n: expected a number in [0.0, 100.0]"),
    (["push_force_n=10"], "push_force_n and push_duration_s"),
    (["push_duration_s=0.2"], "push_force_n and push_duration_s"),
    (["push_duration_s=5", "push_force_n=10"], "push_duration_s: expected a number in [0.0, 2.0]"),
    (["cup_shift_m=0.2"], "cup_shift_m: expected a number in [0.0, 0.05]"),
    (["bin_shift_m=nan"], "bin_shift_m: expected a number"),
    (["cup_shift_m=two"], "expected a number in [0.0, 0.05] for cup_shift_m"),
])
def test_bad_perturbation_knobs_name_the_knob(settings, words):
    with pytest.raises(InputError) as exc:
        cond.level("realistic", settings)
    assert words in str(exc.value)


def test_a_perturbed_level_is_renamed_when_set_and_types_back_in():
    lv = cond.level("perturbed", ["push_force_n=20"])
    assert lv.name == "perturbed+push_force_n=20" and lv.push_duration_s == 0.2
    assert cond.command_args(lv) == ["--condition", "perturbed", "--set", "push_force_n=20"]
    assert cond.from_dict(copy.deepcopy(lv.to_dict())) == lv
