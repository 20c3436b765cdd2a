"""Behaviour cloning through robomimic's own implementation: the methods ``bc`` and ``bc-rnn``.

Nothing of BC is re-written here. :func:`learn_bc` and :func:`learn_bc_rnn` export the demonstrations
with lfd_sim's own robomimic exporter (:mod:`lfd_sim.data.robomimic`, to a temporary folder), build a
robomimic 0.3.0 config (``config_factory("bc")``; BC-RNN is the same config with ``algo.rnn.enabled``),
and train robomimic's algorithm (``algo_factory``) on robomimic's ``SequenceDataset`` with
``TrainUtils.run_epoch``, as robomimic's ``scripts/train.py`` does, on the CPU. The learned policy is
robomimic's ``RolloutPolicy`` (its observation normalisation, then ``get_action``), wrapped in a
controller (:class:`RobomimicController`, ``reset``/``act``, docs/how-to/plug-in.md) that the harness
plays through the task's environment at 100 Hz.

**The low-dimensional observation** (robomimic's ``low_dim`` modality; the export's keys): ``joints``
(5,) [rad], ``gripper`` (1,) per-finger opening [m], ``tcp_pos`` (3,) [m], ``tcp_quat`` (4,) (w, x, y, z),
``time`` (1,) [s] since the start, and ``<object>_pos`` (3,) [m] of each of the task's objects
(grasp-empty: ``cup_pos``, ``trash_pos``; the figure eight has none). The export stores an object's
*initial* position on every row (where the demonstration found it), so the controller gives the policy
the object positions of the episode's first observation (as perceived, :mod:`lfd_sim.envs.control`),
held for the episode, and ``time`` as its control steps times 0.01 s (a demonstration's time starts at
0, as an episode's does). Observation normalisation is robomimic's own (``train.hdf5_normalize_obs``:
the per-dimension mean and standard deviation + 1e-3 of the training observations, applied by
``RolloutPolicy``).

**Actions** (6,): the export's, five joint position targets [rad] with the servos' lead and the
per-finger gripper command [m]. robomimic 0.3.0 squashes every actor's output with tanh (actions in
[-1, 1], as robosuite's delta actions are) and has no action normalisation of its own, so each action
dimension is mapped affinely from the training actions' range onto [-:data:`ACTION_HEADROOM`,
+ACTION_HEADROOM] in the temporary file (:func:`action_scaling`; the headroom keeps the demonstrated
extremes reachable without saturating tanh) and mapped back in ``act``: the min-max normalisation that
later robomimic versions apply themselves.

**Data.** All demonstrations train (``hdf5_filter_key`` None, no validation): the export's ``mask/valid``
holds back one demonstration in ten, which of 4 would leave 3, and robomimic 0.3.0 cannot normalise
observations while validating; the harness's trials at new placements are the test.

**Hyperparameters** (:class:`BCSettings`, :data:`BC` and :data:`BC_RNN`). robomimic's defaults for
low-dimensional BC (MLP (1024, 1024); LSTM 2 x 400, horizon 10; batch 100; Adam 1e-4; 2000 epochs of
100 gradient steps, 200 000 steps, hours on a GPU) are sized for 200 demonstrations and a GPU. Here
there are 4 to 20 demonstrations (about 1500 samples each at 100 Hz), a shared CPU, and the figure
eight learns afresh for every trial, so the budget is about a minute of training per learn on one CPU
thread (measured 60 to 80 ms a gradient step with the machine's two cores shared): BC an MLP
(256, 256), batch 100, Adam 1e-3 (ten times robomimic's rate, for the short budget), 1000 steps (about
16 passes over 4 demonstrations); BC-RNN an LSTM 2 x 100 with horizon 10 (= ``train.seq_length``,
robomimic's pairing), an MLP head (256,), batch 32 sequences, Adam 1e-3, 500 steps (160 000 frames,
25 passes). L2 loss on the actions, robomimic's default; deterministic policies (no GMM). These are
stated choices for this budget, not tuned; each learn's cost and first and last epoch loss are in the
controller's ``info``. At rollout robomimic's BC-RNN restarts its hidden state every ``horizon``
steps (``BC_RNN.get_action``, 0.1 s here), as it was trained on sequences of that length.

**Randomness.** Everything from the method's ``seed``: ``config.train.seed``, and torch's generator
(weights, the loader's shuffling) seeded with it inside :func:`torch.random.fork_rng`, so that the host
process's torch state is left as it was; training runs on one CPU thread with deterministic algorithms
(restored afterwards), so the same seed gives the same weights and the same actions.

robomimic 0.3.0 and torch are the optional extra ``pip install 'lfd_sim[robomimic]'``; without them
the methods are skipped by the harness with that reason, and calling the learn functions raises
:class:`~lfd_sim.core.errors.OptionalDependencyError` naming the extra.
"""

