"""Behaviour cloning through robomimic's own implementation: the methods ``bc`` and ``bc-rnn``.

Nothing of BC is re-written here. :func:`learn_robomimic` exports the demonstrations with lfd_sim's
own robomimic exporter (:mod:`lfd_sim.exports.robomimic`, to a temporary folder), builds a robomimic 0.3.0
config (``config_factory("bc")``; BC-RNN is the same config with ``algo.rnn.enabled``), robomimic's
algorithm (``algo_factory``) and robomimic's ``SequenceDataset`` of the file (``load_data_for_training``:
its observation statistics), and trains with robomimic's own step, as its ``TrainUtils.run_epoch`` does
(``process_batch_for_training``, ``postprocess_batch_for_training``, ``train_on_batch``,
``on_epoch_end``), on the CPU. The learned policy is robomimic's ``RolloutPolicy`` (its observation
normalisation, then ``get_action``), wrapped in a controller (:class:`RobomimicController`,
``reset``/``act``, docs/how-to/plug-in.md) that the harness plays through the task's environment at 100 Hz.

**Batches from memory.** robomimic's ``SequenceDataset.__getitem__`` costs 7.6 ms an item in Python
(measured, of an 11 ms gradient step); the same ``train_on_batch`` takes 2.4 ms from tensors. So the
file's observations and actions are read once into tensors and each batch is drawn from them with the
seeded generator: for BC single frames, for BC-RNN windows of ``rnn_horizon`` frames starting at every
frame, the last frame repeated past a demonstration's end (``SequenceDataset``'s ``pad_seq_length``).
Normalised once with robomimic's own statistics (the per-dimension mean and standard deviation + 1e-3
of the training observations, ``get_obs_normalization_stats``), which ``RolloutPolicy`` applies at rollout.

**Input noise** (on by default; :attr:`BCSettings.joint_noise_rad`, :attr:`BCSettings.gripper_noise_m`):
every batch's ``joints`` and ``gripper`` inputs get fresh N(0, sigma^2) noise, 20 mrad and 1 mm, with the
labels unchanged, so the policy learns to steer back to the demonstrated targets from states a little off
them: the remedy for compounding error of DART (Laskey et al., CoRL 2017), which injects noise into the
demonstrator's execution, applied here to recorded demonstrations. Measured on grasp-and-empty at
nominal, 50 demonstrations: without it BC never lifted the cup (0/10, 178 mrad off the demonstration by
0.5 s, the gripper closing at 1 s instead of 5 s, even at the demonstrations' own placements); with it
and without the tool's pose among the inputs it lifted the cup in 29 of 30 trials.

**The observation** (robomimic's ``low_dim`` modality; the export's keys, :attr:`BCSettings.observations`):
``joints`` (5,) [rad], ``gripper`` (1,) per-finger opening [m], ``time`` (1,) [s] since the start, and
``<object>_pos`` (3,) [m] of each of the task's objects (grasp-empty: ``cup_pos``, ``trash_pos``; the
figure eight has none). Left out by default: ``tcp_pos`` and ``tcp_quat``, a function of the joints
(the planner's forward kinematics, :mod:`lfd_sim.envs.control`) that would give the noisy joints a
clean twin to disagree with. ``time`` stays: without it every variant measured missed the grasp (the
policy cannot tell the approach from the return past the cup). :attr:`BCSettings.objects` gives the
objects relative to the tool instead of, or beside, where they were first seen. The export stores an object's *initial* position on every row
(where the demonstration found it), so the controller gives the policy the object positions of the
episode's first observation (as perceived), held for the episode, and ``time`` as its control steps
times 0.01 s (a demonstration's time starts at 0, as an episode's does).

**Actions** (6,): the export's, five joint position targets [rad] with the servos' lead and the
per-finger gripper command [m]. robomimic 0.3.0 squashes every actor's output with tanh and has no
action normalisation of its own, so each action dimension is mapped affinely from the training actions'
range onto [-:data:`ACTION_HEADROOM`, +ACTION_HEADROOM] (:func:`action_scaling`) and mapped back in
``act``: the min-max normalisation that later robomimic versions apply themselves.

**Budget** (:meth:`BCSettings.steps_for`): robomimic trains low-dimensional BC for 200 000 gradient steps
(2000 epochs of 100; MLP 1024 x 1024, Adam 1e-4, batch 100), sized for 200 demonstrations and a GPU, and
reports the best checkpoint by rollouts. Here the budget scales with the data: :attr:`BCSettings.epochs`
passes over the training samples, at least ``min_steps`` and at most ``max_steps`` gradient steps (BC:
100 passes, 5 000 to 50 000 steps; a demonstration is about 1500 samples, so 4 demonstrations get 6 000
steps and 34 or more the cap), with a smaller MLP (256, 256) and a ten times larger rate (1e-3) to fit
the CPU: about 2.4 ms a step on one thread, two minutes at the cap. robomimic's own settings are
:data:`BC_ROBOMIMIC` and :data:`BC_RNN_ROBOMIMIC` (``learn_robomimic(demos, BC_ROBOMIMIC)``). The last
weights are kept: robomimic's choice by rollouts would need rollouts at training placements (a trial
each) and must never see the test placements; the loss every 1% of the steps is in the controller's
``info`` (``loss_curve``), with the cost.

**Randomness.** Everything from the method's ``seed``: ``config.train.seed``, and torch's generator
(weights, batches, noise) seeded with it inside :func:`torch.random.fork_rng`, so that the host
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
import tempfile
import time
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from lfd_sim.core.cli import Progress
from lfd_sim.core.errors import InputError, OptionalDependencyError
from lfd_sim.envs.control import CONTROL_TIMESTEP
from lfd_sim.methods.torch_session import hide_triton_beside_mesa, one_thread, torch_session

EXTRA = "robomimic"
INSTALL = f"pip install 'lfd_sim[{EXTRA}]'"
ACTION_HEADROOM = 0.9  # the training actions' range maps onto [-0.9, 0.9]: tanh (-1, 1) with room to spare
MIN_HALF_RANGE = 1e-4  # [rad or m] a dimension that never moves (the figure eight's gripper) is scaled by this
ROBOT_OBS = ("joints", "gripper", "time")  # the export's keys (:mod:`lfd_sim.exports.robomimic`) the policy reads
TOOL_OBS = ("tcp_pos", "tcp_quat")  # the export's tool pose, left out by default (see the module's docstring)
OBJECTS = ("initial", "relative", "both")  # an object as where it was first seen, as seen from the tool, or both
RELATIVE = "_rel"  # suffix of an object's position relative to the tool: <object>_pos - tcp_pos [m]
LOSS_POINTS = 100  # points of the loss curve kept in the controller's info
PROGRESS_LINES = 10  # progress lines on stderr per learn (one every tenth of the gradient steps)


@dataclass(frozen=True)
class BCSettings:
    """One BC variant's robomimic hyperparameters and lfd_sim's training budget (the module's docstring says why).

    rnn: BC-RNN (``algo.rnn.enabled``) or BC with an MLP; actor_layer_dims: the MLP (after the RNN, if
    any); rnn_hidden_dim, rnn_num_layers, rnn_horizon: the LSTM and its unroll length (= seq_length);
    batch_size (samples, or sequences for BC-RNN); learning_rate: Adam's, constant; epochs: passes over
    the training samples, clipped to [min_steps, max_steps] gradient steps (:meth:`steps_for`);
    gradient_steps: a fixed number instead (None: from the data); steps_per_epoch: robomimic's epoch
    (``experiment.epoch_every_n_steps``, ``on_epoch_end``); joint_noise_rad, gripper_noise_m: the standard
    deviation of the input noise on ``joints`` [rad] and ``gripper`` [m] (0: none); observations: the
    robot's observation keys; objects: how a task's objects are given (:data:`OBJECTS`): "initial",
    ``<object>_pos``, where each was first seen [m]; "relative", ``<object>_rel``, that position minus the
    tool's (believed) position now [m]; "both".
    """

    rnn: bool = False
    actor_layer_dims: tuple[int, ...] = (256, 256)
    rnn_hidden_dim: int = 100
    rnn_num_layers: int = 2
    rnn_horizon: int = 10
    batch_size: int = 100
    learning_rate: float = 1e-3
    epochs: float = 100.0
    min_steps: int = 5_000
    max_steps: int = 50_000
    gradient_steps: int | None = None
    steps_per_epoch: int = 100
    joint_noise_rad: float = 0.02
    gripper_noise_m: float = 0.001
    observations: tuple[str, ...] = ROBOT_OBS
    objects: str = "initial"

    def __post_init__(self) -> None:
        if self.objects not in OBJECTS:
            raise InputError(f"BCSettings objects {self.objects!r}: expected one of {list(OBJECTS)}")
        known = set(ROBOT_OBS) | set(TOOL_OBS)
        bad = [k for k in self.observations if k not in known]
        if bad or not self.observations:
            raise InputError(f"BCSettings observations {list(self.observations)}: expected some of {sorted(known)}")
        for name in ("batch_size", "min_steps", "max_steps", "steps_per_epoch", "rnn_horizon"):
            if getattr(self, name) < 1:
                raise InputError(f"BCSettings {name} {getattr(self, name)!r}: expected at least 1")
        if self.min_steps > self.max_steps or (self.gradient_steps is not None and self.gradient_steps < 1):
            raise InputError(f"BCSettings steps: min_steps {self.min_steps}, max_steps {self.max_steps}, "
                             f"gradient_steps {self.gradient_steps}; expected 1 <= min_steps <= max_steps")
        if not (self.joint_noise_rad >= 0 and self.gripper_noise_m >= 0 and self.epochs > 0):
            raise InputError(f"BCSettings: joint_noise_rad {self.joint_noise_rad}, gripper_noise_m "
                             f"{self.gripper_noise_m} and epochs {self.epochs}: expected >= 0, >= 0 and > 0")

    def steps_for(self, samples: int) -> int:
        """Gradient steps for ``samples`` training samples (frames, or BC-RNN's sequence starts):
        ``gradient_steps`` if set, else ``epochs`` passes of ``batch_size``, within [min_steps, max_steps]."""
        if self.gradient_steps is not None:
            return int(self.gradient_steps)
        return int(min(max(round(self.epochs * samples / self.batch_size), self.min_steps), self.max_steps))


BC = BCSettings()
BC_RNN = BCSettings(rnn=True, actor_layer_dims=(256,), batch_size=32, epochs=30.0, min_steps=2_000, max_steps=20_000)
# robomimic's own low-dimensional settings (its config_factory("bc") defaults and the paper's budget): the
# tool's pose among the inputs, no input noise, 200 000 steps (hours on two cores)
BC_ROBOMIMIC = BCSettings(actor_layer_dims=(1024, 1024), learning_rate=1e-4, gradient_steps=200_000,
                          joint_noise_rad=0.0, gripper_noise_m=0.0, observations=ROBOT_OBS[:2] + TOOL_OBS + ROBOT_OBS[2:])
BC_RNN_ROBOMIMIC = replace(BC_ROBOMIMIC, rnn=True, rnn_hidden_dim=400, actor_layer_dims=())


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


def obs_keys(object_names: Any, observations: tuple[str, ...] = ROBOT_OBS, objects: str = "initial") -> list[str]:
    """The policy's observation keys for a task with ``object_names``: ``observations`` (the robot's
    keys, :data:`ROBOT_OBS` by default), then ``<object>_pos`` and/or ``<object>_rel`` of each object
    (``objects``, :attr:`BCSettings.objects`)."""
    initial = [f"{name}_pos" for name in object_names] if objects in ("initial", "both") else []
    relative = [f"{name}{RELATIVE}" for name in object_names] if objects in ("relative", "both") else []
    return list(observations) + initial + relative


def _robomimic() -> None:
    hide_triton_beside_mesa()
    try:
        importlib.import_module("torch")
        importlib.import_module("robomimic")
    except ImportError as exc:
        raise OptionalDependencyError(f"methods bc and bc-rnn train with robomimic 0.3.0 and torch, which are not "
                                      f"installed ({exc}): {INSTALL}") from None


def _config(path: Path, keys: list[str], settings: BCSettings, seed: int) -> Any:
    from robomimic.config import config_factory

    config = config_factory("bc")
    with config.values_unlocked():
        config.train.data = str(path)
        config.train.output_dir = str(path.parent)
        config.train.cuda = False
        config.train.seed = int(seed)
        config.train.num_data_workers = 0
        config.train.hdf5_cache_mode = "low_dim"
        config.train.hdf5_normalize_obs = True  # the dataset computes robomimic's statistics as it is built
        config.train.hdf5_filter_key = None
        config.train.hdf5_validation_filter_key = None
        config.train.dataset_keys = ("actions",)
        config.train.batch_size = settings.batch_size
        config.train.seq_length = settings.rnn_horizon if settings.rnn else 1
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


def _export(demos: Any, path: Path, relative: bool = False) -> ActionScaling:
    """lfd_sim's robomimic export of ``demos`` to ``path``, its actions then scaled for tanh in place and, if
    ``relative``, each object's position relative to the tool added (``<object>_rel``, (T, 3) [m]), so that
    robomimic's dataset reads and normalises it as it does the export's own keys; without the replayed
    states, which training does not read (they cost a replay of every demonstration: about ten minutes
    for 200)."""
    import h5py

    from lfd_sim.exports.robomimic import export_robomimic  # h5py (the robomimic extra) only when learning

    export_robomimic(demos, path, replayed=False)
    with h5py.File(path, "r+") as f:
        names = _demo_names(f)
        raw = {n: f[f"data/{n}/actions"][()] for n in names}  # each (T_i, 6)
        scaling = action_scaling(list(raw.values()))
        for n in names:
            del f[f"data/{n}/actions"]
            f[f"data/{n}"].create_dataset("actions", data=scaling.to_policy(raw[n]))
            obs = f[f"data/{n}/obs"]
            for name in demos.object_names if relative else ():
                obs.create_dataset(f"{name}{RELATIVE}", data=obs[f"{name}_pos"][()] - obs["tcp_pos"][()])
    return scaling


def _demo_names(f: Any) -> list[str]:
    return sorted(f["data"].keys(), key=lambda n: int(n.split("_")[1]))


class Batches:
    """The training file in memory, and robomimic-shaped batches drawn from it (see the module's docstring).

    obs: key -> (N, D) float32 tensor, normalised with robomimic's statistics; actions: (N, 6) the scaled
    actions; ends: (N,) the index one past each frame's demonstration (a sample starts at every frame, as
    robomimic's ``SequenceDataset`` indexes them); horizon: frames per sample (1: BC); noise: key -> (D,)
    the input noise's standard deviation in normalised units (keys without noise absent)."""

    def __init__(self, obs: dict[str, Any], actions: Any, ends: Any, horizon: int, noise: dict[str, Any]) -> None:
        self.obs, self.actions, self.ends = obs, actions, ends
        self.horizon, self.noise = horizon, noise

    def __len__(self) -> int:
        return int(self.ends.shape[0])

    def draw(self, batch_size: int, generator: Any) -> dict[str, Any]:
        """A batch ``{"obs": {key: (B, horizon, D)}, "actions": (B, horizon, 6)}``: samples drawn uniformly
        with replacement, frames past a demonstration's end repeating its last (robomimic's padding)."""
        import torch

        pick = torch.randint(len(self), (batch_size,), generator=generator)
        frames = pick[:, None] + torch.arange(self.horizon)[None, :]  # (B, H)
        frames = torch.minimum(frames, self.ends[pick, None] - 1)
        obs = {k: v[frames] for k, v in self.obs.items()}
        for k, sigma in self.noise.items():
            obs[k] = obs[k] + sigma * torch.randn(obs[k].shape, generator=generator)
        return {"obs": obs, "actions": self.actions[frames]}


def _batches(path: Path, keys: list[str], stats: dict[str, dict[str, np.ndarray]], settings: BCSettings) -> Batches:
    """Read the training file's observations ``keys`` and actions into :class:`Batches`."""
    import h5py
    import torch

    with h5py.File(path, "r") as f:
        names = _demo_names(f)
        lengths = [int(f[f"data/{n}/actions"].shape[0]) for n in names]
        obs = {k: np.concatenate([f[f"data/{n}/obs/{k}"][()] for n in names]) for k in keys}  # (N, D)
        actions = np.concatenate([f[f"data/{n}/actions"][()] for n in names])  # (N, 6)
    ends = np.repeat(np.cumsum(lengths), lengths)  # (N,) one past each frame's demonstration
    normed = {k: torch.as_tensor(((v - stats[k]["mean"]) / stats[k]["std"]).astype(np.float32)) for k, v in obs.items()}
    sigma = {"joints": settings.joint_noise_rad, "gripper": settings.gripper_noise_m}
    noise = {k: torch.as_tensor((sigma[k] / stats[k]["std"][0]).astype(np.float32))
             for k in keys if sigma.get(k, 0.0) > 0.0}
    horizon = settings.rnn_horizon if settings.rnn else 1
    return Batches(normed, torch.as_tensor(actions.astype(np.float32)), torch.as_tensor(ends), horizon, noise)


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
        names = {k[:-len(RELATIVE)] for k in self.keys if k.endswith(RELATIVE)}
        names |= {k[:-4] for k in self.keys if k.endswith("_pos") and k != "tcp_pos"}
        # where the objects were first seen (as perceived), held for the episode, as the export stores them
        self._objects = {f"{n}_pos": np.array(observation[f"{n}_pos"], dtype=np.float64) for n in names}

    def observe(self, observation: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The policy's observation (its :attr:`keys`) from the environment's, at the current step."""
        tcp = np.asarray(observation["tcp_pos"], dtype=np.float64)
        ob = {}
        for k in self.keys:
            if k == "time":
                ob[k] = np.array([self._step * CONTROL_TIMESTEP])
            elif k.endswith(RELATIVE):
                ob[k] = self._objects[k[:-len(RELATIVE)] + "_pos"] - tcp
            elif k in self._objects:
                ob[k] = self._objects[k]
            else:
                ob[k] = np.asarray(observation[k], dtype=np.float64)
        return ob

    def act(self, observation: Mapping[str, np.ndarray]) -> np.ndarray:
        ob = self.observe(observation)
        self._step += 1
        import torch

        # inference: BC-RNN's hidden state then holds no graph (and deep-copies); one thread, as trained
        # (torch.lstm of one step took 100 ms on two busy cores with torch's two threads, 4.5 ms with one)
        with torch.no_grad(), one_thread():
            scaled = np.asarray(self.policy(ob), dtype=np.float64)  # (6,) in (-1, 1)
        return self.scaling.to_action(scaled)


def learn_robomimic(demos: Any, settings: BCSettings, seed: int = 0) -> RobomimicController:
    """Train robomimic's BC (``settings.rnn``: BC-RNN) on ``demos``; the controller (see the module)."""
    start = time.perf_counter()
    log = io.StringIO()  # robomimic prints its progress bars and notes: kept, not shown
    with contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
        _robomimic()  # robomimic's import prints a warning about its macros file
    import robomimic
    import robomimic.utils.file_utils as FileUtils
    import robomimic.utils.obs_utils as ObsUtils
    import robomimic.utils.train_utils as TrainUtils
    import torch
    from robomimic.algo import RolloutPolicy, algo_factory

    keys = obs_keys(demos.object_names, settings.observations, settings.objects)
    progress = Progress("bc-rnn" if settings.rnn else "bc", 0)  # on stderr as it is now, before robomimic's is kept
    with tempfile.TemporaryDirectory(prefix="lfd_sim_bc_") as tmp, torch_session(seed), \
            contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
        path = Path(tmp) / "demos.hdf5"
        scaling = _export(demos, path, relative=settings.objects != "initial")
        exported = time.perf_counter()
        config = _config(path, keys, settings, seed)
        ObsUtils.initialize_obs_utils_with_config(config)
        shape_meta = FileUtils.get_shape_metadata_from_dataset(dataset_path=str(path), all_obs_keys=config.all_obs_keys)
        model = algo_factory(algo_name=config.algo_name, config=config, obs_key_shapes=shape_meta["all_shapes"],
                             ac_dim=shape_meta["ac_dim"], device=torch.device("cpu"))
        trainset, _ = TrainUtils.load_data_for_training(config, obs_keys=shape_meta["all_obs_keys"])
        stats = trainset.get_obs_normalization_stats()  # robomimic's (computed as the dataset is built)
        trainset.close_and_delete_hdf5_handle()
        batches = _batches(path, keys, stats, settings)
        steps = settings.steps_for(len(batches))
        generator = torch.Generator().manual_seed(int(seed))
        loaded = time.perf_counter()
        curve, every, epoch = [], max(1, steps // LOSS_POINTS), 1
        tell = max(1, steps // PROGRESS_LINES)
        model.set_train()
        for step in range(1, steps + 1):  # robomimic's TrainUtils.run_epoch, its batches from memory
            batch = model.process_batch_for_training(batches.draw(settings.batch_size, generator))
            batch = model.postprocess_batch_for_training(batch, obs_normalization_stats=None)  # normalised already
            step_info = model.train_on_batch(batch, epoch, validate=False)
            if step % every == 0 or step == steps:
                curve.append([step, float(model.log_info(step_info)["Loss"])])
            if step % tell == 0 or step == steps:
                progress(step, steps, extra=f"gradient steps, loss {curve[-1][1]:.3g}")
            if step % settings.steps_per_epoch == 0 or step == steps:
                model.on_epoch_end(epoch)
                epoch += 1
        trained = time.perf_counter()
    info = {"robomimic_version": robomimic.__version__, "torch_version": torch.__version__,
            "algo": "bc-rnn" if settings.rnn else "bc", "gradient_steps": steps, "train_samples": len(batches),
            "observations": keys, "objects": settings.objects, "joint_noise_rad": settings.joint_noise_rad,
            "gripper_noise_m": settings.gripper_noise_m, "first_loss": curve[0][1], "last_loss": curve[-1][1],
            "loss_curve": curve, "export_s": exported - start, "load_s": loaded - exported,
            "train_s": trained - loaded, "step_ms": 1e3 * (trained - loaded) / steps}
    return RobomimicController(RolloutPolicy(model, obs_normalization_stats=stats), keys, scaling, info)


def learn_bc(demos: Any, seed: int = 0) -> RobomimicController:
    """robomimic's BC, an MLP policy (:data:`BC`), as a controller; see the module's docstring."""
    return learn_robomimic(demos, BC, seed)


def learn_bc_rnn(demos: Any, seed: int = 0) -> RobomimicController:
    """robomimic's BC-RNN, an LSTM policy (:data:`BC_RNN`), as a controller; see the module's docstring."""
    return learn_robomimic(demos, BC_RNN, seed)


__all__ = ["BC", "BC_RNN", "BCSettings", "RobomimicController", "action_scaling", "learn_bc", "learn_bc_rnn",
           "learn_robomimic", "obs_keys"]
