"""The native playback gives play()'s rollout bit for bit: the log, the final data, any step's data; and a
grasp trial's record and log are those of the Python loop, for successes and for each way of failing."""

import mujoco
import numpy as np
import pytest

from lfd_sim.core.errors import InputError
from lfd_sim.sim.kinematics import Kinematics
from lfd_sim.sim.model import arm_index, load_model, model_path
from lfd_sim.sim.native import INTEGRATION, Probe, contact, play_native
from lfd_sim.sim.playback import JointTrajectory, play
from lfd_sim.tasks.grasp_empty.scene import FIXED_PLACEMENT
from lfd_sim.tasks.grasp_empty.score import PROBES, GraspMonitor
from lfd_sim.sim.playback import at_rest
from lfd_sim.tasks.grasp_empty import teacher as grasp_empty, trial as ge_trial
from lfd_sim.teach import operator
from lfd_sim.teach.common import CartesianPlan, plan_to_joints, retime_to_speed_limit
from lfd_sim.teach.hand import Perturbation

SCENE = model_path("cup_trash")


def same_log(a, b) -> bool:
    fields = ("time", "joints", "gripper", "tcp_pos", "tcp_quat")
    return (all(np.array_equal(getattr(a, f), getattr(b, f)) for f in fields)
            and a.diverged == b.diverged and a.bodies.keys() == b.bodies.keys()
            and all(np.array_equal(a.bodies[k], b.bodies[k]) for k in a.bodies))


def state(model, data, spec=INTEGRATION) -> np.ndarray:
    out = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, out, spec)
    return out


def same_step(model, a, b, spec=INTEGRATION) -> bool:
    """The same state (``spec``) and the same step: positions, contacts and constraint forces."""
    return (np.array_equal(state(model, a, spec), state(model, b, spec)) and np.array_equal(a.xpos, b.xpos)
            and a.ncon == b.ncon and np.array_equal(a.contact.geom, b.contact.geom)
            and np.array_equal(a.contact.frame, b.contact.frame) and np.array_equal(a.efc_force, b.efc_force))


@pytest.fixture(scope="module")
def scene():
    """The grasp scene at rest, balls settled, and a 1.3 s motion that closes the fingers."""
    model = load_model("cup_trash")
    q0 = operator.start_posture(Kinematics(model), None)[0]
    t = np.linspace(0.0, 1.3, 14)
    joints = q0 + np.outer(np.sin(np.pi * t / 1.3), [0.3, -0.2, 0.25, 0.1, -0.4])
    traj = JointTrajectory(t, joints, np.linspace(operator.OPEN_GAP, 0.0, t.size))

    def start():
        data = at_rest(model, q0, operator.OPEN_GAP)
        ge_trial.prepare_scene(model, data, FIXED_PLACEMENT)
        return data

    return model, traj, start


def test_native_playback_is_play_bit_for_bit(scene):
    model, traj, start = scene
    a, b = start(), start()
    log = play(model, a, traj, settle=0.2, track_bodies=("cup", "trash"))
    run = play_native(model, b, traj, SCENE, rate_hz=100.0, settle=0.2, track_bodies=("cup", "trash"),
                      checkpoint_every=100)
    assert run is not None and same_log(run.log, log)
    assert same_step(model, a, b)  # data ends as play() leaves it
    assert run.n_steps == 750 and len(run.time) == 751


def test_any_step_is_recomputed_exactly_from_the_checkpoints(scene):
    model, traj, start = scene
    seen = {}
    wanted = {0, 1, 99, 100, 101, 250, 251, 600, 749}

    def keep(d):  # before step j + 1: the data after step j
        j = int(round(d.time / model.opt.timestep))
        if j in wanted:
            seen[j] = mujoco.MjData(model)
            mujoco.mj_copyData(seen[j], model, d)

    play(model, start(), traj, settle=0.2, on_step=keep)
    run = play_native(model, start(), traj, SCENE, settle=0.2, checkpoint_every=100)
    physics = int(mujoco.mjtState.mjSTATE_FULLPHYSICS | mujoco.mjtState.mjSTATE_WARMSTART)  # play() has set
    for j in [250, 0, 1, 99, 100, 101, 251, 749, 600]:  # the next control by then; out of order: from a
        assert same_step(model, run.data_after(j), seen[j], physics), j  # checkpoint, or going on
    assert np.array_equal(run.qpos[600], seen[600].qpos) and run.time[600] == seen[600].time
    with pytest.raises(InputError, match="expected 0..750"):
        run.data_after(751)


