"""Action chunking through LeRobot's own code: the methods ``act`` (ACT), ``act-vision`` (ACT on a camera's
pictures) and ``diffusion`` (Diffusion Policy).

Nothing of either policy is re-written here. :func:`learn_lerobot` exports the demonstrations with
lfd_sim's own LeRobot v3.0 exporter (:func:`lfd_sim.exports.lerobot.export_lerobot`, to a temporary folder),
opens the folder with LeRobot 0.6.1's ``LeRobotDataset`` with the ``delta_timestamps`` of the policy's
config (``resolve_delta_timestamps``, as ``lerobot_train`` does), builds the policy from LeRobot's config
classes (``ACTConfig``, ``DiffusionConfig``) with ``make_policy``, LeRobot's own pre- and post-processors
(``make_pre_post_processors``: the normalisation from the dataset's ``meta/stats.json``) and optimiser
presets (``get_optimizer_preset``, Diffusion's ``get_scheduler_preset``), and trains with
``policy.forward`` on preprocessed batches and LeRobot's gradient clipping (norm 10, its
``OptimizerConfig`` default), as ``lerobot_train.update_policy`` does, on the CPU.

**Inputs** (state only, no images): ``observation.state`` (6,), the five joint angles [rad] and the
per-finger gripper opening [m]; ``observation.environment_state``, the objects' positions (3 per object
[m], grasp-empty: cup then trash) as the export stores them, the *initial* positions on every row. Both
policies need an environment state or an image (their ``validate_features``): a task without objects
(the figure eight) gets the time since the start [s] (the export's ``observation.time``) as its
environment state, and :attr:`ACTSettings.time_input` adds it after the objects' positions for a task
with objects (on in :data:`ACT` and :data:`DIFFUSION`: without it, ACT trained on grasp-empty came to rest
10 to 15 cm from the cup, docs/results/action-chunking.md; the statistics of the combined feature are
the dataset's own for each part, concatenated). **Output**: ``action`` (6,), the export's five joint
targets [rad] with the servos' lead and the gripper command [m] (:mod:`lfd_sim.envs.rollout`).

**Pictures** (``act-vision``, :attr:`ACTSettings.cameras`): the export renders each camera's picture of
every sample (``observation.images.<camera>``, (3, H, W) in [0, 1] as LeRobot hands them over, its
per-channel statistics for ACT's mean/std), ACT encodes them with its own ``vision_backbone`` (torchvision's
ResNet-18 with frozen batch norm, layer4's feature map as tokens), untrained: ``pretrained_backbone_weights``
is None, since nothing is downloaded and no torchvision weights are cached here, and the backbone learns at
the policy's rate (ACTConfig's ``optimizer_lr_backbone`` 1e-5 is for fine-tuning ImageNet weights). The
objects' positions are then no input (the policy must see the cup), the time alone is the environment
state (``time_input``), and the controller's ``cameras`` and ``image_size`` have
:func:`~lfd_sim.envs.controller.run_controller` render the same pictures into every observation.

**Normalisation.** Every input and the output go through LeRobot's normaliser with the policy's own
mode, the environment state included: ACT mean/std, Diffusion min/max to [-1, 1] (as Chi et al. scale
every low-dimensional observation). LeRobot 0.6.1's default ``normalization_mapping`` names no mode for a
feature of type ENV, which its ``NormalizerProcessorStep`` then passes through as it is (metres and
seconds into the network), so the configs here name one. A column of the environment state that the
data never varies (an object's height, 0 on the table) is given a spread of one unit about its value:
with LeRobot's epsilon (1e-8) as its spread, the cup's -1e-5 m at play (it settles into the table)
became -1000 and ACT came to rest 9-14 cm from the cup.

**Batches from memory.** LeRobot's ``__getitem__`` costs milliseconds an item on this CPU (a batch of 64
took 0.49 s of Diffusion's 0.68 s step, measured), so the dataset's columns are read once from its
``hf_dataset`` into tensors and each batch is gathered from them with LeRobot's own indexing
(``DatasetReader._get_query_indices``: every delta index clamped into its episode, ``<key>_is_pad``
where it falls outside) and LeRobot's sampler's rule (``EpisodeAwareSampler``: the last
``drop_n_last_frames`` of every episode never start an item; a fresh permutation every pass). The
items are LeRobot's, bit for bit (tests/methods/test_lerobot_policies.py compares them with ``dataset[i]``).

**Play** (:class:`LeRobotController`): every control step (100 Hz) the observation goes through the
preprocessor, LeRobot's ``select_action`` and the postprocessor, with the objects' positions of the
episode's first observation held (as the export stores them) and the time as steps x 0.01 s where it is
an input. ACT runs as its authors run it, a chunk predicted every step and the overlapping chunks
averaged (``temporal_ensemble_coeff`` 0.01, ``n_action_steps`` 1: ``ACTTemporalEnsembler``); Diffusion
Policy executes ``n_action_steps`` of every chunk it samples, as Chi et al., with DDIM and fewer
denoising steps than it trained with (``num_inference_steps``). Diffusion's sampling noise comes from a
generator seeded with the method's seed at every ``reset``, so an episode is reproducible.

**Hyperparameters** (:data:`ACT`, :data:`DIFFUSION`), scaled from the authors' for a shared CPU and
4 to 20 demonstrations, each stated with its cost in docs/results/action-chunking.md: ACT with
``dim_model`` 128, 4 heads, feed-forward 512, 2 encoder layers, 1 decoder layer, no VAE (one mode per
state here: the teacher is deterministic), chunks of 50 (0.5 s), batch 32, AdamW 3e-4 (ACTConfig's
1e-5 is for fine-tuning over days), 3000 steps (0.67 M parameters, 0.14 to 0.25 s a step); Diffusion
with ``down_dims`` (64, 128, 256), observation horizon 2, horizon 16, 8 action steps (Chi et al.'s
state-based setting), batch 64, Adam 3e-4 with LeRobot's cosine schedule (100 warm-up steps), 2000
steps (4.5 M parameters, 0.72 s a step), DDIM with 10 inference steps; :data:`ACT_VISION` is :data:`ACT`
on agentview's 84 x 84 pictures with batch 8 (11.9 M parameters, 0.4 s a step on one core) and 10 of each
chunk's actions executed rather than ensembled (a forward pass with the ResNet costs 50 ms). Neither reaches its authors'
precision at this budget (docs/results/action-chunking.md).

**Randomness.** Everything from the method's ``seed``: the weights, the batches and the diffusion
noise, with torch seeded inside :func:`torch.random.fork_rng` on one thread with deterministic
algorithms (restored afterwards, :mod:`lfd_sim.methods.bc`), so the same seed gives the same actions.

lerobot 0.6.1 (Python >= 3.12) is the optional extra ``pip install 'lfd_sim[lerobot]'``; without it the
methods are skipped by the harness with that reason, and the learn functions raise
:class:`~lfd_sim.core.errors.OptionalDependencyError` naming the extra.
"""

