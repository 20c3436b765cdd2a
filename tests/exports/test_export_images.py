"""Exports with camera images: robomimic's ``obs/<camera>_image`` and LeRobot's ``observation.images.<camera>``
are the cameras' pictures of the replayed states, read as the field's own readers read them (robomimic 0.3.0's
``SequenceDataset``, lerobot 0.6.1's ``LeRobotDataset``), the same bytes for the same demonstrations, and the
imports still give the demonstrations back bit for bit; a camera the scene lacks is named and nothing is written.

On two grasp-empty demonstrations cut to their first :data:`SAMPLES` samples (the replay renders every sample
the same way) at :data:`SIZE`, not square, so that height and width cannot trade places unseen. The readers
skip where they are not installed, as in ``tests/exports/test_export_readers.py``: robomimic in lfd_sim's environment,
LeRobot in a process of its own, under this interpreter where lerobot imports here or the one named by
``LFD_SIM_LEROBOT_PYTHON``.
"""

import copy
import importlib.util
import io
import json
import os
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

HAVE_ROBOMIMIC = importlib.util.find_spec("robomimic") is not None
if HAVE_ROBOMIMIC:  # torch's triton loaded after Mesa's EGL (llvmpipe) has made a context segfaults: import first
    import robomimic.utils.file_utils  # noqa: F401

import mujoco  # noqa: E402

from lfd_sim import tasks  # noqa: E402
from lfd_sim.core.errors import InputError  # noqa: E402
from lfd_sim.data.demofile import demo_arrays, load_demonstrations, save_demonstrations  # noqa: E402
from lfd_sim.sim import render  # noqa: E402
from lfd_sim.sim.states import STATE_SPEC  # noqa: E402

h5py = pytest.importorskip("h5py")
pq = pytest.importorskip("pyarrow.parquet")
from lfd_sim.exports import export, import_  # noqa: E402

pytestmark = [pytest.mark.render, pytest.mark.usefixtures("gl_available")]
CAMERAS = ("agentview", "wrist")
SIZE = (32, 40)  # (height, width) [pixels]
SAMPLES = 100  # each demonstration's first 1 s at 100 Hz
CHUNK = 10  # robomimic's sequence length [samples]
LEROBOT_PYTHON = os.environ.get("LFD_SIM_LEROBOT_PYTHON") or (
    sys.executable if importlib.util.find_spec("lerobot") is not None else None)
needs_lerobot = pytest.mark.skipif(LEROBOT_PYTHON is None, reason=(
    "no LeRobot to read with: pip install 'lfd_sim[lerobot]' (Python >= 3.12), or set LFD_SIM_LEROBOT_PYTHON to "
    "the python of a venv with lerobot[dataset]==0.6.1"))
needs_robomimic = pytest.mark.skipif(not HAVE_ROBOMIMIC, reason=(
    "robomimic is not installed (robomimic==0.3.0 needs torch: pip install 'lfd_sim[robomimic]')"))




@pytest.fixture(scope="module")
def demos(recorded):
    """``grasp-empty`` ``demonstrations(2, seed=2)``, each cut to its first :data:`SAMPLES` samples."""
    both = load_demonstrations(recorded("grasp-empty", 2, 2))

    def cut(d):
        return replace(d, **{k: getattr(d, k)[:SAMPLES] for k in ("time", "joints", "gripper", "tcp_pos", "tcp_quat")})

    return replace(both, demos=tuple(cut(d) for d in both.demos))


@pytest.fixture(scope="module")
def robomimic_path(demos, tmp_path_factory):
    return export(demos, "robomimic", tmp_path_factory.mktemp("robomimic") / "images.hdf5", cameras=CAMERAS,
                  image_size=SIZE)


@pytest.fixture(scope="module")
def lerobot_root(demos, tmp_path_factory):
    return export(demos, "lerobot", tmp_path_factory.mktemp("lerobot") / "images", cameras=CAMERAS, image_size=SIZE)


