"""Demonstrations as a LeRobot v3.0 dataset folder, and back (``lfd-sim export/import --format lerobot``).

LeRobot's v3.0 layout (``lerobot.datasets.utils``: INFO_PATH, STATS_PATH, TASKS_PATH, DEFAULT_DATA_PATH,
DEFAULT_EPISODES_PATH; CODEBASE_VERSION "v3.0"), as lerobot 0.6.1's own writer lays it out and its
``LeRobotDataset`` reads it:

- ``meta/info.json``: ``codebase_version``, ``robot_type``, ``fps``, ``total_episodes``, ``total_frames``,
  ``total_tasks``, ``chunks_size``, ``data_files_size_in_mb``, ``video_files_size_in_mb``, ``splits``,
  ``data_path``, ``video_path`` (null: no videos) and ``features`` (name -> dtype, shape, names);
- ``meta/stats.json``: per feature (the index columns included) ``min``, ``max``, ``mean``, ``std``,
  ``count`` and the quantiles ``q01`` ... ``q99`` (:func:`feature_stats`);
- ``meta/tasks.parquet``: ``task_index``, indexed by ``task`` (the task's description), as pandas reads it;
- ``meta/episodes/chunk-000/file-000.parquet``: ``episode_index``, ``tasks``, ``length``,
  ``data/chunk_index``, ``data/file_index``, ``dataset_from_index``, ``dataset_to_index``, the episode's
  own statistics ``stats/<feature>/<stat>``, ``meta/episodes/chunk_index``, ``meta/episodes/file_index``;
- ``data/chunk-000/file-000.parquet``: one row per sample, one row group per episode (as LeRobot's
  writer), the features and ``timestamp`` (float32, s from the episode's start), ``frame_index``,
  ``episode_index``, ``index``, ``task_index`` (int64). A feature of shape [1] is a scalar column
  (LeRobot's ``get_hf_features_from_features`` reads it so), a wider one a fixed-size list, an image
  the Hugging Face ``datasets.Image`` struct {``bytes``: the PNG, ``path``: null};
- ``meta/lfd_sim.json``: the demonstrations file's metadata (LeRobot ignores it), so the import is exact.

Features: ``observation.state`` (joints and gripper, 6), ``observation.joints`` (5), ``observation.gripper``
(1), ``observation.tcp_pos`` (3), ``observation.tcp_quat`` (4), ``observation.environment_state`` (the
objects' initial positions, 3 per object; absent without objects), ``observation.time`` (1: the exact
sample time, as float32 ``timestamp`` cannot keep it), ``action`` (6, :mod:`lfd_sim.envs.rollout`), all
float64, and ``next.reward`` (float32) and ``next.done`` (bool), of shape [1] as LeRobot's own datasets.

Images, for each camera asked (``cameras``): ``observation.images.<camera>``, dtype ``image``, shape
[H, W, 3], names ["height", "width", "channels"], ``info`` {"is_depth_map": false} (LeRobot's
``hw_to_dataset_features``), the camera's picture of each sample's state (:mod:`lfd_sim.envs.rollout`)
as PNG (compress level 6, as LeRobot's writer saves its image frames) in the parquet: LeRobot decodes
no video for them, and hands each over as a (3, H, W) float32 tensor in [0, 1]. Their statistics are
LeRobot's for images (``compute_episode_stats``): per channel, of the pixels scaled to [0, 1], each a
(3, 1, 1) nested list, ``count`` the frames (:func:`image_stats`, from all pixels of every frame).
The folder is written beside the target under a temporary name and renamed into place.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from lfd_sim.core.atomic import TEMP_MARK
from lfd_sim.core.errors import DatasetFormatError, InputError
from lfd_sim.data.demofile import FORMAT_VERSION, DemonstrationSet, from_arrays, metadata_json

CODEBASE_VERSION = "v3.0"
DATA_PATH = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
EPISODES_PATH = "meta/episodes/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
LFD_SIM_PATH = "meta/lfd_sim.json"  # the demonstrations file's metadata, beside LeRobot's own files
INDEX_COLUMNS = ("timestamp", "frame_index", "episode_index", "index", "task_index")
QUANTILES = (0.01, 0.10, 0.50, 0.90, 0.99)  # lerobot.datasets.compute_stats.DEFAULT_QUANTILES
IMAGE_FEATURE = "observation.images.{camera}"  # LeRobot's name of a camera's feature (OBS_IMAGES)
PNG_COMPRESS_LEVEL = 6  # zlib level of LeRobot's writer for "image" features (dataset_writer.add_frame)
LEVELS = 256  # the values of a uint8 pixel


def _pyarrow() -> tuple[Any, Any]:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise InputError("LeRobot export/import needs pyarrow: pip install 'lfd_sim[export]'") from None
    return pa, pq


class Feature(NamedTuple):
    """One per-sample column: its LeRobot ``dtype``, width (``shape`` is ``[width]``) and ``names``."""

    dtype: str
    width: int
    names: list[str] | None


def _features(demos: DemonstrationSet) -> dict[str, Feature]:
    """Feature name -> :class:`Feature` of every per-sample column beside the index columns."""
    joints = list(demos.joint_names)
    out = {"observation.state": Feature("float64", len(joints) + 1, joints + [demos.gripper_name]),
           "observation.joints": Feature("float64", len(joints), joints),
           "observation.gripper": Feature("float64", 1, [demos.gripper_name]),
           "observation.tcp_pos": Feature("float64", 3, ["x", "y", "z"]),
           "observation.tcp_quat": Feature("float64", 4, ["w", "x", "y", "z"])}
    if demos.object_names:
        out["observation.environment_state"] = Feature("float64", 3 * len(demos.object_names),
                                                       [f"{o}_{c}" for o in demos.object_names for c in "xyz"])
    out.update({"observation.time": Feature("float64", 1, ["t"]),
                "action": Feature("float64", len(joints) + 1, [f"{j}_target" for j in joints] + ["gripper_command"]),
                "next.reward": Feature("float32", 1, None), "next.done": Feature("bool", 1, None)})
    return out


def _episode_columns(demos: DemonstrationSet, i: int, actions: np.ndarray, rewards: np.ndarray,
                     dones: np.ndarray, features: dict[str, Feature], start: int) -> dict[str, np.ndarray]:
    """Demonstration ``i``'s (n, width) array of every feature, in its dtype, and its (n,) index columns;
    ``actions`` (n, 6), ``rewards`` (n,) and ``dones`` (n,) of its replay, ``start`` its first ``index``."""
    d = demos[i]
    n = len(d.time)
    per = {"observation.state": np.column_stack([d.joints, d.gripper]), "observation.joints": d.joints,
           "observation.gripper": d.gripper[:, None], "observation.tcp_pos": d.tcp_pos,
           "observation.tcp_quat": d.tcp_quat, "observation.time": d.time[:, None], "action": actions,
           "next.reward": rewards[:, None], "next.done": dones[:, None] > 0}
    if demos.object_names:
        per["observation.environment_state"] = np.repeat(
            np.concatenate([d.objects[o] for o in demos.object_names])[None, :], n, axis=0)
    per = {k: np.asarray(v, dtype=features[k].dtype) for k, v in per.items()}
    per.update({"timestamp": (d.time - d.time[0]).astype(np.float32), "frame_index": np.arange(n),
                "episode_index": np.full(n, i), "index": start + np.arange(n),
                "task_index": np.zeros(n, dtype=np.int64)})
    return per


def _arrow_column(pa: Any, arr: np.ndarray) -> Any:
    """A column as LeRobot reads it (``get_hf_features_from_features``): a (N,) array, or a (N, 1) one, as a
    scalar column; a (N, w) array as a fixed-size list of w."""
    if arr.ndim == 1 or arr.shape[1] == 1:
        return pa.array(np.ascontiguousarray(arr.reshape(len(arr))))
    return pa.FixedSizeListArray.from_arrays(pa.array(np.ascontiguousarray(arr).ravel()), arr.shape[1])


def feature_stats(arr: np.ndarray) -> dict[str, list[float] | list[int]]:
    """LeRobot's statistics of one feature's samples ``arr`` (N,) or (N, w), each a list of w: ``min``, ``max``,
    ``mean``, ``std`` (population), ``count`` ([N]) and the quantiles ``q01``, ``q10``, ``q50``, ``q90``,
    ``q99`` (LeRobot's ``DEFAULT_QUANTILES``). Booleans and integers are taken as float64; the quantiles
    are numpy's exact ones (LeRobot's writer estimates them from histograms)."""
    x = np.asarray(arr, dtype=np.float64).reshape(len(arr), -1)  # (N, w)
    out: dict[str, list[float] | list[int]] = {"min": x.min(0).tolist(), "max": x.max(0).tolist(),
                                                "mean": x.mean(0).tolist(), "std": x.std(0).tolist(),
                                                "count": [int(len(x))]}
    for q in QUANTILES:
        out[f"q{round(q * 100):02d}"] = np.quantile(x, q, axis=0).tolist()
    return out


def pixel_counts(frames: np.ndarray) -> np.ndarray:
    """(3, 256) int64: how many pixels of each channel of ``frames`` (T, H, W, 3) uint8 take each value."""
    return np.stack([np.bincount(frames[..., c].ravel(), minlength=LEVELS) for c in range(frames.shape[-1])])


def _counted_quantile(counts: np.ndarray, q: float) -> float:
    """numpy's ``quantile(values, q)`` (its default, 'linear': between the sorted values at positions
    floor and ceil of q (n - 1)) of the n values whose ``counts`` (256,) over 0..255 are given."""
    cum = np.cumsum(counts)  # cum[v]: how many values are <= v
    n = int(cum[-1])
    pos = q * (n - 1)
    lo = int(np.floor(pos))
    a, b = np.searchsorted(cum, [lo, min(lo + 1, n - 1)], side="right")  # the lo-th and next smallest (from 0)
    return float(a + (pos - lo) * (b - a))


def image_stats(counts: np.ndarray, frames: int) -> dict[str, list]:
    """LeRobot's statistics of an image feature (``compute_episode_stats``) from ``counts`` (3, 256), the
    pixels of each channel at each value over ``frames`` frames (:func:`pixel_counts`): ``min``, ``max``,
    ``mean``, ``std`` (population), ``count`` ([frames]) and the quantiles ``q01`` ... ``q99`` of each
    channel's pixels scaled to [0, 1] (value / 255), each a (3, 1, 1) nested list. Exact, over every pixel
    (LeRobot's writer samples about a hundred frames an episode and estimates quantiles from histograms)."""
    counts = np.asarray(counts, dtype=np.int64)  # (3, 256)
    levels = np.arange(counts.shape[1], dtype=np.float64)
    n = counts.sum(axis=1)  # (3,) pixels of each channel
    mean = counts @ levels / n  # (3,)
    present = counts > 0
    per_channel = {"min": present.argmax(axis=1), "max": counts.shape[1] - 1 - present[:, ::-1].argmax(axis=1),
                   "mean": mean, "std": np.sqrt((counts * (levels[None, :] - mean[:, None]) ** 2).sum(axis=1) / n)}
    per_channel.update({f"q{round(q * 100):02d}": np.array([_counted_quantile(c, q) for c in counts])
                        for q in QUANTILES})
    out: dict[str, list] = {k: (v / (LEVELS - 1)).reshape(-1, 1, 1).tolist() for k, v in per_channel.items()}
    return {**{k: out.pop(k) for k in ("min", "max", "mean", "std")}, "count": [int(frames)], **out}


def _png_column(pa: Any, frames: np.ndarray) -> Any:
    """``frames`` (T, H, W, 3) uint8 as the column of a Hugging Face ``datasets.Image`` feature, as LeRobot
    stores its image frames in the parquet: a struct of each frame's PNG ``bytes`` and a ``path`` (null:
    the bytes are the image)."""
    from PIL import Image  # Pillow (imageio's dependency); only image features need it

    pngs = []
    for frame in frames:
        buffer = io.BytesIO()
        Image.fromarray(frame).save(buffer, format="PNG", compress_level=PNG_COMPRESS_LEVEL)
        pngs.append(buffer.getvalue())
    return pa.StructArray.from_arrays([pa.array(pngs, pa.binary()), pa.nulls(len(pngs), pa.string())],
                                      names=["bytes", "path"])


def _tasks_table(pa: Any, descriptions: list[str]) -> Any:
    """``meta/tasks.parquet``: column ``task_index``, the task's text as the pandas index (LeRobot reads it
    with ``pandas.read_parquet`` and looks tasks up by text), written by pyarrow alone: the pandas
    metadata names the ``task`` column as the index."""
    pandas_meta = {"index_columns": ["task"], "column_indexes": [], "pandas_version": "2.0.0",
                   "creator": {"library": "pyarrow", "version": pa.__version__},
                   "columns": [{"name": "task_index", "field_name": "task_index", "pandas_type": "int64",
                                "numpy_type": "int64", "metadata": None},
                               {"name": "task", "field_name": "task", "pandas_type": "unicode",
                                "numpy_type": "object", "metadata": None}]}
    table = pa.table({"task_index": pa.array(np.arange(len(descriptions))), "task": pa.array(descriptions)})
    return table.replace_schema_metadata({b"pandas": json.dumps(pandas_meta).encode()})


def export_lerobot(demos: DemonstrationSet, folder: str | os.PathLike[str], cameras: tuple[str, ...] = (),
                   image_size: int | tuple[int, int] = 84) -> Path:
    """Write ``demos`` (of a registered task) as the LeRobot v3.0 dataset ``folder`` (replaced whole).

    ``cameras`` (say ``("agentview", "wrist")``) add the features ``observation.images.<camera>`` at
    ``image_size`` pixels (an integer for square images, or (height, width)), rendered during each
    demonstration's replay. A camera the scene lacks is the environment's
    :class:`~lfd_sim.core.errors.ModelError` listing the scene's cameras, and ``folder`` is left as it was.
    """
    pa, pq = _pyarrow()
    from lfd_sim.envs.rollout import replay  # MuJoCo's environments only when exporting (reading needs none)
    from lfd_sim.tasks import get as get_task, names

    if demos.task not in names():
        raise InputError(f"demonstrations of {demos.task!r}: export needs a registered task's demonstrations "
                         f"(one of {list(names())}), whose environment replays them")
    if demos.absent_fields:
        raise InputError(f"demonstrations lack {list(demos.absent_fields)}; export needs a robot's readings")
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise InputError(f"{folder}: is a file; expected a folder (new or a LeRobot dataset to replace)")
    features = _features(demos)
    columns = [*features, *INDEX_COLUMNS]
    lengths = [len(d.time) for d in demos]
    starts = np.concatenate([[0], np.cumsum(lengths)])
    n = len(demos)
    description = (type(get_task(demos.task)).__doc__ or demos.task).strip().split("\n")[0]
    folder.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=folder.parent, prefix=f".{folder.name}{TEMP_MARK}"))
    writer = None
    try:
        (tmp / "meta/episodes/chunk-000").mkdir(parents=True)
        (tmp / "data/chunk-000").mkdir(parents=True)
        kept: dict[str, list[np.ndarray]] = {k: [] for k in columns}  # every episode's, for stats.json
        counts: dict[str, np.ndarray] = {}  # image feature -> (3, 256) pixel counts of every episode
        shapes: dict[str, tuple[int, ...]] = {}  # image feature -> (H, W, 3)
        per_episode: list[dict[str, dict[str, Any]]] = []
        for i in range(n):  # one replay, one row group at a time: the frames of one episode in memory
            roll = replay(demos, i, cameras, image_size)
            cols = _episode_columns(demos, i, roll.actions, roll.rewards, roll.dones, features, int(starts[i]))
            table = {k: _arrow_column(pa, cols[k]) for k in features}
            stats = {k: feature_stats(cols[k]) for k in columns}
            for camera, frames in roll.images.items():  # (T, H, W, 3) uint8
                key = IMAGE_FEATURE.format(camera=camera)
                table[key] = _png_column(pa, frames)
                episode_counts = pixel_counts(frames)
                stats[key] = image_stats(episode_counts, len(frames))
                counts[key] = counts.get(key, 0) + episode_counts
                shapes[key] = frames.shape[1:]
            table.update({k: _arrow_column(pa, cols[k]) for k in INDEX_COLUMNS})
            arrow = pa.table(table)
            if writer is None:
                writer = pq.ParquetWriter(tmp / DATA_PATH.format(chunk_index=0, file_index=0), arrow.schema)
            writer.write_table(arrow)
            for k in columns:
                kept[k].append(cols[k])
            per_episode.append(stats)
        writer.close()
        writer = None
        zeros = np.zeros(n, dtype=np.int64)
        episodes: dict[str, Any] = {
            "episode_index": np.arange(n), "tasks": [[description]] * n, "length": np.array(lengths, dtype=np.int64),
            "data/chunk_index": zeros, "data/file_index": zeros,
            "dataset_from_index": starts[:-1], "dataset_to_index": starts[1:]}
        for k in per_episode[0]:  # LeRobot's writer keeps each episode's stats, flattened: stats/<feature>/<stat>
            for stat in per_episode[0][k]:
                episodes[f"stats/{k}/{stat}"] = [e[k][stat] for e in per_episode]
        episodes.update({"meta/episodes/chunk_index": zeros, "meta/episodes/file_index": zeros})
        pq.write_table(pa.table({k: pa.array(v) for k, v in episodes.items()}),
                       tmp / EPISODES_PATH.format(chunk_index=0, file_index=0))
        pq.write_table(_tasks_table(pa, [description]), tmp / "meta/tasks.parquet")
        feat_json: dict[str, Any] = {k: {"dtype": f.dtype, "shape": [f.width], "names": f.names}
                                     for k, f in features.items()}
        feat_json.update({k: {"dtype": "image", "shape": list(shape), "names": ["height", "width", "channels"],
                              "info": {"is_depth_map": False}} for k, shape in shapes.items()})
        feat_json.update({"timestamp": {"dtype": "float32", "shape": [1], "names": None},
                          **{k: {"dtype": "int64", "shape": [1], "names": None} for k in INDEX_COLUMNS[1:]}})
        info = {"codebase_version": CODEBASE_VERSION, "robot_type": "katana_6m180", "total_episodes": n,
                "total_frames": int(starts[-1]), "total_tasks": 1, "chunks_size": 1000, "data_files_size_in_mb": 100,
                "video_files_size_in_mb": 200, "fps": int(round(demos.rate_hz)), "splits": {"train": f"0:{n}"},
                "data_path": DATA_PATH, "video_path": None, "features": feat_json}
        (tmp / "meta/info.json").write_text(json.dumps(info, indent=2))
        stats_json: dict[str, Any] = {k: feature_stats(np.concatenate(kept[k])) for k in columns}
        stats_json.update({k: image_stats(c, int(starts[-1])) for k, c in counts.items()})
        (tmp / "meta/stats.json").write_text(json.dumps(stats_json, indent=2))
        (tmp / LFD_SIM_PATH).write_text(json.dumps({"lfd_sim_format_version": FORMAT_VERSION,
                                                    "lfd_sim_metadata": json.loads(metadata_json(demos))}, indent=2))
        old = None
        if folder.exists():  # swap: the old folder aside, the new one in, the old one removed
            old = Path(tempfile.mkdtemp(dir=folder.parent, prefix=f".{folder.name}{TEMP_MARK}old."))
            os.replace(folder, old / folder.name)
        os.replace(tmp, folder)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        if writer is not None:
            writer.close()
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return folder