from __future__ import annotations

import contextlib
import importlib
import io
import tempfile
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.core.cli import Progress
from lfd_sim.core.errors import InputError, OptionalDependencyError
from lfd_sim.envs.control import CONTROL_TIMESTEP
from lfd_sim.methods.torch_session import hide_triton_beside_mesa, one_thread, torch_session

# torch and lerobot, the optional extra, are imported where they are used (after _lerobot() has checked
# them), so that the registry and this module import without them.

EXTRA = "lerobot"
INSTALL = f"pip install 'lfd_sim[{EXTRA}]'"
STATE = "observation.state"
ENV_STATE = "observation.environment_state"
TIME = "observation.time"
ACTION = "action"
IMAGES = "observation.images."  # a camera's feature: IMAGES + camera (LeRobot's OBS_IMAGES)
REPO_ID = "local/lfd_sim"  # LeRobotDataset's name for a local folder (never fetched)


@dataclass(frozen=True)
class ACTSettings:
    """ACT's LeRobot configuration for a CPU (``lerobot.policies.act.ACTConfig``) and its training budget.

    dim_model, n_heads, dim_feedforward, n_encoder_layers, n_decoder_layers, use_vae, latent_dim,
    n_vae_encoder_layers, kl_weight, dropout: ACTConfig's fields; chunk_size [control steps of 0.01 s];
    temporal_ensemble_coeff: the ensembling weights' exponent (None: execute ``n_action_steps`` of each
    chunk instead); batch_size; learning_rate: AdamW's (ACTConfig ``optimizer_lr``); gradient_steps;
    time_input: the time since the start [s] after the objects in ``observation.environment_state``;
    cameras: the cameras whose images are inputs (``observation.images.<camera>``, at ``image_size``
    pixels square, through ACT's ``vision_backbone``, a torchvision ResNet trained from scratch at
    ``learning_rate``): with
    any, the objects' positions are no input (the policy sees them in the pictures), the time alone is
    the environment state where ``time_input``, and there is none otherwise."""

    dim_model: int = 128
    n_heads: int = 4
    dim_feedforward: int = 512
    n_encoder_layers: int = 2
    n_decoder_layers: int = 1
    use_vae: bool = False
    latent_dim: int = 32
    n_vae_encoder_layers: int = 2
    kl_weight: float = 10.0
    dropout: float = 0.1
    chunk_size: int = 50
    n_action_steps: int = 1
    temporal_ensemble_coeff: float | None = 0.01
    batch_size: int = 32
    learning_rate: float = 3e-4
    gradient_steps: int = 3000
    time_input: bool = True
    cameras: tuple[str, ...] = ()
    image_size: int = 84
    vision_backbone: str = "resnet18"
    frame_stride = 1  # ACT's frames are the control steps (a chunk every step, ensembled); not a field

    def policy_config(self) -> Any:
        """The ``ACTConfig`` of these settings (features unset), on the CPU; its image backbone untrained
        (``pretrained_backbone_weights`` None: nothing is downloaded, and no torchvision weights are cached here)."""
        from lerobot.configs.types import NormalizationMode
        from lerobot.policies.act.configuration_act import ACTConfig

        mean_std = NormalizationMode.MEAN_STD  # ACT's own mode for every input, the environment state's too
        return ACTConfig(device="cpu", normalization_mapping={"VISUAL": mean_std, "STATE": mean_std, "ENV": mean_std,
                                                              "ACTION": mean_std}, chunk_size=self.chunk_size, n_action_steps=self.n_action_steps,
                         temporal_ensemble_coeff=self.temporal_ensemble_coeff, dim_model=self.dim_model,
                         n_heads=self.n_heads, dim_feedforward=self.dim_feedforward,
                         n_encoder_layers=self.n_encoder_layers, n_decoder_layers=self.n_decoder_layers,
                         use_vae=self.use_vae, latent_dim=self.latent_dim,
                         n_vae_encoder_layers=self.n_vae_encoder_layers, kl_weight=self.kl_weight,
                         dropout=self.dropout, optimizer_lr=self.learning_rate, vision_backbone=self.vision_backbone,
                         optimizer_lr_backbone=self.learning_rate,  # ACTConfig's 1e-5 fine-tunes ImageNet weights; these start untrained
                         pretrained_backbone_weights=None, push_to_hub=False)