def _pictures(task, condition, states, camera, times):
    """``camera``'s pictures (H, W, 3) of ``states[t]`` for t in ``times``, drawn apart from any export: the
    demonstration's scene (the bin placed by the task's ``prepare``), each state set and ``mj_forward``."""
    model = copy.copy(task.play_model(condition))
    task.prepare(model, mujoco.MjData(model), condition)
    data = mujoco.MjData(model)
    with render.Camera(model, camera, SIZE[1], SIZE[0]) as cam:
        out = []
        for t in times:
            mujoco.mj_setState(model, data, states[t], STATE_SPEC)
            mujoco.mj_forward(model, data)
            out.append(cam.render(data))
    return out


def _same_demonstrations(a, b):
    aa, bb = demo_arrays(a), demo_arrays(b)
    assert a == b and aa.keys() == bb.keys()
    assert all(np.array_equal(aa[k], bb[k]) and aa[k].dtype == bb[k].dtype for k in aa)


def test_a_replays_images_are_its_states_pictures_and_change_no_physics(demos):
    from lfd_sim.envs.rollout import replay

    bare, seen = replay(demos, 1), replay(demos, 1, cameras=CAMERAS, image_size=SIZE)
    assert bare.images == {}
    for field in ("actions", "states", "rewards", "dones"):  # bit for bit, with cameras or without
        assert np.array_equal(getattr(bare, field), getattr(seen, field)), field
    assert list(seen.images) == list(CAMERAS)
    assert all(v.shape == (SAMPLES, *SIZE, 3) and v.dtype == np.uint8 for v in seen.images.values())
    task = tasks.get("grasp-empty")
    times = (0, 1, SAMPLES - 1)
    wrist = _pictures(task, task.demonstrated_conditions(demos)[1], seen.states, "wrist", times)
    assert all(np.array_equal(seen.images["wrist"][t], image) for t, image in zip(times, wrist))


