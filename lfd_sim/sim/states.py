"""A rollout's MuJoCo states at the sample rate: recorded, saved, set back (replay) and re-simulated.

:class:`StateRecorder` is an ``on_sample`` hook (:func:`lfd_sim.sim.playback.play`) that keeps
``mj_getState(mjSTATE_INTEGRATION)`` of every sample: time, qpos, qvel, act, the solver's warm
start, ctrl and the rest of what the integrator reads, so that a state set back with ``mj_setState``
and stepped with the same controls continues bit for bit. Quantities of the model (grasp-empty's bin
position) are not state: a states file names the task and the condition, whose
:meth:`~lfd_sim.tasks.base.Task.prepare` sets them.

The file (:func:`save_states`): one ``.npz``, ``states`` (n, D) float64, ``state_spec`` (int64, the
``mjtState`` bits), ``rate_hz`` and ``info`` (a JSON string: task, condition, method, seed, trial,
the record).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Iterator, NamedTuple

import mujoco
import numpy as np

from lfd_sim.core.atomic import atomic_path
from lfd_sim.core.errors import InputError, StatesFileError

STATE_SPEC = int(mujoco.mjtState.mjSTATE_INTEGRATION)


def get_state(model: mujoco.MjModel, data: mujoco.MjData, spec: int = STATE_SPEC) -> np.ndarray:
    """``mj_getState`` of ``data``: a (D,) float64 copy of the state ``spec`` names."""
    state = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)
    return state


class StateRecorder:
    """An ``on_sample`` hook collecting the state of every sample; :attr:`states` (n, D) when done."""

    def __init__(self, model: mujoco.MjModel, spec: int = STATE_SPEC) -> None:
        self.model, self.spec = model, spec
        self._rows: list[np.ndarray] = []

    def __call__(self, data: mujoco.MjData) -> None:
        self._rows.append(get_state(self.model, data, self.spec))

    @property
    def states(self) -> np.ndarray:
        return np.array(self._rows).reshape(len(self._rows), -1)


class SavedStates(NamedTuple):
    states: np.ndarray  # (n, D)
    spec: int
    rate_hz: float
    info: dict[str, Any]


def save_states(path: str | os.PathLike[str], states: np.ndarray, rate_hz: float, info: dict[str, Any],
                spec: int = STATE_SPEC) -> Path:
    """Write a states file atomically (see the module's docstring)."""
    path = Path(path)
    if path.suffix != ".npz":
        raise InputError(f"{path}: a states file ends in .npz")
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        np.savez_compressed(f, states=np.asarray(states, dtype=np.float64), state_spec=np.int64(spec),
                            rate_hz=np.float64(rate_hz), info=np.asarray(json.dumps(info, allow_nan=True)))
    return path


def load_states(path: str | os.PathLike[str]) -> SavedStates:
    """Read a states file; :class:`StatesFileError` naming the file and the field otherwise."""
    path = Path(path)
    if not path.is_file():
        raise StatesFileError(f"{path}: no such file; expected a trial's states file (.npz, lfd_sim.sim.states)")
    try:
        f = np.load(path, allow_pickle=False)
    except Exception as exc:  # np.load raises many kinds
        raise StatesFileError(f"{path}: not a readable .npz ({type(exc).__name__}: {exc})") from None
    with f:
        missing = [k for k in ("states", "state_spec", "rate_hz", "info") if k not in getattr(f, "files", [])]
        if missing:
            raise StatesFileError(f"{path}: lacks the arrays {missing}; expected a trial's states file")
        states = f["states"]
        if states.ndim != 2 or states.dtype != np.float64:
            raise StatesFileError(f"{path}: array 'states' has shape {states.shape}, dtype {states.dtype}; expected (n, D) float64")
        return SavedStates(states, int(f["state_spec"]), float(f["rate_hz"]), json.loads(str(f["info"])))


def replay(model: mujoco.MjModel, data: mujoco.MjData, states: np.ndarray, spec: int = STATE_SPEC) -> Iterator[int]:
    """Set each state in turn (``mj_setState`` + ``mj_forward``), yielding its index after each."""
    size = mujoco.mj_stateSize(model, spec)
    if states.ndim != 2 or states.shape[1] != size:
        raise InputError(f"states: shape {states.shape}; expected (n, {size}) for this model and state spec {spec}")
    for i, state in enumerate(states):
        mujoco.mj_setState(model, data, state, spec)
        mujoco.mj_forward(model, data)
        yield i