@dataclass(frozen=True)
class DiffusionSettings:
    """Diffusion Policy's LeRobot configuration for a CPU (``lerobot.policies.diffusion.DiffusionConfig``).

    n_obs_steps, horizon, n_action_steps [control steps of 0.01 s]; down_dims: the 1-D U-Net's widths
    (``horizon`` a multiple of 2 ** len(down_dims)); kernel_size, diffusion_step_embed_dim;
    num_train_timesteps; noise_scheduler_type "DDPM" or "DDIM" and num_inference_steps at play;
    batch_size; learning_rate: Adam's (cosine schedule with ``warmup_steps``); gradient_steps;
    time_input: as :class:`ACTSettings`; frame_stride: control steps (0.01 s) between the policy's frames,
    in training (the delta timestamps, ``drop_n_last_frames``) and at play (a frame observed and an action
    taken every ``frame_stride`` steps, held between): 1 is 100 Hz, 5 the 20 Hz of Chi et al.'s robomimic
    tasks, where ``horizon`` 16 spans 0.8 s rather than 0.16 s."""

    n_obs_steps: int = 2
    horizon: int = 16
    n_action_steps: int = 8
    down_dims: tuple[int, ...] = (64, 128, 256)
    kernel_size: int = 5
    diffusion_step_embed_dim: int = 128
    num_train_timesteps: int = 100
    noise_scheduler_type: str = "DDIM"
    num_inference_steps: int = 10
    batch_size: int = 64
    learning_rate: float = 3e-4
    warmup_steps: int = 100
    gradient_steps: int = 2000
    time_input: bool = True
    frame_stride: int = 1
    cameras = ()  # Diffusion takes no pictures here (ACT's ``cameras``); not fields
    image_size = 84

    def __post_init__(self) -> None:
        if int(self.frame_stride) != self.frame_stride or self.frame_stride < 1:
            raise InputError(f"frame_stride {self.frame_stride!r}: expected a whole number of control steps, 1 or more")

    def policy_config(self) -> Any:
        """The ``DiffusionConfig`` of these settings (features unset), on the CPU, without an image backbone."""
        from lerobot.configs.types import NormalizationMode
        from lerobot.policies.diffusion.configuration_diffusion import DiffusionConfig

        min_max = NormalizationMode.MIN_MAX  # Chi et al. scale every low-dimensional input to [-1, 1]
        return DiffusionConfig(device="cpu",
                               normalization_mapping={"VISUAL": NormalizationMode.MEAN_STD, "STATE": min_max,
                                                      "ENV": min_max, "ACTION": min_max}, n_obs_steps=self.n_obs_steps, horizon=self.horizon,
                               n_action_steps=self.n_action_steps,
                               drop_n_last_frames=self.horizon - self.n_action_steps - self.n_obs_steps + 1,
                               down_dims=tuple(self.down_dims), kernel_size=self.kernel_size,
                               diffusion_step_embed_dim=self.diffusion_step_embed_dim,
                               num_train_timesteps=self.num_train_timesteps,
                               noise_scheduler_type=self.noise_scheduler_type,
                               num_inference_steps=self.num_inference_steps, optimizer_lr=self.learning_rate,
                               scheduler_warmup_steps=self.warmup_steps, pretrained_backbone_weights=None,
                               push_to_hub=False)


