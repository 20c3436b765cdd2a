"""A rollout's MuJoCo states at the sample rate: recorded, saved, set back (replay) and re-simulated.

:class:`StateRecorder` is an ``on_sample`` hook (:func:`lfd_sim.sim.playback.play`) that keeps
``mj_getState(mjSTATE_INTEGRATION)`` of every sample: time, qpos, qvel, act, the solver's warm
start, ctrl and the rest of what the integrator reads, so that a state set back with ``mj_setState``
and stepped with the same controls continues bit for bit. Quantities of the model (grasp-empty's bin
position) are not state: a states file names the task and the condition, whose
:meth:`~lfd_sim.tasks.base.Task.prepare` sets them.

The recorder's :meth:`StateRecorder.step`, an ``on_step`` hook, also keeps what every physics step was
given (``mj_getState(mjSTATE_USER)``: the controls, the applied forces, mocap): from a saved state those
inputs step the trial on bit for bit, where the samples' own controls, held for a sample's steps, only
approximate a plan interpolated at every step (:mod:`lfd_sim.eval.diagnose` re-simulates with them).

The file (:func:`save_states`): one ``.npz``, ``states`` (n, D) float64, ``state_spec`` (int64, the
``mjtState`` bits), ``rate_hz`` and ``info`` (a JSON string: task, condition, method, seed, trial,
the record, and ``physics``: the integrator and timestep the trial ran with); where the steps were
recorded also ``inputs`` (m, U) float64, one row per physics step, ``input_spec`` (int64) and
``sample_step`` (n,) int64, how many of those steps came before each state.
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
INPUT_SPEC = int(mujoco.mjtState.mjSTATE_USER)  # what a physics step is given from outside
_I = mujoco.mjtIntegrator
INTEGRATOR_NAMES = {int(_I.mjINT_EULER): "Euler", int(_I.mjINT_RK4): "RK4", int(_I.mjINT_IMPLICIT): "implicit",
                    int(_I.mjINT_IMPLICITFAST): "implicitfast"}  # MJCF's names


def get_state(model: mujoco.MjModel, data: mujoco.MjData, spec: int = STATE_SPEC) -> np.ndarray:
    """``mj_getState`` of ``data``: a (D,) float64 copy of the state ``spec`` names."""
    state = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)
    return state


def integrator_value(name: str, allowed: tuple[str, ...] | None = None) -> int:
    """MuJoCo's ``mjtIntegrator`` value of the MJCF name ``name`` (any case), one of ``allowed`` (default
    every integrator, in MuJoCo's order); :class:`InputError` naming them otherwise."""
    allowed = tuple(INTEGRATOR_NAMES.values()) if allowed is None else allowed
    for value, known in INTEGRATOR_NAMES.items():
        if known in allowed and known.lower() == str(name).lower():
            return value
    raise InputError(f"integrator {name!r}: expected one of {list(allowed)}")


def physics_info(model: mujoco.MjModel) -> dict[str, Any]:
    """What of ``model``'s options a states file records, so that a replay steps as the trial did even
    after a scene changed its integrator: ``{"integrator": MJCF name, "timestep": s}``."""
    return {"integrator": INTEGRATOR_NAMES[int(model.opt.integrator)], "timestep": float(model.opt.timestep)}


class StateRecorder:
    """An ``on_sample`` hook collecting the state of every sample; :attr:`states` (n, D) when done.
    Its :meth:`step`, given as the rollout's ``on_step``, collects every physics step's inputs too."""

    def __init__(self, model: mujoco.MjModel, spec: int = STATE_SPEC) -> None:
        self.model, self.spec = model, spec
        self._rows: list[np.ndarray] = []
        self._inputs: list[np.ndarray] = []
        self._sample_step: list[int] = []

    def __call__(self, data: mujoco.MjData) -> None:
        self._rows.append(get_state(self.model, data, self.spec))
        self._sample_step.append(len(self._inputs))

    def step(self, data: mujoco.MjData) -> None:
        """Keep what the coming physics step is given (called after the controls and forces are set)."""
        self._inputs.append(get_state(self.model, data, INPUT_SPEC))

    @property
    def states(self) -> np.ndarray:
        return np.array(self._rows).reshape(len(self._rows), -1)

    @property
    def inputs(self) -> np.ndarray | None:
        """(m, U) every physics step's inputs, or None where :meth:`step` was never called."""
        return np.array(self._inputs).reshape(len(self._inputs), -1) if self._inputs else None

    @property
    def sample_step(self) -> np.ndarray:
        """(n,) how many recorded physics steps came before each sample."""
        return np.array(self._sample_step, dtype=np.int64)


