"""Why a trial blew up: its saved states read with MuJoCo's own quantities, and re-simulated from before
the blow-up under other integrators (``lfd-sim replay STATES --diagnose``).

A ``diverged`` record says that MuJoCo's state went non-finite, not why. The saved states of the trial
(:mod:`lfd_sim.sim.states`, 100 Hz) hold what led there: every free body's spin and speed, the contacts
and how deep they press. :func:`diagnose` reads them, finds the *onset* (the first sample where a free
body spins faster than ``spin_limit``, or the state is non-finite), and re-simulates the seconds before
it under each integrator asked for, from the same saved state and with the same inputs, so that a growth
the integrator makes (implicitfast's explicit gyroscopic term on a light body spinning in free flight) is
told from one the contacts make. The inputs are every physics step's own where the file recorded them
(:meth:`lfd_sim.sim.states.StateRecorder.step`: the trial's integrator then steps on bit for bit, which
the diagnosis checks and reports), else each sample's control held for that sample's steps (an
approximation of a plan interpolated at every step: a chaotic run-up, balls tumbling in a cup, may then
not blow up again under any integrator).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from lfd_sim.sim.states import INTEGRATOR_NAMES as NAMES
from lfd_sim.sim.states import get_state, integrator_value, load_states
from lfd_sim.eval.replay import scene_for

# [rad/s] a 66 mm cup at 100 rad/s has a rim speed of 3.3 m/s: no grip, push or fall of these scenes gives that
SPIN_LIMIT = 100.0
LOOKBACK_S = 1.0  # [s] re-simulated before the onset
AFTER_S = 1.0  # [s] and after it (at most to the end of the record)
INTEGRATORS = ("implicitfast", "implicit", "RK4", "Euler")


@dataclass(frozen=True)
class Run:
    """One integrator's re-simulation: the watched body's peak spin [rad/s] and when [s], the first
    MuJoCo warning (bad acceleration, instability) and when, and whether the state went non-finite."""

    integrator: str
    peak_spin: float
    peak_time: float
    warning: str | None
    warning_time: float | None
    nonfinite_time: float | None
    reproduced: bool | None = None  # the trial's own integrator on its recorded steps: every saved state again, bit for bit


@dataclass(frozen=True)
class Diagnosis:
    """What the saved states say (:func:`diagnose`)."""

    path: str
    info: dict[str, Any]
    integrator: str  # the trial's own
    time: np.ndarray  # (n,) [s] of each saved state
    spin: np.ndarray  # (n,) [rad/s] the fastest free body's angular speed (nan: a non-finite state)
    spin_body: list[str]  # (n,) its name
    depth: np.ndarray  # (n,) [m] the deepest contact penetration (0: none)
    ncon: np.ndarray  # (n,) contacts
    onset: int | None  # the first sample over the spin limit or non-finite; None: none
    body: str | None  # the body the re-simulations watch (the onset's, else the fastest overall)
    start_time: float = 0.0
    end_time: float = 0.0
    deepest: list[str] = field(default_factory=list)  # (n,) the deepest contact's pair, "geom/geom" ("" none)
    runs: list[Run] = field(default_factory=list)
    step_exact: bool = False  # re-simulated with every physics step's recorded inputs


def _free_bodies(model: mujoco.MjModel) -> list[tuple[str, int]]:
    """(body name, its free joint's first dof) of every free body."""
    out = []
    for j in range(model.njnt):
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
            body = int(model.jnt_bodyid[j])
            out.append((mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body) or f"body {body}",
                        int(model.jnt_dofadr[j])))
    return out


def _geom_name(model: mujoco.MjModel, g: int) -> str:
    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g)
    return name or (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, int(model.geom_bodyid[g])) or f"geom {g}")


def _pair(model: mujoco.MjModel, data: mujoco.MjData) -> str:
    """The deepest contact's two geoms (a geom without a name by its body's)."""
    k = int(np.argmin(data.contact.dist[:data.ncon]))
    return f"{_geom_name(model, int(data.contact.geom1[k]))}/{_geom_name(model, int(data.contact.geom2[k]))}"


def _spin(data: mujoco.MjData, dof: int) -> float:
    w = data.qvel[dof + 3:dof + 6]  # a free joint's angular velocity (its body's frame)
    return float(np.sqrt(w.dot(w)))


