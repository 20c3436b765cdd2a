"""Demonstrations as a robomimic HDF5 file, and back (``lfd-sim export/import --format robomimic``).

robomimic's layout (robomimic.readthedocs.io, "Dataset structure"; its ``FileUtils`` and ``SequenceDataset``):

- group ``data``, attributes ``total`` (samples in all demos) and ``env_args`` (JSON: ``env_name`` the
  Gymnasium id, ``type`` 2 = robomimic's EnvType.GYM_TYPE, ``env_type`` "gym", ``env_version`` lfd_sim's
  version, ``env_kwargs`` ``{"task": <name>, "condition": "random"}``: the keyword arguments of
  ``lfd_sim.envs.load`` and of ``gymnasium.make(env_name, ...)``, an environment that places the objects
  as the demonstrations' regions do; :func:`lfd_sim.envs.from_env_args` builds it);
- ``data/demo_<i>`` (i from 0), attributes ``num_samples``, ``condition`` (JSON: the demonstration's own
  condition, for ``reset(options={"condition": ..., "state": states[t]})``, robomimic's ``reset_to``) and
  ``model_file`` (the scene's MJCF, one self-contained file with the demonstration's placement,
  :func:`scene_xml`), datasets ``states`` (T, D) (``mj_getState(mjSTATE_INTEGRATION)`` of the replay,
  :mod:`lfd_sim.envs.rollout`), ``actions`` (T, 6), ``rewards`` (T,), ``dones`` (T,), groups ``obs`` and
  ``next_obs`` with ``joints`` (T, 5), ``gripper`` (T, 1), ``tcp_pos`` (T, 3), ``tcp_quat`` (T, 4),
  ``time`` (T, 1), ``<object>_pos`` (T, 3) (the initial position, on every row) and, for each camera
  asked (``cameras``), ``<camera>_image`` (T, H, W, 3) uint8 RGB, the camera's picture of ``states[t]``
  (:mod:`lfd_sim.envs.rollout`; robomimic's ``rgb`` modality, which its ``ObsUtils`` turns into
  (3, H, W) floats in [0, 1]), gzip-compressed in chunks of one frame as robomimic's
  ``dataset_states_to_obs`` writes its images; ``next_obs`` is ``obs`` one sample on (the last row
  repeated), images included;
- ``mask/train`` and ``mask/valid``: the demo names (bytes) of each split, disjoint (robomimic's
  ``filter_by_attribute`` / ``hdf5_filter_key``): every tenth demo counted back from the last is valid
  (:func:`validation_demos`: demo n - 1, n - 11, ...; none of a single demo), the others train.

``obs`` hold the demonstration's recorded readings (encoder noise included), not the replay's, and
``data`` carries ``lfd_sim_metadata`` (the demonstrations file's JSON metadata), so the import gives back
the :class:`~lfd_sim.data.demofile.DemonstrationSet` bit for bit.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

import lfd_sim
from lfd_sim.core.atomic import atomic_path
from lfd_sim.core.errors import DatasetFormatError, InputError
from lfd_sim.data.demofile import FORMAT_VERSION, DemonstrationSet, from_arrays, metadata_json

ROBOMIMIC_GYM_TYPE = 2  # robomimic.envs.env_base.EnvType.GYM_TYPE
VALID_EVERY = 10  # one demo in ten is held out for validation (mask/valid)
_OBS = ("time", "joints", "gripper", "tcp_pos", "tcp_quat")


def _h5py() -> Any:
    try:
        import h5py
    except ImportError:
        raise InputError("robomimic export/import needs h5py: pip install 'lfd_sim[export]'") from None
    return h5py


def _column(a: np.ndarray) -> np.ndarray:
    return a.reshape(len(a), -1)  # (T,) -> (T, 1)


def _next(a: np.ndarray) -> np.ndarray:
    """``a`` (T, ...) one sample on, its last row repeated: ``next_obs`` of ``obs``."""
    return np.concatenate([a[1:], a[-1:]])


def validation_demos(n: int, every: int = VALID_EVERY) -> list[int]:
    """The indices of ``mask/valid`` among ``n`` demos: every ``every``-th counted back from the last
    (n - 1, n - 1 - every, ...), ascending; none when n < 2, so a single demo stays in train. About
    1/``every`` of the set, at least one of two or more, spread over the set and the same for every export."""
    if n < 2:
        return []
    return sorted(range(n - 1, -1, -every))


def scene_xml(task: Any, scene: Path, condition: dict[str, Any]) -> str:
    """The scene as one self-contained MJCF (includes resolved, ``MjSpec.to_xml``) with the model
    quantities of ``condition`` set (grasp-empty's bin where the demonstration put it: the task's
    ``prepare`` on the compiled model, copied back into the spec). Loaded elsewhere, its numbers agree
    with lfd_sim's model to the XML's printed precision (body positions within 1e-6 m)."""
    import mujoco

    spec = mujoco.MjSpec.from_file(str(scene))
    model = spec.compile()
    task.prepare(model, mujoco.MjData(model), condition)
    spec.copy_back(model)
    return spec.to_xml()


def export_robomimic(demos: DemonstrationSet, path: str | os.PathLike[str], replayed: bool = True,
                     cameras: tuple[str, ...] = (), image_size: int | tuple[int, int] = 84) -> Path:
    """Write ``demos`` (of a registered task) to the robomimic HDF5 file ``path``, atomically.

    ``replayed`` False leaves out each demonstration's ``states``, ``rewards`` and ``dones``, which cost a
    replay through the environment (about 3 s a demonstration): a file to train from (robomimic's
    ``SequenceDataset`` reads the observations and the actions, which are the same), not one to replay.
    ``cameras`` (say ``("agentview", "wrist")``) add ``obs/<camera>_image`` and ``next_obs/<camera>_image``
    at ``image_size`` pixels (an integer for square images, or (height, width)); they are rendered
    during the replay, so they need ``replayed`` True (an :class:`InputError` otherwise: the replay that
    draws them gives the states at no further cost). A camera the scene lacks is the environment's
    :class:`~lfd_sim.core.errors.ModelError` listing the scene's cameras, and ``path`` is left as it was.
    """
    h5py = _h5py()
    from lfd_sim.envs.gym import gym_id  # the environments only when exporting (reading needs none)
    from lfd_sim.envs.rollout import replay, replay_actions
    from lfd_sim.sim.model import model_path
    from lfd_sim.tasks import get as get_task, names

    if demos.task not in names():
        raise InputError(f"demonstrations of {demos.task!r}: export needs a registered task's demonstrations "
                         f"(one of {list(names())}), whose environment replays them")
    if demos.absent_fields:
        raise InputError(f"demonstrations lack {list(demos.absent_fields)}; export needs a robot's readings")
    if cameras and not replayed:
        raise InputError(f"cameras {list(cameras)} with replayed=False: the images are rendered while each "
                         "demonstration is replayed; pass replayed=True (the states come with them at no extra cost)")
    task = get_task(demos.task)
    scene = model_path(task.scene)  # a shipped scene's file, or the task's own MJCF path
    conditions = task.demonstrated_conditions(demos) if task.objects else [task.nominal_condition()] * len(demos)
    env_args = {"env_name": gym_id(demos.task), "type": ROBOMIMIC_GYM_TYPE, "env_type": "gym",
                "env_version": lfd_sim.__version__, "env_kwargs": {"task": demos.task, "condition": "random"}}
    path = Path(path)
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        data = f.create_group("data")
        data.attrs["env_args"] = json.dumps(env_args)
        data.attrs["lfd_sim_metadata"] = metadata_json(demos)
        data.attrs["lfd_sim_format_version"] = FORMAT_VERSION
        total = 0
        for i, demo in enumerate(demos):
            g = data.create_group(f"demo_{i}")
            n = len(demo.time)
            g.attrs["num_samples"] = n
            g.attrs["condition"] = json.dumps(conditions[i])
            g.attrs["model_file"] = scene_xml(task, scene, conditions[i])
            images: dict[str, np.ndarray] = {}
            if replayed:
                roll = replay(demos, i, cameras, image_size)
                for name, arr in (("states", roll.states), ("actions", roll.actions), ("rewards", roll.rewards),
                                  ("dones", roll.dones)):
                    g.create_dataset(name, data=arr)
                images = {f"{c}_image": frames for c, frames in roll.images.items()}  # (T, H, W, 3) uint8
            else:
                g.create_dataset("actions", data=replay_actions(demos, i))
            obs = {k: _column(getattr(demo, k)) for k in _OBS}
            obs.update({f"{o}_pos": np.repeat(demo.objects[o][None, :], n, axis=0) for o in demos.object_names})
            for group, shift in (("obs", 0), ("next_obs", 1)):
                og = g.create_group(group)
                for k, arr in obs.items():
                    og.create_dataset(k, data=np.vstack([arr[shift:], arr[-1:]])[:n] if shift else arr)
                for k, arr in images.items():  # one frame a chunk, as a sequence sampler reads them
                    og.create_dataset(k, data=_next(arr) if shift else arr, chunks=(1, *arr.shape[1:]),
                                      compression="gzip")
            total += n
        data.attrs["total"] = total
        mask = f.create_group("mask")
        valid = set(validation_demos(len(demos)))
        for split, chosen in (("train", [i for i in range(len(demos)) if i not in valid]), ("valid", sorted(valid))):
            mask.create_dataset(split, data=np.array([f"demo_{i}".encode() for i in chosen], dtype="S"))
    return path


def import_robomimic(path: str | os.PathLike[str]) -> DemonstrationSet:
    """The :class:`DemonstrationSet` of a robomimic file written by :func:`export_robomimic`, bit for bit."""
    h5py = _h5py()
    path = Path(path)
    if not path.is_file():
        raise DatasetFormatError(f"{path}: no such file; expected a robomimic .hdf5 file")
    if not h5py.is_hdf5(path):
        raise DatasetFormatError(f"{path}: not an HDF5 file; expected a robomimic .hdf5 file (group 'data')")
    with h5py.File(path, "r") as f:
        def need(obj: Any, key: str, where: str) -> Any:
            if key not in obj:
                raise DatasetFormatError(f"{path}: lacks {where}{key!r}; expected robomimic's layout as "
                                         "lfd_sim exports it")
            return obj[key]

        data = need(f, "data", "")
        meta_raw = data.attrs.get("lfd_sim_metadata")
        if meta_raw is None:
            raise DatasetFormatError(f"{path}: data has no attribute 'lfd_sim_metadata'; expected a file exported "
                                     "by lfd-sim export (other robomimic files hold no lfd_sim demonstrations)")
        meta_text = meta_raw.decode() if isinstance(meta_raw, bytes) else str(meta_raw)
        try:
            n_demos = int(json.loads(meta_text)["n_demos"])
            names = json.loads(meta_text)["object_names"]
            absent = json.loads(meta_text).get("absent_fields", [])
        except (ValueError, KeyError, TypeError) as exc:
            raise DatasetFormatError(f"{path}: attribute data.lfd_sim_metadata is not lfd_sim metadata ({exc})") from None
        arrays: dict[str, np.ndarray] = {
            "format_version": np.asarray(int(data.attrs.get("lfd_sim_format_version", FORMAT_VERSION)), dtype=np.int64),
            "metadata": np.asarray(meta_text)}
        for i in range(n_demos):
            g = need(data, f"demo_{i}", "group data/")
            obs = need(g, "obs", f"group data/demo_{i}/")
            for k in _OBS:
                if k in absent:
                    continue
                arr = np.asarray(need(obs, k, f"dataset data/demo_{i}/obs/")[()])
                arrays[f"demo_{i:03d}/{k}"] = arr[:, 0] if k in ("time", "gripper") else arr
            arrays[f"demo_{i:03d}/objects"] = np.array(
                [np.asarray(need(obs, f"{o}_pos", f"dataset data/demo_{i}/obs/")[0]) for o in names],
                dtype=np.float64).reshape(-1, 3)
    return from_arrays(path, arrays)