ACT = ACTSettings()
# ACT on the agentview camera's 84 x 84 pictures, the state and the time (no objects' positions), sized for
# one CPU core (docs/results/visuomotor.md): batch 8 (0.44 s a step; 16: 0.91 s, 32: 1.4 s), and 10 of each
# chunk's actions executed rather than a chunk every step ensembled (ResNet-18 and all: 50 ms a step, 2 min of
# play a 25 s trial)
ACT_VISION = ACTSettings(cameras=("agentview",), image_size=84, batch_size=8, gradient_steps=3000,
                         temporal_ensemble_coeff=None, n_action_steps=10)
DIFFUSION = DiffusionSettings()
Settings = ACTSettings | DiffusionSettings


def _lerobot() -> None:
    """Import torch and lerobot's policies, or :class:`OptionalDependencyError` naming the extra."""
    hide_triton_beside_mesa()
    try:
        importlib.import_module("torch")
        importlib.import_module("lerobot.policies")
        importlib.import_module("lerobot.datasets")
    except ImportError as exc:
        raise OptionalDependencyError(f"methods act and diffusion train with lerobot 0.6.1 (Python >= 3.12) and "
                                      f"torch, which are not installed ({exc}): {INSTALL}") from None


def _lerobot_image(pixels: Any) -> Any:
    """uint8 pixels (..., 3, H, W) as LeRobot's dataset gives an image: float32 in [0, 1], ``ToTensor``'s
    ``uint8.float().div(255)`` (the same arithmetic in training and at play)."""
    return pixels.float().div(255)