def import_lerobot(folder: str | os.PathLike[str]) -> DemonstrationSet:
    """The :class:`DemonstrationSet` of a LeRobot folder written by :func:`export_lerobot`, bit for bit."""
    pa, pq = _pyarrow()
    folder = Path(folder)
    info_path = folder / "meta/info.json"
    if not folder.exists():
        raise DatasetFormatError(f"{folder}: no such folder; expected a LeRobot v3.0 dataset folder")
    if not info_path.is_file():
        raise DatasetFormatError(f"{folder}: lacks meta/info.json; expected a LeRobot v3.0 dataset folder")
    try:
        info = json.loads(info_path.read_text())
    except (ValueError, UnicodeDecodeError) as exc:
        raise DatasetFormatError(f"{info_path}: not JSON ({exc})") from None
    if info.get("codebase_version") != CODEBASE_VERSION:
        raise DatasetFormatError(f"{info_path}: field 'codebase_version' is {info.get('codebase_version')!r}; "
                                 f"expected {CODEBASE_VERSION!r}")
    extra_path = folder / LFD_SIM_PATH
    try:  # exports before meta/lfd_sim.json kept the same two fields in info.json
        extra = json.loads(extra_path.read_text()) if extra_path.is_file() else info
    except (ValueError, UnicodeDecodeError) as exc:
        raise DatasetFormatError(f"{extra_path}: not JSON ({exc})") from None
    meta = extra.get("lfd_sim_metadata") if isinstance(extra, dict) else None
    if not isinstance(meta, dict):
        raise DatasetFormatError(f"{extra_path}: lacks the field 'lfd_sim_metadata'; expected a dataset exported "
                                 "by lfd-sim export")
    data_path = folder / DATA_PATH.format(chunk_index=0, file_index=0)
    frames = {k for k, ft in (info.get("features") or {}).items() if isinstance(ft, dict)
              and ft.get("dtype") in ("image", "video")}  # pictures: not demonstration data, left unread
    try:
        table = pq.read_table(data_path, columns=[c for c in pq.read_schema(data_path).names if c not in frames])
    except (OSError, pa.ArrowInvalid) as exc:
        raise DatasetFormatError(f"{data_path}: unreadable parquet ({exc})") from None

    def column(name: str) -> np.ndarray:
        """(N,) of a scalar column (or of a fixed-size list of one, as exports before wrote), (N, w) of a list."""
        if name not in table.column_names:
            raise DatasetFormatError(f"{data_path}: lacks the column {name!r}; has {table.column_names}")
        col = table.column(name).combine_chunks()
        if not pa.types.is_fixed_size_list(col.type):
            return col.to_numpy()
        values = col.flatten().to_numpy().reshape(len(col), col.type.list_size)
        return values[:, 0] if col.type.list_size == 1 else values

    episode = column("episode_index")
    arrays: dict[str, np.ndarray] = {
        "format_version": np.asarray(int(extra.get("lfd_sim_format_version", FORMAT_VERSION)), dtype=np.int64),
        "metadata": np.asarray(json.dumps(meta))}
    fields = {"time": "observation.time", "joints": "observation.joints", "gripper": "observation.gripper",
              "tcp_pos": "observation.tcp_pos", "tcp_quat": "observation.tcp_quat"}
    values = {k: column(c) for k, c in fields.items()}
    names = meta.get("object_names", [])
    env_state = column("observation.environment_state") if names else None
    for i in range(int(meta.get("n_demos", 0))):
        rows = episode == i
        for k in fields:
            arrays[f"demo_{i:03d}/{k}"] = values[k][rows]
        first = env_state[rows][0] if env_state is not None and rows.any() else np.zeros(0)
        arrays[f"demo_{i:03d}/objects"] = first.reshape(-1, 3)
    return from_arrays(info_path, arrays)
