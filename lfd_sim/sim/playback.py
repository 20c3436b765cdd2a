"""Actuated playback: a joint trajectory drives the arm's position servos in MuJoCo.

Nothing is teleported: the only inputs are actuator controls. Every step is checked for
divergence (MuJoCo's warning counters, which flag a non-finite state; the state itself at every
sample), which ends the rollout with :class:`~lfd_sim.core.errors.SimulationDiverged` naming the reason.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import mujoco
import numpy as np
from scipy.interpolate import CubicSpline

from lfd_sim.core.errors import InputError, SimulationDiverged
from lfd_sim.sim.model import ArmIndex, arm_index, body_id

RATE_HZ = 100.0  # [Hz] the Katana's encoder sampling rate in the thesis (section 4.1): demonstrations and playback

# Warnings that mean the physics can no longer be trusted.
_FATAL_WARNINGS = {
    mujoco.mjtWarning.mjWARN_BADQPOS: "non-finite qpos",
    mujoco.mjtWarning.mjWARN_BADQVEL: "non-finite qvel",
    mujoco.mjtWarning.mjWARN_BADQACC: "non-finite qacc (simulation unstable)",
    mujoco.mjtWarning.mjWARN_BADCTRL: "non-finite ctrl",
    mujoco.mjtWarning.mjWARN_CNSTRFULL: "constraint buffer full",
    mujoco.mjtWarning.mjWARN_CONTACTFULL: "contact buffer full",
    mujoco.mjtWarning.mjWARN_INERTIA: "non-positive inertia",
}


@dataclass(frozen=True)
class JointTrajectory:
    """Commanded trajectory of the arm and gripper.

    time: (n,) [s], strictly increasing; joints: (n, 5) [rad]; gripper: (n,) commanded per-finger gap [m].
    """

    time: np.ndarray
    joints: np.ndarray
    gripper: np.ndarray

    def __post_init__(self) -> None:
        t, q, g = (np.asarray(x, dtype=float) for x in (self.time, self.joints, self.gripper))
        if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0):
            raise InputError(f"trajectory time: expected (n,) strictly increasing with n >= 2, got shape {t.shape}")
        if q.shape != (t.size, 5):
            raise InputError(f"trajectory joints: expected shape ({t.size}, 5), got {q.shape}")
        if g.shape != (t.size,):
            raise InputError(f"trajectory gripper: expected shape ({t.size},), got {g.shape}")
        for name, arr in (("time", t), ("joints", q), ("gripper", g)):
            if not np.all(np.isfinite(arr)):
                raise InputError(f"trajectory {name}: contains NaN or inf")
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "joints", q)
        object.__setattr__(self, "gripper", g)

    @property
    def duration(self) -> float:
        return float(self.time[-1] - self.time[0])

    def max_joint_speed(self) -> np.ndarray:
        """(5,) largest |d theta / dt| [rad/s] of the interpolating spline, per joint."""
        ts = np.linspace(self.time[0], self.time[-1], max(200, 4 * self.time.size))
        return np.abs(self.spline()(ts, 1)).max(axis=0)

    def spline(self) -> CubicSpline:
        """C2 interpolation of joints and gripper, (n, 6), clamped (zero velocity) at both ends."""
        return CubicSpline(self.time, np.column_stack([self.joints, self.gripper]), bc_type="clamped")


def at_rest(model: mujoco.MjModel, joints: np.ndarray, gripper: float) -> mujoco.MjData:
    """A fresh MjData with the arm resting at ``joints`` (5,) [rad], fingers at ``gripper`` [m], servos holding there."""
    data = mujoco.MjData(model)
    set_rest(model, data, joints, gripper)
    return data


def set_rest(model: mujoco.MjModel, data: mujoco.MjData, joints: np.ndarray, gripper: float) -> None:
    """Reset ``data`` (mj_resetData) and rest the arm at ``joints`` (5,) [rad], fingers at ``gripper`` [m]
    (what :func:`at_rest` does to a fresh MjData; an environment's reset does it to its own)."""
    mujoco.mj_resetData(model, data)
    index = arm_index(model)
    data.qpos[index.qpos] = joints
    data.qpos[index.gripper_qpos] = gripper
    data.ctrl[index.actuators] = joints
    data.ctrl[index.gripper_actuator] = gripper


def servo_lead(model: mujoco.MjModel, index: ArmIndex | None = None) -> np.ndarray:
    """Feedforward lead (5,) [s] of each arm servo: (kv + joint damping) / kp.

    A position servo with damping lags a ramp by this much; commanding the reference this far ahead
    cancels the lag (a standard velocity feedforward written as a time shift).
    """
    index = index or arm_index(model)
    kp = model.actuator_gainprm[index.actuators, 0]
    kv = -model.actuator_biasprm[index.actuators, 2]
    return (kv + model.dof_damping[index.dof]) / kp


def sample_every(model: mujoco.MjModel, rate_hz: float) -> int:
    """Physics steps between two samples of :func:`play` at ``rate_hz`` [Hz]."""
    return max(1, int(round(1.0 / (rate_hz * model.opt.timestep))))


_FATAL_INDEX = np.array([int(w) for w in _FATAL_WARNINGS])


def check_state(model: mujoco.MjModel, data: mujoco.MjData, time: float | None = None) -> None:
    """Raise SimulationDiverged if MuJoCo warned of instability or the state is not finite.

    MuJoCo resets a diverged state (mj_resetData: qpos0, and the clock to 0) and carries on; its
    warning counters are the only trace, so :func:`play` reads them after every step and calls this
    when they move, passing ``time``, the end of the step [s] (``data.time`` has been reset by then).
    """
    counts = data.warning.number
    t = data.time if time is None else time
    if counts[_FATAL_INDEX].any():
        first = _FATAL_INDEX[np.flatnonzero(counts[_FATAL_INDEX])[0]]
        raise SimulationDiverged(f"diverged at t = {t:.3f} s: {_FATAL_WARNINGS[mujoco.mjtWarning(first)]}")
    if not (np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()):
        raise SimulationDiverged(f"diverged at t = {t:.3f} s: non-finite state")


def servo_controls(model: mujoco.MjModel, trajectory: JointTrajectory, settle: float = 0.0,
                   feedforward: bool = True) -> np.ndarray:
    """The servo commands (n_steps, 6) [rad, m] of every physics step of :func:`play`, in the order of
    :func:`servo_actuators`: the reference at the time the step ends, plus the servo lead (the last
    command held for ``settle`` [s] after the trajectory's end)."""
    index = arm_index(model)
    spline = trajectory.spline()
    t0_traj, t_end = trajectory.time[0], trajectory.time[-1]
    lead = np.append(servo_lead(model, index), 0.0) if feedforward else np.zeros(6)
    dt = model.opt.timestep
    n_steps = int(round((trajectory.duration + settle) / dt))
    t_steps = t0_traj + dt * np.arange(1, n_steps + 1)
    ctrl = spline(np.clip(t_steps[:, None] + lead[None, :], t0_traj, t_end).ravel()).reshape(n_steps, 6, 6)
    cols = np.arange(6)
    return ctrl[:, cols, cols]  # (n_steps, 6): joint j's spline at joint j's lead


def servo_actuators(index: ArmIndex) -> np.ndarray:
    """(6,) actuator ids of the five joints and the gripper: the columns of :func:`servo_controls`."""
    return np.append(index.actuators, index.gripper_actuator)


@dataclass(frozen=True)
class PlaybackLog:
    """What the simulated sensors read during a rollout, at ``rate_hz``.

    time (n,) [s]; joints (n, 5) [rad]; gripper (n,) per-finger gap [m]; tcp_pos (n, 3) [m];
    tcp_quat (n, 4) (w, x, y, z); bodies: name -> (n, 3) positions [m] of the tracked bodies;
    diverged: the reason if the rollout ended early, else None.
    """

    time: np.ndarray
    joints: np.ndarray
    gripper: np.ndarray
    tcp_pos: np.ndarray
    tcp_quat: np.ndarray
    bodies: dict[str, np.ndarray]
    diverged: str | None


def play(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    trajectory: JointTrajectory,
    rate_hz: float = 100.0,
    settle: float = 0.0,
    track_bodies: tuple[str, ...] = (),
    feedforward: bool = True,
    on_step: Callable[[mujoco.MjData], None] | None = None,
    on_sample: Callable[[mujoco.MjData], None] | None = None,
) -> PlaybackLog:
    """Drive the servos along ``trajectory`` from ``data``'s current state; record at ``rate_hz``.

    The trajectory's time is measured from ``data.time`` at the call. After its end the last
    command is held for ``settle`` [s]. ``on_step`` is called before every physics step, after the
    controls are set (for fault injection), ``on_sample`` at every recorded sample (video frames).
    A divergence stops the rollout and is reported in ``PlaybackLog.diverged``, never raised.
    """
    if rate_hz <= 0:
        raise InputError(f"rate_hz: expected > 0, got {rate_hz}")
    index = arm_index(model)
    dt = model.opt.timestep
    every = sample_every(model, rate_hz)
    body_ids = {name: body_id(model, name) for name in track_bodies}
    rows: list[tuple] = []
    start = data.time
    act = servo_actuators(index)
    diverged = None

    def sample() -> None:
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, data.site_xmat[index.tcp])
        rows.append((data.time - start, data.qpos[index.qpos].copy(), float(data.qpos[index.gripper_qpos[0]]),
                     data.site_xpos[index.tcp].copy(), quat,
                     {name: data.xpos[i].copy() for name, i in body_ids.items()}))
        if on_sample is not None:
            on_sample(data)

    mujoco.mj_forward(model, data)
    sample()
    ctrl_all = servo_controls(model, trajectory, settle, feedforward)  # (n_steps, 6), every step's command at once
    n_steps = len(ctrl_all)
    counts = data.warning.number  # a live view of MuJoCo's warning counters
    for step in range(1, n_steps + 1):
        data.ctrl[act] = ctrl_all[step - 1]
        try:
            if on_step is not None:
                on_step(data)
            before = data.time
            mujoco.mj_step(model, data)
            # MuJoCo flags a non-finite state itself (and resets it), so its counters, read every step,
            # catch a divergence; the full check, which names the reason, runs when they move and at samples
            if step % every == 0 or counts.any():
                check_state(model, data, before + dt)
        except SimulationDiverged as exc:
            diverged = str(exc)
            break
        if step % every == 0:
            sample()
    if not rows:
        raise AssertionError("playback recorded no sample")  # invariant: the first sample is always taken
    time, joints, grip, pos, quat, bodies = zip(*rows)
    return PlaybackLog(np.array(time), np.array(joints), np.array(grip), np.array(pos), np.array(quat),
                       {name: np.array([b[name] for b in bodies]) for name in body_ids}, diverged)