class MemoryBatches:
    """A LeRobotDataset's items, read once into tensors, gathered into batches as LeRobot builds them.

    dataset: the ``LeRobotDataset`` (with its ``delta_timestamps``); keys: the features to give (each
    (N, ...) float32, in dataset order); env_parts: the columns ``observation.environment_state`` is made
    of (the dataset's own, then ``observation.time``); drop_n_last_frames: as ``EpisodeAwareSampler``.
    :meth:`item` is ``dataset[i]`` for those keys; :meth:`batch` the collated items of indices (B,).
    An image (``observation.images.<camera>``) is kept as the uint8 (N, 3, H, W) it was decoded from
    (10 demonstrations at 84 x 84: 0.3 GB, a quarter of float32) and given as LeRobot gives it, float32
    in [0, 1]: ``ToTensor``'s ``uint8.float().div(255)``, bit for bit."""

    def __init__(self, dataset: Any, keys: list[str], env_parts: list[str], drop_n_last_frames: int = 0) -> None:
        import torch

        hf = dataset.hf_dataset
        self.columns: dict[str, Any] = {}
        for key in keys:
            if key.startswith(IMAGES):  # decoded a slice at a time (LeRobot's ToTensor), back to its uint8
                self.columns[key] = torch.cat([torch.stack(hf[i:i + 512][key]).mul(255).round().to(torch.uint8)
                                               for i in range(0, len(hf), 512)])
                continue
            parts = env_parts if key == ENV_STATE else [key]
            cols = [torch.stack(list(hf[p])).float() for p in parts]  # each (N,) or (N, w)
            self.columns[key] = (torch.cat([c.reshape(len(hf), -1) for c in cols], dim=1) if key == ENV_STATE
                                 else cols[0])
        episodes = dataset.meta.episodes
        self.start = torch.as_tensor(np.asarray(episodes["dataset_from_index"]), dtype=torch.long)  # (E,)
        self.end = torch.as_tensor(np.asarray(episodes["dataset_to_index"]), dtype=torch.long)
        self.episode = torch.as_tensor(np.asarray(hf["episode_index"]), dtype=torch.long)  # (N,)
        deltas = dataset.reader.delta_indices or {}  # LeRobot's (get_delta_indices of its delta_timestamps)
        source = {k: env_parts[0] if k == ENV_STATE else k for k in keys}  # an environment state's deltas: its parts'
        self.deltas = {k: torch.as_tensor(deltas[source[k]], dtype=torch.long) for k in keys if source[k] in deltas}
        self.starts = torch.cat([torch.arange(int(s), int(e) - drop_n_last_frames)
                                 for s, e in zip(self.start, self.end)])  # the indices an item may start at

    def batch(self, index: Any) -> dict[str, Any]:
        """The items at ``index`` (B,) collated: each key (B, [len(deltas),] width), and ``<key>_is_pad``."""
        import torch

        ep = self.episode[index]
        lo, hi = self.start[ep][:, None], self.end[ep][:, None]  # (B, 1)
        out: dict[str, Any] = {}
        for key, col in self.columns.items():
            if key not in self.deltas:
                out[key] = col[index]
            else:
                query = index[:, None] + self.deltas[key][None, :]  # (B, len(deltas))
                out[key] = col[torch.minimum(torch.maximum(query, lo), hi - 1)]
                out[f"{key}_is_pad"] = (query < lo) | (query >= hi)
            if col.dtype == torch.uint8:  # an image, as ToTensor gives it
                out[key] = _lerobot_image(out[key])
        return out

    def item(self, i: int) -> dict[str, Any]:
        """What ``dataset[i]`` holds for these keys (without the batch dimension)."""
        import torch

        return {k: v[0] for k, v in self.batch(torch.tensor([int(i)])).items()}

    def sampler(self, batch_size: int, generator: Any) -> Any:
        """Batches of start indices (B,) for ever: a fresh permutation of :attr:`starts` every pass."""
        import torch

        while True:
            order = self.starts[torch.randperm(len(self.starts), generator=generator)]
            for b in range(0, len(order) - batch_size + 1, batch_size):  # drop_last, as lerobot_train
                yield order[b:b + batch_size]