from __future__ import annotations

import contextlib
import importlib
import io
import os
import sys
import tempfile
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from lfd_sim.core.errors import OptionalDependencyError
from lfd_sim.envs.control import CONTROL_TIMESTEP

EXTRA = "robomimic"
INSTALL = f"pip install 'lfd_sim[{EXTRA}]'"
ACTION_HEADROOM = 0.9  # the training actions' range maps onto [-0.9, 0.9]: tanh (-1, 1) with room to spare
MIN_HALF_RANGE = 1e-4  # [rad or m] a dimension that never moves (the figure eight's gripper) is scaled by this
ROBOT_OBS = ("joints", "gripper", "tcp_pos", "tcp_quat", "time")  # the export's keys (:mod:`lfd_sim.data.robomimic`)


@dataclass(frozen=True)
class BCSettings:
    """One BC variant's robomimic hyperparameters (see the module's docstring for why these).

    rnn: BC-RNN (``algo.rnn.enabled``) or BC with an MLP; actor_layer_dims: the MLP (after the RNN, if
    any); rnn_hidden_dim, rnn_num_layers, rnn_horizon: the LSTM and its unroll length (= seq_length);
    batch_size; learning_rate: Adam's, constant; gradient_steps: in all, run as epochs of
    ``steps_per_epoch`` (``experiment.epoch_every_n_steps``)."""

    rnn: bool = False
    actor_layer_dims: tuple[int, ...] = (256, 256)
    rnn_hidden_dim: int = 100
    rnn_num_layers: int = 2
    rnn_horizon: int = 10
    batch_size: int = 100
    learning_rate: float = 1e-3
    gradient_steps: int = 1000
    steps_per_epoch: int = 100


BC = BCSettings()
BC_RNN = BCSettings(rnn=True, actor_layer_dims=(256,), batch_size=32, gradient_steps=500)


class ActionScaling(NamedTuple):
    """The affine map between actions (6,) [rad, m] and the policy's tanh range: ``scaled = (action -
    center) / half_range``; center, half_range (6,)."""

    center: np.ndarray
    half_range: np.ndarray

    def to_policy(self, actions: np.ndarray) -> np.ndarray:
        return (actions - self.center) / self.half_range

    def to_action(self, scaled: np.ndarray) -> np.ndarray:
        return self.center + self.half_range * scaled


def action_scaling(actions: list[np.ndarray], headroom: float = ACTION_HEADROOM,
                   min_half_range: float = MIN_HALF_RANGE) -> ActionScaling:
    """Min-max scaling of ``actions`` (each (T_i, 6)) onto [-``headroom``, ``headroom``] per dimension;
    a dimension whose range is below 2 ``min_half_range`` is scaled by ``min_half_range``."""
    stacked = np.vstack(actions)  # (sum T_i, 6)
    lo, hi = stacked.min(axis=0), stacked.max(axis=0)
    half = np.maximum((hi - lo) / 2.0, min_half_range) / headroom
    return ActionScaling((lo + hi) / 2.0, half)