def test_the_probes_read_what_mjdata_holds_after_the_step(scene):
    model, traj, start = scene
    run = play_native(model, start(), traj, SCENE, PROBES, settle=0.2)
    monitor = GraspMonitor(model)
    for j in (0, 5, 400, 750):
        d = run.data_after(j)
        assert np.array_equal(run.probe(Probe("pos", "geom", "cup_bottom"))[j], d.geom_xpos[monitor.ids.cup_bottom])
        assert np.array_equal(run.probe(Probe("zaxis", "body", "cup"))[j], d.xmat[monitor.ids.cup][2::3])
        left = monitor.ids.pads[0]
        on_cup = [(g1 == left and model.geom_bodyid[g2] == monitor.ids.cup) or
                  (g2 == left and model.geom_bodyid[g1] == monitor.ids.cup) for g1, g2 in d.contact.geom]
        assert run.probe(contact("geom", "pad_left", "body", "cup"))[j, 0] == sum(on_cup)


def test_a_model_of_another_scene_or_a_warning_is_left_to_play(scene):
    model, traj, start = scene
    katana = load_model("katana")
    assert play_native(katana, mujoco.MjData(katana), traj, SCENE) is None  # other sizes
    data = start()
    data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number = 1  # play() checks every step then
    assert play_native(model, data, traj, SCENE) is None
    with pytest.raises(InputError, match="kind 'speed'"):
        play_native(model, start(), traj, SCENE, (Probe("speed", "body", "cup"),))


def test_a_diverging_rollout_falls_back_to_play(scene):
    model, traj, start = scene
    bad = load_model("cup_trash")
    act = arm_index(bad).actuators[1]
    bad.actuator_gainprm[act, 0], bad.actuator_biasprm[act, 1] = 1e12, -1e12
    bad.actuator_forcerange[act] = [-1e15, 1e15]
    data = at_rest(bad, traj.joints[0], operator.OPEN_GAP)
    assert play_native(bad, data, traj, SCENE) is None


# --- grasp trials: the record and the log of the Python loop, whichever way a trial ends -------------

def _trial(kind: str):
    """The scripted teacher's plan at the fixed placement, or one spoiled on purpose."""
    model = load_model("cup_trash")
    kin = Kinematics(model)
    q0, p0 = operator.start_posture(kin, None)
    cart, _ = grasp_empty.plan(p0, FIXED_PLACEMENT, Perturbation(), np.random.default_rng(1))
    t, pos, grip = cart.time, cart.position.copy(), cart.gripper.copy()
    bump = lambda tc, width: np.exp(-0.5 * ((t - tc) / width) ** 2)  # noqa: E731
    if kind == "pushes the bin":  # carried 5 cm too low as it reaches the bin
        pos[:, 2] -= 0.05 * bump(9.8, 0.4)
    elif kind == "drops the cup onto the bin":  # carried 9 cm too low
        pos[:, 2] -= 0.09 * bump(9.8, 0.4)
    elif kind == "opens the fingers":
        grip[t > 8.7] = operator.OPEN_GAP
    traj = plan_to_joints(kin, CartesianPlan(t, pos, cart.rotation, grip), q0)
    if kind == "strikes the table":  # joint 2 dips on the way to the cup
        q = traj.joints.copy()
        q[:, 1] -= 0.5 * bump(1.5, 0.3)
        traj = JointTrajectory(t, q, traj.gripper)
    if kind == "diverges":
        act = arm_index(model).actuators[1]
        model.actuator_gainprm[act, 0], model.actuator_biasprm[act, 1] = 1e12, -1e12
        model.actuator_forcerange[act] = [-1e15, 1e15]
    return model, retime_to_speed_limit(traj), q0


@pytest.mark.slow
@pytest.mark.parametrize("kind, failure", [("succeeds", None), ("strikes the table", "collision"),
                                           ("pushes the bin", "collision"), ("opens the fingers", "dropped"),
                                           ("drops the cup onto the bin", "dropped"), ("diverges", "diverged")])
def test_a_native_grasp_trial_is_the_python_trial(kind, failure):
    model, traj, q0 = _trial(kind)
    native = ge_trial.run_trial(model, FIXED_PLACEMENT, traj, q0)
    python = ge_trial.run_trial(model, FIXED_PLACEMENT, traj, q0, native=False)
    assert native.score.failure == failure, native.score
    assert native.score == python.score and same_log(native.log, python.log)
    if kind in ("strikes the table", "pushes the bin", "drops the cup onto the bin"):
        assert max(native.score.max_table_force_n, native.score.max_bin_force_n) > 5.0  # recomputed steps