class LeRobotController:
    """A trained LeRobot policy as an lfd_sim controller (see the module's docstring for what it observes).

    policy: the ``PreTrainedPolicy`` (ACT or Diffusion); preprocessor, postprocessor: LeRobot's pipelines;
    object_names: the task's objects, in the environment state's order; time_input: whether the time
    since the start [s] follows them; seed: the play noise's generator seed; info: what was learned and
    what it cost (JSON-ready); frame_stride: control steps between the policy's frames (each action
    held for that many steps); cameras, image_size: the cameras whose images are inputs and their size
    [pixels], which :func:`lfd_sim.envs.controller.run_controller` reads to render them (``<camera>_image``
    of the observation, (H, W, 3) uint8, given to the policy as the dataset gives it: (3, H, W) in [0, 1])."""

    def __init__(self, policy: Any, preprocessor: Any, postprocessor: Any, object_names: list[str],
                 time_input: bool, seed: int, info: dict[str, Any], frame_stride: int = 1,
                 cameras: tuple[str, ...] = (), image_size: int = 84) -> None:
        self.policy = policy
        self.cameras = tuple(cameras)
        self.image_size = int(image_size)
        self.frame_stride = int(frame_stride)
        self.preprocessor = preprocessor
        self.postprocessor = postprocessor
        self.object_names = list(object_names)
        self.time_input = bool(time_input)
        self.seed = int(seed)
        self.info = info
        self._step = 0
        self._objects = np.zeros(0)
        self._rng: Any = None
        self._held = np.zeros(6)

    def reset(self, observation: Mapping[str, np.ndarray]) -> None:
        import torch

        self.policy.reset()  # ACT's ensemble or Diffusion's queues emptied
        self._step = 0
        self._objects = np.concatenate([np.asarray(observation[f"{o}_pos"], dtype=np.float64)
                                        for o in self.object_names] or [np.zeros(0)])  # first seen, held
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(self.seed)
            self._rng = torch.random.get_rng_state()

    def act(self, observation: Mapping[str, np.ndarray]) -> np.ndarray:
        import torch

        if self._step % self.frame_stride:  # between the policy's frames: its last action, held
            self._step += 1
            return self._held.copy()
        state = np.concatenate([np.asarray(observation["joints"], dtype=np.float64),
                                np.asarray(observation["gripper"], dtype=np.float64).reshape(1)])  # (6,)
        env = self._objects if not self.time_input else np.append(self._objects, self._step * CONTROL_TIMESTEP)
        batch = {STATE: torch.from_numpy(state.astype(np.float32))}
        if env.size:  # none for images without the time
            batch[ENV_STATE] = torch.from_numpy(env.astype(np.float32))
        for c in self.cameras:  # (H, W, 3) uint8 as the dataset gives it in training: (3, H, W) float32 in [0, 1]
            batch[IMAGES + c] = _lerobot_image(torch.from_numpy(np.ascontiguousarray(observation[f"{c}_image"])).permute(2, 0, 1))
        self._step += 1
        with torch.no_grad(), torch.random.fork_rng(devices=[]), one_thread():
            torch.random.set_rng_state(self._rng)  # Diffusion's noise: the episode's own generator
            action = self.postprocessor(self.policy.select_action(self.preprocessor(batch)))
            self._rng = torch.random.get_rng_state()
        self._held = np.asarray(action, dtype=np.float64).reshape(6)
        return self._held.copy()