def obs_keys(object_names: Any) -> list[str]:
    """The policy's observation keys for a task with ``object_names``: :data:`ROBOT_OBS` and ``<object>_pos``."""
    return list(ROBOT_OBS) + [f"{name}_pos" for name in object_names]


def _hide_triton_beside_mesa() -> None:
    """Keep torch from importing triton where MuJoCo renders through Mesa (``MUJOCO_GL`` egl or osmesa).

    dm_control opens its EGL display when it is imported, and triton's compiled LLVM (``triton._C``),
    which torchvision's import pulls in through torch, then segfaults on loading beside Mesa's llvmpipe
    (measured with torch 2.14.1 and triton in robomimic's venv: ``import lfd_sim.envs; import torchvision``
    crashes; imported before MuJoCo, or without triton, it does not). Training here runs on the CPU and
    never uses triton (the GPU kernel compiler), so, if triton is not imported yet, ``import triton`` is
    made to fail for this process (``sys.modules["triton"] = None``), which torch treats as triton absent."""
    if os.environ.get("MUJOCO_GL", "").strip().lower() in ("egl", "osmesa") and "triton" not in sys.modules:
        sys.modules["triton"] = None  # type: ignore[assignment]


def _robomimic() -> None:
    _hide_triton_beside_mesa()
    try:
        importlib.import_module("torch")
        importlib.import_module("robomimic")
    except ImportError as exc:
        raise OptionalDependencyError(f"methods bc and bc-rnn train with robomimic 0.3.0 and torch, which are not "
                                      f"installed ({exc}): {INSTALL}") from None


@contextlib.contextmanager
def _one_thread() -> Iterator[None]:
    """Torch on one CPU thread, the host's thread count restored after."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(threads)


@contextlib.contextmanager
def _torch_session(seed: int) -> Iterator[None]:
    """Torch seeded with ``seed`` on one deterministic CPU thread; the host's torch state restored after."""
    import torch

    deterministic = torch.are_deterministic_algorithms_enabled()
    with torch.random.fork_rng(devices=[]), _one_thread():
        torch.manual_seed(seed)
        torch.use_deterministic_algorithms(True)
        try:
            yield
        finally:
            torch.use_deterministic_algorithms(deterministic)