def diagnose(path: str | Path, integrators: tuple[str, ...] = INTEGRATORS, spin_limit: float = SPIN_LIMIT,
             lookback_s: float = LOOKBACK_S, after_s: float = AFTER_S) -> Diagnosis:
    """Read the states file ``path`` (its task's scene as the trial played it) and re-simulate around the
    onset under each of ``integrators`` (see the module's docstring)."""

    values = [integrator_value(name, INTEGRATORS) for name in integrators]  # bad names fail before any work
    saved = load_states(path)
    model, data = scene_for(saved.info)
    free = _free_bodies(model)
    n = len(saved.states)
    time, spin, depth = np.zeros(n), np.zeros(n), np.zeros(n)
    ncon = np.zeros(n, dtype=int)
    names: list[str] = []
    pairs: list[str] = []
    onset = None
    for i, state in enumerate(saved.states):
        mujoco.mj_setState(model, data, state, saved.spec)
        time[i] = data.time
        if not np.all(np.isfinite(state)):
            spin[i], depth[i] = np.nan, np.nan
            names.append("")
            pairs.append("")
            onset = i if onset is None else onset
            continue
        mujoco.mj_forward(model, data)
        speeds = [_spin(data, dof) for _, dof in free]
        k = int(np.argmax(speeds)) if speeds else -1
        spin[i] = speeds[k] if speeds else 0.0
        names.append(free[k][0] if speeds else "")
        ncon[i] = data.ncon
        depth[i] = max(0.0, -float(np.min(data.contact.dist[:data.ncon]))) if data.ncon else 0.0
        pairs.append(_pair(model, data) if data.ncon else "")
        if onset is None and spin[i] > spin_limit:
            onset = i
    finite = np.isfinite(spin)
    if onset is not None and names[onset]:
        body = names[onset]
    elif finite.any() and free:
        body = names[int(np.nanargmax(np.where(finite, spin, -1.0)))]
    else:
        body = free[0][0] if free else None
    trial_integrator = NAMES[int(model.opt.integrator)]
    center = onset if onset is not None else (int(np.nanargmax(np.where(finite, spin, -1.0))) if finite.any() else 0)
    start = max(0, center - int(round(lookback_s * saved.rate_hz)))
    while start > 0 and not np.all(np.isfinite(saved.states[start])):
        start -= 1
    end = min(n - 1, center + int(round(after_s * saved.rate_hz)))
    exact = saved.inputs is not None
    diagnosis = Diagnosis(str(path), saved.info, trial_integrator, time, spin, names, depth, ncon, onset, body,
                          float(time[start]), float(time[end]), deepest=pairs, step_exact=exact)
    if body is None or end <= start:
        return diagnosis
    dof = dict(free)[body]
    steps = max(1, int(round(1.0 / (saved.rate_hz * model.opt.timestep))))
    scratch = mujoco.MjData(model)
    for name, value in zip(integrators, values):
        m = copy.copy(model)
        m.opt.integrator = value
        d = mujoco.MjData(m)
        mujoco.mj_setState(m, d, saved.states[start], saved.spec)
        peak, peak_t, warning, warning_t, nonfinite_t = 0.0, float(d.time), None, None, None
        counts = [int(d.warning[w].number) for w in range(len(d.warning))]
        own = value == int(model.opt.integrator)
        same = exact and own
        for i in range(start + 1, end + 1):
            if exact:
                for k in range(int(saved.sample_step[i - 1]), int(saved.sample_step[i])):
                    mujoco.mj_setState(m, d, saved.inputs[k], saved.input_spec)
                    mujoco.mj_step(m, d)
            else:
                mujoco.mj_setState(model, scratch, saved.states[i], saved.spec)
                if np.all(np.isfinite(scratch.ctrl)):
                    d.ctrl[:] = scratch.ctrl
                for _ in range(steps):
                    mujoco.mj_step(m, d)
            now = [int(d.warning[w].number) for w in range(len(d.warning))]
            if warning is None and now != counts:
                w = next(w for w in range(len(now)) if now[w] != counts[w])
                warning, warning_t = mujoco.mjtWarning(w).name.removeprefix("mjWARN_"), float(d.time)
            counts = now
            if same and not np.array_equal(get_state(m, d, saved.spec), saved.states[i], equal_nan=True):
                same = False
            if not np.all(np.isfinite(d.qvel)):
                nonfinite_t = float(d.time)
                break
            s = _spin(d, dof)
            if s > peak:
                peak, peak_t = s, float(d.time)
        diagnosis.runs.append(Run(name, peak, peak_t, warning, warning_t, nonfinite_t,
                                  reproduced=same if exact and own else None))
    return diagnosis