def _features(dataset: Any, object_names: list[str], time_input: bool,
              cameras: tuple[str, ...] = ()) -> tuple[dict[str, Any], dict[str, Any], list[str], dict[str, Any]]:
    """LeRobot's policy features of the dataset (``dataset_to_policy_features``) for the inputs and output,
    the dataset's statistics with ``observation.environment_state``'s made of its parts, and those parts
    (none where ``cameras`` are the inputs without the time: then there is no environment state)."""
    import torch
    from lerobot.configs.types import FeatureType, PolicyFeature
    from lerobot.utils.feature_utils import dataset_to_policy_features

    features = dataset_to_policy_features(dataset.meta.features)
    parts = ([ENV_STATE] if object_names else []) + ([TIME] if time_input or not (object_names or cameras) else [])
    stats = {k: dict(v) for k, v in dataset.meta.stats.items()}
    images = {IMAGES + c: features[IMAGES + c] for c in cameras}
    if not parts:
        return {STATE: features[STATE], **images}, {ACTION: features[ACTION]}, parts, stats
    width = sum(int(np.prod(features[p].shape)) for p in parts)
    env = {s: torch.cat([torch.as_tensor(stats[p][s]).reshape(-1).float() for p in parts]) for s in ("min", "max", "mean", "std")}
    # A column the data never varies (the objects' heights, 0 on the table) carries nothing, and LeRobot's
    # normalisation would divide it by its epsilon (1e-8): the cup's -1e-5 m at play (it settles into the
    # table) became -1000 and ACT came to rest 9-14 cm from the cup. Such a column is given a spread of
    # one unit about its value instead, so it passes through as (nearly) 0.
    flat = env["max"] - env["min"] <= 0
    env["std"] = torch.where(flat, torch.ones_like(env["std"]), env["std"])
    env["min"], env["max"] = env["min"] - flat.float(), env["max"] + flat.float()
    stats[ENV_STATE] = env
    inputs = {STATE: features[STATE], **images, ENV_STATE: PolicyFeature(type=FeatureType.ENV, shape=(width,))}
    return inputs, {ACTION: features[ACTION]}, parts, stats