def test_robomimic_file_holds_the_pictures_of_its_states(demos, robomimic_path):
    task = tasks.get("grasp-empty")
    with h5py.File(robomimic_path, "r") as f:
        g = f["data/demo_0"]
        states, condition = g["states"][()], json.loads(g.attrs["condition"])
        for camera in CAMERAS:
            obs, nxt = g[f"obs/{camera}_image"], g[f"next_obs/{camera}_image"]
            assert obs.shape == nxt.shape == (SAMPLES, *SIZE, 3) and obs.dtype == nxt.dtype == np.uint8
            assert obs.compression == "gzip" and obs.chunks == (1, *SIZE, 3)  # as robomimic's own image files
            frames, after = obs[()], nxt[()]
            assert np.array_equal(after[:-1], frames[1:]) and np.array_equal(after[-1], frames[-1])
            times = (0, SAMPLES // 2, SAMPLES - 1)
            for t, image in zip(times, _pictures(task, condition, states, camera, times)):
                assert np.array_equal(frames[t], image), (camera, t)
            assert frames.std() > 5 and not np.array_equal(frames[0], frames[-1])  # a scene, and the arm moved
        assert not np.array_equal(g["obs/agentview_image"][0], f["data/demo_1/obs/agentview_image"][0])  # its bin


def test_imports_give_the_demonstrations_back_bit_for_bit(demos, robomimic_path, lerobot_root):
    _same_demonstrations(import_("robomimic", robomimic_path), demos)
    _same_demonstrations(import_("lerobot", lerobot_root), demos)


def test_the_same_demonstrations_give_the_same_image_bytes(demos, robomimic_path, lerobot_root, tmp_path):
    again = export(demos, "robomimic", tmp_path / "again.hdf5", cameras=CAMERAS, image_size=SIZE)
    with h5py.File(robomimic_path, "r") as a, h5py.File(again, "r") as b:
        for i in range(len(demos)):
            for key in (f"{group}/{c}_image" for group in ("obs", "next_obs") for c in CAMERAS):
                assert a[f"data/demo_{i}/{key}"][()].tobytes() == b[f"data/demo_{i}/{key}"][()].tobytes(), key
    folder = export(demos, "lerobot", tmp_path / "again", cameras=CAMERAS, image_size=SIZE)
    names = [f"observation.images.{c}" for c in CAMERAS]
    first, second = (pq.read_table(root / "data/chunk-000/file-000.parquet", columns=names)
                     for root in (lerobot_root, folder))
    assert first.equals(second)  # the same PNG bytes
    assert (lerobot_root / "meta/stats.json").read_bytes() == (folder / "meta/stats.json").read_bytes()


def test_lerobot_image_features_column_and_stats(demos, lerobot_root, robomimic_path):
    import pyarrow as pa
    from PIL import Image

    from lfd_sim.exports.lerobot import image_stats, pixel_counts

    info = json.loads((lerobot_root / "meta/info.json").read_text())
    table = pq.read_table(lerobot_root / "data/chunk-000/file-000.parquet")
    stats = json.loads((lerobot_root / "meta/stats.json").read_text())
    episodes = pq.read_table(lerobot_root / "meta/episodes/chunk-000/file-000.parquet")
    assert pq.ParquetFile(lerobot_root / "data/chunk-000/file-000.parquet").metadata.num_row_groups == len(demos)
    assert set(table.column_names) == set(info["features"]) == set(stats)
    for camera in CAMERAS:
        key = f"observation.images.{camera}"
        assert info["features"][key] == {"dtype": "image", "shape": [*SIZE, 3],
                                         "names": ["height", "width", "channels"], "info": {"is_depth_map": False}}
        assert table.schema.field(key).type == pa.struct({"bytes": pa.binary(), "path": pa.string()})  # datasets.Image
        cells = table.column(key).to_pylist()
        frames = np.stack([np.asarray(Image.open(io.BytesIO(c["bytes"]))) for c in cells])  # (N, H, W, 3) uint8
        assert frames.shape == (len(demos) * SAMPLES, *SIZE, 3) and frames.dtype == np.uint8
        assert all(c["path"] is None for c in cells)
        pixels = frames.reshape(-1, 3) / 255.0  # (N H W, 3) on [0, 1], as LeRobot's stats are
        got = {k: np.asarray(v) for k, v in stats[key].items()}
        assert all(v.shape == (3, 1, 1) for k, v in got.items() if k != "count")
        assert got["count"].tolist() == [len(frames)]
        for name, want in (("min", pixels.min(0)), ("max", pixels.max(0)), ("mean", pixels.mean(0)),
                           ("std", pixels.std(0)), *((f"q{round(q * 100):02d}", np.quantile(pixels, q, axis=0))
                                                     for q in (0.01, 0.10, 0.50, 0.90, 0.99))):
            assert np.allclose(got[name].ravel(), want, rtol=1e-12, atol=1e-14), (key, name)
        first = frames[:SAMPLES]  # episode 0's own, flattened as LeRobot's writer keeps them
        assert episodes.column(f"stats/{key}/mean").to_pylist()[0] == image_stats(pixel_counts(first), SAMPLES)["mean"]
        assert episodes.column(f"stats/{key}/count").to_pylist() == [[SAMPLES]] * len(demos)
        with h5py.File(robomimic_path, "r") as f:  # the same pictures as robomimic's file holds
            assert np.array_equal(f[f"data/demo_1/obs/{camera}_image"][()], frames[SAMPLES:])


@needs_robomimic
def test_robomimic_sequence_dataset_reads_the_images(robomimic_path):
    import robomimic.utils.obs_utils as ObsUtils
    import torch
    from robomimic.utils.dataset import SequenceDataset

    images = [f"{c}_image" for c in CAMERAS]
    ObsUtils.initialize_obs_utils_with_obs_specs({"obs": {"low_dim": ["joints"], "rgb": images}})
    data = SequenceDataset(hdf5_path=str(robomimic_path), obs_keys=["joints", *images], dataset_keys=("actions",),
                           seq_length=CHUNK, filter_by_attribute="train", hdf5_cache_mode="low_dim")
    item = data[3]
    with h5py.File(robomimic_path, "r") as f:
        stored = {k: f[f"data/demo_0/obs/{k}"][()] for k in images}
    for k in images:  # robomimic 0.3.0 hands the frames over as stored: (seq, H, W, 3) uint8
        assert item["obs"][k].shape == (CHUNK, *SIZE, 3) and item["obs"][k].dtype == np.uint8
        assert np.array_equal(item["obs"][k], stored[k][3:3 + CHUNK])
    batch = next(iter(torch.utils.data.DataLoader(data, batch_size=4, shuffle=False)))
    for k in images:
        assert batch["obs"][k].shape == (4, CHUNK, *SIZE, 3) and batch["obs"][k].dtype == torch.uint8
    ready = ObsUtils.process_obs_dict(batch["obs"])  # what its algorithms' postprocess_batch_for_training does
    for k in images:  # rgb: (batch, seq, 3, H, W) float32 in [0, 1]
        assert ready[k].shape == (4, CHUNK, 3, *SIZE) and ready[k].dtype == torch.float32
        assert 0.0 <= ready[k].min() and ready[k].max() <= 1.0
        assert torch.equal(ready[k][0, 0], torch.from_numpy(stored[k][0].transpose(2, 0, 1).astype(np.float32) / 255.0))
    assert batch["obs"]["joints"].shape == (4, CHUNK, 5)
    shapes = lambda d: ", ".join(f"{k} {tuple(v.shape)} {v.dtype}" for k, v in d.items())  # noqa: E731
    print(f"robomimic SequenceDataset: item {shapes(item['obs'])}; batch {shapes(batch['obs'])}; "
          f"processed {shapes({k: ready[k] for k in images})}")


LEROBOT_READER = r'''
import json, sys
import numpy as np, torch
from lerobot.datasets.compute_stats import aggregate_stats
from lerobot.datasets.lerobot_dataset import LeRobotDataset
import pyarrow.parquet as pq

root, frames_path = sys.argv[1], sys.argv[2]
want = np.load(frames_path)  # "<camera>": (N, H, W, 3) uint8, every sample of every episode
ds = LeRobotDataset(repo_id="local/katana", root=root)
shape = lambda v: f"{tuple(v.shape)} {str(v.dtype).removeprefix('torch.')}"
seen = {"frames": len(ds), "episodes": ds.num_episodes, "camera_keys": ds.meta.camera_keys, "item": {}, "batch": {}}
for camera, frames in want.items():
    key = f"observation.images.{camera}"
    for index in (0, len(frames) - 1):
        image = ds[index][key]  # (3, H, W) float32 in [0, 1]
        assert image.dtype == torch.float32 and 0 <= image.min() and image.max() <= 1, (key, index)
        back = (image * 255).round().to(torch.uint8).permute(1, 2, 0).numpy()
        assert np.array_equal(back, frames[index]), (key, index)
    seen["item"][key] = shape(image)
    stats = ds.meta.stats[key]
    assert all(v.shape == (3, 1, 1) for k, v in stats.items() if k != "count"), {k: v.shape for k, v in stats.items()}
    seen["stats_shape"] = str(tuple(stats["mean"].shape))
batch = next(iter(torch.utils.data.DataLoader(ds, batch_size=4, shuffle=False)))
seen["batch"] = {k: shape(v) for k, v in batch.items() if hasattr(v, "shape")}
episodes = pq.read_table(f"{root}/meta/episodes/chunk-000/file-000.parquet").to_pylist()
per = [{k: {} for k in ds.meta.stats} for _ in episodes]
for e, row in zip(per, episodes):
    for column, value in row.items():
        if column.startswith("stats/"):
            _, feature, stat = column.split("/")
            e[feature][stat] = np.asarray(value)
merged = aggregate_stats(per)  # LeRobot's checks of every stat's shape, and its merge of the episodes
for camera in want:
    key = f"observation.images.{camera}"
    for stat in ("min", "max", "mean", "std"):
        assert np.allclose(merged[key][stat], ds.meta.stats[key][stat], rtol=1e-9), (key, stat)
print(json.dumps(seen))
'''


@needs_lerobot
def test_lerobot_dataset_reads_the_images(lerobot_root, tmp_path):
    table = pq.read_table(lerobot_root / "data/chunk-000/file-000.parquet")
    from PIL import Image

    frames = {c: np.stack([np.asarray(Image.open(io.BytesIO(cell["bytes"])))
                           for cell in table.column(f"observation.images.{c}").to_pylist()]) for c in CAMERAS}
    np.savez(tmp_path / "frames.npz", **frames)
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "HF_HOME": str(tmp_path / "hf")}  # a local folder: no hub
    run = subprocess.run([LEROBOT_PYTHON, "-c", LEROBOT_READER, str(lerobot_root), str(tmp_path / "frames.npz")],
                         capture_output=True, text=True, timeout=600, env=env, check=False)
    assert run.returncode == 0, f"LeRobot's reader failed:\n{run.stdout}\n{run.stderr[-4000:]}"
    seen = json.loads(run.stdout.strip().splitlines()[-1])
    print(f"LeRobotDataset: {json.dumps(seen)}")  # pytest -s shows what LeRobot handed over
    h, w = SIZE
    assert seen["frames"] == 2 * SAMPLES and seen["episodes"] == 2
    assert seen["camera_keys"] == [f"observation.images.{c}" for c in CAMERAS] and seen["stats_shape"] == "(3, 1, 1)"
    for c in CAMERAS:
        assert seen["item"][f"observation.images.{c}"] == f"(3, {h}, {w}) float32"
        assert seen["batch"][f"observation.images.{c}"] == f"(4, 3, {h}, {w}) float32"