def report(dx: Diagnosis) -> str:
    """The diagnosis as text: the trial, the run-up to the onset, and the integrators' re-simulations."""
    spec, record = dx.info.get("spec", {}), dx.info.get("record", {})
    lines = [f"{dx.path}: {spec.get('task', '?')}, {spec.get('method', '?')}, set {spec.get('demo_set', 0)} "
             f"trial {spec.get('trial', '?')}: {record.get('failure') or 'success'}"
             + (f" ({record['detail']})" if record.get("detail") else ""),
             f"integrator of the trial: {dx.integrator}; {len(dx.time)} saved states, "
             f"{dx.time[0]:.2f}-{dx.time[-1]:.2f} s"]
    finite = np.isfinite(dx.spin)
    if finite.any():
        k = int(np.nanargmax(np.where(finite, dx.spin, -1.0)))
        before = dx.depth[:dx.onset] if dx.onset else dx.depth
        deepest = f"{1e3 * float(np.nanmax(before)):.1f} mm" if len(before) else "-"
        lines.append(f"fastest free body: {dx.spin_body[k]}, {dx.spin[k]:.1f} rad/s at t = {dx.time[k]:.2f} s; "
                     f"deepest contact{' before the onset' if dx.onset else ''}: {deepest}")
    if dx.onset is None:
        lines.append(f"no onset: no free body spins faster than {SPIN_LIMIT:.0f} rad/s and every state is finite")
    else:
        what = ("a non-finite state" if not np.isfinite(dx.spin[dx.onset])
                else f"{dx.spin_body[dx.onset]} spins {dx.spin[dx.onset]:.1f} rad/s")
        lines.append(f"onset at t = {dx.time[dx.onset]:.2f} s: {what}")
        lines.append("run-up (every 0.1 s, then every sample): t [s], fastest body, spin [rad/s], contacts, "
                     "deepest [mm] and its pair")
        rate = 1.0 / (dx.time[1] - dx.time[0]) if len(dx.time) > 1 and dx.time[1] > dx.time[0] else 1.0
        every = max(1, int(round(0.1 * rate)))
        shown = sorted(set(range(max(0, dx.onset - 10 * every), dx.onset, every))
                       | set(range(max(0, dx.onset - every), min(len(dx.time), dx.onset + 2))))
        for i in shown:
            pair = dx.deepest[i] if i < len(dx.deepest) else ""
            lines.append(f"  {dx.time[i]:7.2f}  {dx.spin_body[i] or '-':>12}  {dx.spin[i]:8.1f}  {dx.ncon[i]:3d}  "
                         f"{1e3 * dx.depth[i]:6.2f}  {pair or '-'}")
    if dx.runs:
        how = ("every physics step's recorded inputs" if dx.step_exact
               else "each sample's control held for its steps (the file has no per-step inputs)")
        lines.append(f"re-simulated {dx.start_time:.2f}-{dx.end_time:.2f} s from the saved state with {how}; "
                     f"watched: {dx.body}")
        for r in dx.runs:
            if r.reproduced is not None:
                lines.append(f"the trial's {r.integrator} on its recorded steps "
                             + ("reproduces every saved state of the window bit for bit" if r.reproduced
                                else "departs from the saved states: the replay is not the trial's"))
        lines.append("| integrator | peak spin [rad/s] | at t [s] | first warning | non-finite at t [s] |")
        lines.append("|---|---|---|---|---|")
        for r in dx.runs:
            own = " (the trial's)" if r.integrator.lower() == dx.integrator.lower() else ""
            warn = f"{r.warning} at {r.warning_time:.2f}" if r.warning else "-"
            gone = "-" if r.nonfinite_time is None else f"{r.nonfinite_time:.2f}"
            lines.append(f"| {r.integrator}{own} | {r.peak_spin:.1f} | {r.peak_time:.2f} | {warn} | {gone} |")
    return "\n".join(lines) + "\n"