def learn_lerobot(demos: Any, settings: Settings, seed: int = 0) -> LeRobotController:
    """Train LeRobot's ACT or Diffusion Policy (by the type of ``settings``) on ``demos``; the controller."""
    if not isinstance(settings, (ACTSettings, DiffusionSettings)):
        raise InputError(f"settings {settings!r}: expected ACTSettings or DiffusionSettings")
    if len(demos) < 1:
        raise InputError("demos: expected at least one demonstration, got none")
    start = time.perf_counter()
    log = io.StringIO()  # LeRobot's notes while importing and loading (torchcodec's absent FFmpeg): kept, not shown
    with contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
        _lerobot()
    import lerobot
    import torch
    from lerobot.datasets import LeRobotDataset, LeRobotDatasetMetadata, resolve_delta_timestamps
    from lerobot.policies.factory import make_policy, make_pre_post_processors

    from lfd_sim.exports.lerobot import export_lerobot  # pyarrow (the lerobot extra) only when learning

    cameras = tuple(settings.cameras)
    names = [] if cameras else list(demos.object_names)  # seen in the pictures instead
    size = int(settings.image_size)
    progress = Progress("act" if isinstance(settings, ACTSettings) else "diffusion", 0)  # on stderr as it is now, before LeRobot's notes are kept
    with tempfile.TemporaryDirectory(prefix="lfd_sim_lerobot_") as tmp, torch_session(seed), \
            contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
        folder = export_lerobot(demos, Path(tmp) / "dataset", cameras=cameras, image_size=size)
        exported = time.perf_counter()
        config = settings.policy_config()
        meta = LeRobotDatasetMetadata(REPO_ID, root=folder)  # as lerobot's make_dataset, before the dataset
        stride = settings.frame_stride  # the policy's frames every `stride` rows of the 100 Hz export
        deltas = {k: [t * stride for t in v] for k, v in (resolve_delta_timestamps(config, meta) or {}).items()}
        dataset = LeRobotDataset(repo_id=REPO_ID, root=folder, delta_timestamps=deltas or None)
        config.input_features, config.output_features, parts, stats = _features(dataset, names, settings.time_input, cameras)
        policy = make_policy(cfg=config, ds_meta=dataset.meta)
        preprocessor, postprocessor = make_pre_post_processors(policy_cfg=config, dataset_stats=stats)
        drop = getattr(config, "drop_n_last_frames", 0) * stride
        batches = MemoryBatches(dataset, [STATE, *([ENV_STATE] if parts else []), *(IMAGES + c for c in cameras), ACTION],
                                parts, drop)
        if len(batches.starts) < settings.batch_size:
            raise InputError(f"settings.batch_size {settings.batch_size}: expected at most the {len(batches.starts)} "
                             f"samples an item may start at in {len(demos)} demonstrations")
        loaded = time.perf_counter()
        optimizer_config = config.get_optimizer_preset()
        optimizer = optimizer_config.build(policy.get_optim_params())
        scheduler_config = config.get_scheduler_preset()
        scheduler = None if scheduler_config is None else scheduler_config.build(optimizer, settings.gradient_steps)
        clip = optimizer_config.grad_clip_norm
        generator = torch.Generator().manual_seed(seed)
        policy.train()
        losses = []
        for _, index in zip(range(settings.gradient_steps), batches.sampler(settings.batch_size, generator)):
            loss, _ = policy.forward(preprocessor(batches.batch(index)))
            loss.backward()
            torch.nn.utils.clip_grad_norm_(policy.parameters(), clip)
            optimizer.step()
            optimizer.zero_grad()
            if scheduler is not None:
                scheduler.step()
            losses.append(float(loss.detach()))
            if len(losses) % max(1, settings.gradient_steps // 10) == 0:  # ten progress lines a learn
                progress(len(losses), settings.gradient_steps, extra=f"gradient steps, loss {losses[-1]:.3g}")
        policy.eval()
    trained = time.perf_counter()
    tenth = max(1, len(losses) // 10)
    info = {"lerobot_version": lerobot.__version__, "torch_version": torch.__version__, "policy": config.type,
            "parameters": sum(p.numel() for p in policy.parameters()), "gradient_steps": settings.gradient_steps,
            "batch_size": settings.batch_size, "train_samples": len(batches.starts), "inputs": parts, "cameras": list(cameras),
            "frame_stride": stride,
            "first_loss": float(np.mean(losses[:tenth])), "last_loss": float(np.mean(losses[-tenth:])),
            "loss_curve": [float(np.mean(losses[i:i + tenth])) for i in range(0, len(losses), tenth)][:10],
            "export_s": exported - start, "load_s": loaded - exported, "train_s": trained - loaded,
            "s_per_step": (trained - loaded) / max(1, settings.gradient_steps)}
    return LeRobotController(policy, preprocessor, postprocessor, names, TIME in parts, seed, info, stride, cameras, size)


def learn_act(demos: Any, seed: int = 0) -> LeRobotController:
    """LeRobot's ACT (:data:`ACT`, temporal ensembling at play) as a controller; see the module's docstring."""
    return learn_lerobot(demos, ACT, seed)


def learn_act_vision(demos: Any, seed: int = 0) -> LeRobotController:
    """LeRobot's ACT on the agentview camera's pictures and the state (:data:`ACT_VISION`) as a controller."""
    return learn_lerobot(demos, ACT_VISION, seed)


def learn_diffusion(demos: Any, seed: int = 0) -> LeRobotController:
    """LeRobot's Diffusion Policy (:data:`DIFFUSION`, DDIM) as a controller; see the module's docstring."""
    return learn_lerobot(demos, DIFFUSION, seed)


__all__ = ["ACT", "ACTSettings", "ACT_VISION", "DIFFUSION", "DiffusionSettings", "LeRobotController", "MemoryBatches",
           "learn_act", "learn_act_vision", "learn_diffusion", "learn_lerobot"]