def _config(path: Path, keys: list[str], settings: BCSettings, seed: int) -> Any:
    from robomimic.config import config_factory

    config = config_factory("bc")
    with config.values_unlocked():
        config.train.data = str(path)
        config.train.output_dir = str(path.parent)
        config.train.cuda = False
        config.train.seed = int(seed)
        config.train.num_data_workers = 0
        config.train.hdf5_cache_mode = "low_dim"  # "all" caches items normalised by 0.3.0 (see _normalising_collate)
        config.train.hdf5_normalize_obs = True
        config.train.hdf5_filter_key = None
        config.train.hdf5_validation_filter_key = None
        config.train.dataset_keys = ("actions",)
        config.train.batch_size = settings.batch_size
        config.train.seq_length = settings.rnn_horizon if settings.rnn else 1
        config.train.num_epochs = -(-settings.gradient_steps // settings.steps_per_epoch)
        config.experiment.validate = False
        config.experiment.epoch_every_n_steps = settings.steps_per_epoch
        config.experiment.rollout.enabled = False
        config.experiment.save.enabled = False
        config.experiment.logging.terminal_output_to_txt = False
        config.experiment.logging.log_tb = False
        config.observation.modalities.obs.low_dim = list(keys)
        config.observation.modalities.obs.rgb = []
        config.algo.actor_layer_dims = tuple(settings.actor_layer_dims)
        config.algo.optim_params.policy.learning_rate.initial = settings.learning_rate
        config.algo.optim_params.policy.learning_rate.epoch_schedule = []
        config.algo.rnn.enabled = settings.rnn
        config.algo.rnn.horizon = settings.rnn_horizon
        config.algo.rnn.hidden_dim = settings.rnn_hidden_dim
        config.algo.rnn.num_layers = settings.rnn_num_layers
        config.algo.rnn.rnn_type = "LSTM"
    return config


def _export(demos: Any, path: Path) -> ActionScaling:
    """lfd_sim's robomimic export of ``demos`` to ``path``, its actions then scaled for tanh in place; without
    the replayed states, which training does not read (they cost a replay of every demonstration: about
    ten minutes for 200)."""
    import h5py

    from lfd_sim.data.robomimic import export_robomimic

    export_robomimic(demos, path, replayed=False)
    with h5py.File(path, "r+") as f:
        names = sorted(f["data"].keys(), key=lambda n: int(n.split("_")[1]))
        raw = {n: f[f"data/{n}/actions"][()] for n in names}  # each (T_i, 6)
        scaling = action_scaling(list(raw.values()))
        for n in names:
            del f[f"data/{n}/actions"]
            f[f"data/{n}"].create_dataset("actions", data=scaling.to_policy(raw[n]))
    return scaling


def _normalising_collate(stats: dict[str, dict[str, np.ndarray]]) -> Any:
    """torch's default collate, then robomimic's observation normalisation ``(obs - mean) / std`` of the
    batch's ``obs`` (B, [T,] D) with ``stats`` (each (1, D)), once.

    robomimic 0.3.0 itself normalises twice (in ``SequenceDataset.__getitem__`` and again in
    ``Algo.postprocess_batch_for_training``), and its ``ObsUtils.normalize_obs`` asserts that the
    observation has the statistics' shape (1, D), so a batch, or a BC-RNN sequence (T, D), fails; fixed
    upstream after 0.3.0 (robomimic pull request 81, "fix obs norm": normalise once, in the batch's
    post-processing, with leading batch dimensions). This is that fix, outside robomimic; at rollout
    robomimic's ``RolloutPolicy`` normalises the single observation (D,) with the same statistics."""
    import torch
    from torch.utils.data import default_collate

    tensors = {k: (torch.as_tensor(v["mean"]), torch.as_tensor(v["std"])) for k, v in stats.items()}

    def collate(items: list[dict[str, Any]]) -> dict[str, Any]:
        batch = default_collate(items)
        batch["obs"] = {k: (v - tensors[k][0]) / tensors[k][1] for k, v in batch["obs"].items()}
        return batch

    return collate


class RobomimicController:
    """A trained robomimic policy as an lfd_sim controller (see the module's docstring for what it observes).

    policy: robomimic's ``RolloutPolicy`` (normalisation + ``get_action``); keys: its observation keys;
    scaling: how its tanh outputs map to actions; info: what was learned and what it cost (JSON-ready)."""

    def __init__(self, policy: Any, keys: list[str], scaling: ActionScaling, info: dict[str, Any]) -> None:
        self.policy = policy
        self.keys = list(keys)
        self.scaling = scaling
        self.info = info
        self._step = 0
        self._objects: dict[str, np.ndarray] = {}

    def reset(self, observation: Mapping[str, np.ndarray]) -> None:
        self.policy.start_episode()  # eval mode; BC-RNN's hidden state cleared
        self._step = 0
        self._objects = {k: np.array(observation[k], dtype=np.float64) for k in self.keys
                         if k.endswith("_pos") and k != "tcp_pos"}  # where the objects were first seen, held

    def act(self, observation: Mapping[str, np.ndarray]) -> np.ndarray:
        ob = {k: np.array([self._step * CONTROL_TIMESTEP]) if k == "time" else
              self._objects[k] if k in self._objects else np.asarray(observation[k], dtype=np.float64)
              for k in self.keys}
        self._step += 1
        import torch

        # inference: BC-RNN's hidden state then holds no graph (and deep-copies); one thread, as trained
        # (torch.lstm of one step took 100 ms on two busy cores with torch's two threads, 4.5 ms with one)
        with torch.no_grad(), _one_thread():
            scaled = np.asarray(self.policy(ob), dtype=np.float64)  # (6,) in (-1, 1)
        return self.scaling.to_action(scaled)


def learn_robomimic(demos: Any, settings: BCSettings, seed: int = 0) -> RobomimicController:
    """Train robomimic's BC (``settings.rnn``: BC-RNN) on ``demos``; the controller (see the module)."""
    start = time.perf_counter()
    log = io.StringIO()  # robomimic prints its progress bars and notes: kept, not shown
    with contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
        _robomimic()  # robomimic's import prints a warning about its macros file
    import robomimic.utils.file_utils as FileUtils
    import robomimic.utils.obs_utils as ObsUtils
    import robomimic.utils.train_utils as TrainUtils
    import torch
    from robomimic.algo import RolloutPolicy, algo_factory

    keys = obs_keys(demos.object_names)
    with tempfile.TemporaryDirectory(prefix="lfd_sim_bc_") as tmp, _torch_session(seed), \
            contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
        path = Path(tmp) / "demos.hdf5"
        scaling = _export(demos, path)
        exported = time.perf_counter()
        config = _config(path, keys, settings, seed)
        ObsUtils.initialize_obs_utils_with_config(config)
        shape_meta = FileUtils.get_shape_metadata_from_dataset(dataset_path=str(path), all_obs_keys=config.all_obs_keys)
        model = algo_factory(algo_name=config.algo_name, config=config, obs_key_shapes=shape_meta["all_shapes"],
                             ac_dim=shape_meta["ac_dim"], device=torch.device("cpu"))
        trainset, _ = TrainUtils.load_data_for_training(config, obs_keys=shape_meta["all_obs_keys"])
        stats = trainset.get_obs_normalization_stats()  # robomimic's (computed as the dataset is built)
        trainset.hdf5_normalize_obs = False  # normalised once per batch instead (_normalising_collate)
        loader = torch.utils.data.DataLoader(trainset, batch_size=config.train.batch_size, shuffle=True,
                                             num_workers=0, drop_last=True, collate_fn=_normalising_collate(stats))
        losses, timing = [], {"Time_Data_Loading": 0.0, "Time_Train_Batch": 0.0}
        for epoch in range(1, config.train.num_epochs + 1):
            steps = min(settings.steps_per_epoch, settings.gradient_steps - (epoch - 1) * settings.steps_per_epoch)
            step_log = TrainUtils.run_epoch(model=model, data_loader=loader, epoch=epoch, num_steps=steps,
                                            obs_normalization_stats=None)
            model.on_epoch_end(epoch)
            losses.append(float(step_log["Loss"]))
            timing = {k: v + 60.0 * float(step_log[k]) for k, v in timing.items()}  # robomimic logs minutes
        trainset.close_and_delete_hdf5_handle()
    import robomimic

    info = {"robomimic_version": robomimic.__version__, "torch_version": torch.__version__,
            "algo": "bc-rnn" if settings.rnn else "bc", "gradient_steps": settings.gradient_steps,
            "train_samples": len(trainset), "first_epoch_loss": losses[0], "last_epoch_loss": losses[-1],
            "export_s": exported - start, "train_s": time.perf_counter() - exported,
            "data_loading_s": timing["Time_Data_Loading"], "train_batch_s": timing["Time_Train_Batch"]}
    return RobomimicController(RolloutPolicy(model, obs_normalization_stats=stats), keys, scaling, info)


def learn_bc(demos: Any, seed: int = 0) -> RobomimicController:
    """robomimic's BC, an MLP policy (:data:`BC`), as a controller; see the module's docstring."""
    return learn_robomimic(demos, BC, seed)


def learn_bc_rnn(demos: Any, seed: int = 0) -> RobomimicController:
    """robomimic's BC-RNN, an LSTM policy (:data:`BC_RNN`), as a controller; see the module's docstring."""
    return learn_robomimic(demos, BC_RNN, seed)


__all__ = ["BC", "BC_RNN", "BCSettings", "RobomimicController", "action_scaling", "learn_bc", "learn_bc_rnn",
           "learn_robomimic", "obs_keys"]
