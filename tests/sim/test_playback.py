"""The position servos follow a 90 deg/s ramp; divergence is detected, not hidden."""

import mujoco
import numpy as np

from lfd_sim.sim.model import SPEED_LIMIT, arm_index, load_model
from lfd_sim.sim.playback import JointTrajectory, play

# Measured: with the feedforward lead, the worst error in the ramp's steady part is 0.02 deg
# (0.6 deg during the 0.1 s after the velocity jump). The test allows 0.25 deg, ten times the
# steady figure.
RAMP_TOLERANCE = np.deg2rad(0.25)


def test_servos_follow_a_90_deg_per_s_ramp():
    model = load_model("katana")
    data = mujoco.MjData(model)
    index = arm_index(model)
    q0 = np.array([np.pi - 0.6, 0.1, 1.4, 1.6, np.pi - 0.6])
    data.qpos[index.qpos] = q0
    t = np.linspace(0, 1.4, 141)
    ramp = SPEED_LIMIT * np.clip(t - 0.2, 0, 0.8)  # 72 degrees at 90 deg/s on every joint
    traj = JointTrajectory(t, q0 + ramp[:, None], np.full(t.size, 0.03))
    data.ctrl[index.actuators] = q0
    log = play(model, data, traj)
    assert log.diverged is None
    steady = (log.time > 0.45) & (log.time < 0.95)
    err = np.abs(log.joints[steady] - np.interp(log.time[steady], t, ramp)[:, None] - q0)
    assert err.max() < RAMP_TOLERANCE, np.rad2deg(err.max(axis=0))
    assert np.abs(log.joints[-1] - traj.joints[-1]).max() < np.deg2rad(0.05)


def test_nan_state_is_reported_as_divergence():
    model = load_model("katana")
    data = mujoco.MjData(model)
    t = np.linspace(0, 0.5, 6)
    traj = JointTrajectory(t, np.tile([3.0, 1.0, 2.0, 2.5, 3.0], (6, 1)), np.full(6, 0.03))

    def inject(d):
        if d.time > 0.2:
            d.qvel[0] = np.inf

    log = play(model, data, traj, on_step=inject)
    assert log.diverged is not None and "diverged" in log.diverged
    assert log.time[-1] < 0.25