def test_cli_exports_images_and_imports_the_same_file(demos, tmp_path):
    from lfd_sim.commands import export as cmd

    src = save_demonstrations(tmp_path / "demos.npz", replace(demos, demos=demos.demos[:1]))
    out = tmp_path / "one"
    assert cmd.main([str(src), "--format", "lerobot", str(out), "--cameras", "wrist", "--image-size", "16"]) == 0
    features = json.loads((out / "meta/info.json").read_text())["features"]
    assert features["observation.images.wrist"]["shape"] == [16, 16, 3]
    assert cmd.main_import([str(out), "--format", "lerobot", str(tmp_path / "back.npz")]) == 0
    assert (tmp_path / "back.npz").read_bytes() == src.read_bytes()


def test_a_camera_the_scene_lacks_is_named_and_nothing_is_written(demos, tmp_path, capsys):
    from lfd_sim.commands import export as cmd
    from lfd_sim.core.cli import run

    src = save_demonstrations(tmp_path / "demos.npz", replace(demos, demos=demos.demos[:1]))
    kept = tmp_path / "kept.hdf5"
    kept.write_bytes(b"an earlier export")
    for fmt, out in (("robomimic", tmp_path / "new.hdf5"), ("robomimic", kept), ("lerobot", tmp_path / "new")):
        assert run(cmd.main, [str(src), "--format", fmt, str(out), "--cameras", "wrist", "agentveiw"]) == 1
        err = capsys.readouterr().err
        assert "model has no camera named 'agentveiw'; available: [" in err and "'agentview'" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demos.npz", "kept.hdf5"]  # no file, folder or temporary
    assert kept.read_bytes() == b"an earlier export"
    with pytest.raises(InputError, match=r"cameras \['wrist'\] with replayed=False: .* pass replayed=True"):
        from lfd_sim.exports.robomimic import export_robomimic

        export_robomimic(demos, tmp_path / "x.hdf5", replayed=False, cameras=("wrist",))
    with pytest.raises(InputError, match="image_size"):
        export(demos, "lerobot", tmp_path / "y", cameras=CAMERAS, image_size=4)
    assert not (tmp_path / "x.hdf5").exists() and not (tmp_path / "y").exists()