class SavedStates(NamedTuple):
    states: np.ndarray  # (n, D)
    spec: int
    rate_hz: float
    info: dict[str, Any]
    inputs: np.ndarray | None = None  # (m, U) every physics step's inputs (None: not recorded)
    input_spec: int = INPUT_SPEC
    sample_step: np.ndarray | None = None  # (n,) steps before each state


def save_states(path: str | os.PathLike[str], states: np.ndarray, rate_hz: float, info: dict[str, Any],
                spec: int = STATE_SPEC, inputs: np.ndarray | None = None, sample_step: np.ndarray | None = None,
                input_spec: int = INPUT_SPEC) -> Path:
    """Write a states file atomically (see the module's docstring); ``inputs`` and ``sample_step`` go
    together (a :class:`StateRecorder`'s)."""
    path = Path(path)
    if path.suffix != ".npz":
        raise InputError(f"{path}: a states file ends in .npz")
    states = np.asarray(states, dtype=np.float64)
    extra: dict[str, np.ndarray] = {}
    if (inputs is None) != (sample_step is None):
        raise InputError("save_states: inputs and sample_step go together")
    if inputs is not None:
        _check_steps(str(path), states, np.asarray(inputs), np.asarray(sample_step))
        extra = {"inputs": np.asarray(inputs, dtype=np.float64), "input_spec": np.int64(input_spec),
                 "sample_step": np.asarray(sample_step, dtype=np.int64)}
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        np.savez_compressed(f, states=states, state_spec=np.int64(spec), rate_hz=np.float64(rate_hz),
                            info=np.asarray(json.dumps(info, allow_nan=True)), **extra)
    return path


def _check_steps(name: str, states: np.ndarray, inputs: np.ndarray, sample_step: np.ndarray) -> None:
    if inputs.ndim != 2:
        raise StatesFileError(f"{name}: array 'inputs' has shape {inputs.shape}; expected (m, U), a row a physics step")
    if sample_step.shape != (len(states),):
        raise StatesFileError(f"{name}: array 'sample_step' has shape {sample_step.shape}; expected "
                              f"({len(states)},), one count a state")
    if len(sample_step) and (np.any(np.diff(sample_step) < 0) or sample_step[0] < 0
                             or sample_step[-1] > len(inputs)):
        raise StatesFileError(f"{name}: array 'sample_step' must rise from 0 to at most {len(inputs)} "
                              f"(the rows of 'inputs')")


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
        saved = SavedStates(states, int(f["state_spec"]), float(f["rate_hz"]), json.loads(str(f["info"])))
        if "inputs" in f.files:
            missing = [k for k in ("input_spec", "sample_step") if k not in f.files]
            if missing:
                raise StatesFileError(f"{path}: has 'inputs' but lacks {missing}")
            inputs, sample_step = f["inputs"], f["sample_step"]
            _check_steps(str(path), states, inputs, sample_step)
            saved = saved._replace(inputs=inputs, input_spec=int(f["input_spec"]), sample_step=sample_step)
        return saved


def replay(model: mujoco.MjModel, data: mujoco.MjData, states: np.ndarray, spec: int = STATE_SPEC) -> Iterator[int]:
    """Set each state in turn (``mj_setState`` + ``mj_forward``), yielding its index after each."""
    size = mujoco.mj_stateSize(model, spec)
    if states.ndim != 2 or states.shape[1] != size:
        raise InputError(f"states: shape {states.shape}; expected (n, {size}) for this model and state spec {spec}")
    for i, state in enumerate(states):
        mujoco.mj_setState(model, data, state, spec)
        mujoco.mj_forward(model, data)
        yield i
