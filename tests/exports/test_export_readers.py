"""The exports read by the field's own readers: lerobot 0.6.1's ``LeRobotDataset`` and robomimic 0.3.0's
``SequenceDataset``, on an export of two grasp-empty demonstrations.

Both readers pull in torch, so the project's test extra does not install them and these tests skip where
they are absent. robomimic 0.3.0 shares lfd_sim's environment (``pip install 'lfd_sim[robomimic]'``), and
so does lerobot 0.6.1 on Python >= 3.12 (``pip install 'lfd_sim[lerobot]'``, with robomimic, ``pip check``
clean; its numpy < 2.3 is within lfd_sim's range). LeRobot reads the folder as a user's training run
would, in a process of its own: ``tests/lerobot_reader.py`` runs under this interpreter where lerobot
imports here, or the one named by ``LFD_SIM_LEROBOT_PYTHON`` (a separate LeRobot environment).
"""

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lfd_sim import tasks
from lfd_sim.data.demofile import demo_arrays, save_demonstrations

LEROBOT_PYTHON = os.environ.get("LFD_SIM_LEROBOT_PYTHON") or (
    sys.executable if importlib.util.find_spec("lerobot") is not None else None)
HAVE_ROBOMIMIC = importlib.util.find_spec("robomimic") is not None
if HAVE_ROBOMIMIC:  # torch's triton loaded after Mesa's EGL (llvmpipe) has made a context segfaults: import first
    import robomimic.utils.file_utils  # noqa: F401
needs_lerobot = pytest.mark.skipif(LEROBOT_PYTHON is None, reason=(
    "no LeRobot to read with: pip install 'lfd_sim[lerobot]' (Python >= 3.12), or set LFD_SIM_LEROBOT_PYTHON to "
    "the python of a venv with lerobot[dataset]==0.6.1"))
needs_robomimic = pytest.mark.skipif(not HAVE_ROBOMIMIC, reason=(
    "robomimic is not installed (robomimic==0.3.0 needs torch: pip install 'lfd_sim[robomimic]')"))
CHUNK = 10  # action chunk length [samples], 0.1 s at 100 Hz
READER = Path(__file__).resolve().parents[1] / "lerobot_reader.py"


@pytest.fixture(scope="module")
def grasp():
    """Two grasp-empty demonstrations and the actions an export stores for them (T, 6) each."""
    from lfd_sim.envs.rollout import demonstration_actions

    task = tasks.get("grasp-empty")
    demos = task.demonstrations(2, seed=2, workers=1)
    return demos, [demonstration_actions(d, task.model()) for d in demos]


@needs_lerobot
def test_lerobot_dataset_loads_the_export_items_batches_and_action_chunks(grasp, tmp_path):
    from lfd_sim.exports import export, import_

    demos, actions = grasp
    root = export(demos, "lerobot", tmp_path / "katana")
    demos_path = save_demonstrations(tmp_path / "demos.npz", demos)
    np.savez(tmp_path / "actions.npz", **{f"demo_{i}": a for i, a in enumerate(actions)})
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "HF_HOME": str(tmp_path / "hf")}  # a local folder: no hub
    run = subprocess.run([LEROBOT_PYTHON, str(READER), str(root), str(demos_path), str(tmp_path / "actions.npz")],
                         capture_output=True, text=True, timeout=600, env=env)
    assert run.returncode == 0, f"{READER.name} failed:\n{run.stdout}\n{run.stderr[-4000:]}"
    seen = json.loads(run.stdout.strip().splitlines()[-1])
    for key, value in seen.items():  # pytest -s shows what LeRobot handed over
        print(f"{key}: {json.dumps(value)}")
    assert seen["frames"] == sum(len(d.time) for d in demos) and seen["episodes"] == 2
    assert seen["batch"]["action"] == "(16, 6) float32" and seen["batch"]["observation.gripper"] == "(16,) float32"

    back = import_("lerobot", root)  # and the folder LeRobot read gives the demonstrations back exactly
    a, b = demo_arrays(back), demo_arrays(demos)
    assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) and a[k].dtype == b[k].dtype for k in a)


@needs_robomimic
def test_robomimic_sequence_dataset_loads_the_splits_and_env_args_rebuild_the_environment(grasp, tmp_path):
    import h5py
    import robomimic.utils.file_utils as FileUtils
    import robomimic.utils.obs_utils as ObsUtils
    import torch
    from robomimic.utils.dataset import SequenceDataset

    import lfd_sim.envs as envs
    from lfd_sim.exports import export
    from lfd_sim.envs.rollout import get_state

    demos, actions = grasp
    path = export(demos, "robomimic", tmp_path / "katana.hdf5")
    obs_keys = ["joints", "gripper", "tcp_pos", "tcp_quat", "cup_pos", "trash_pos"]
    ObsUtils.initialize_obs_utils_with_obs_specs({"obs": {"low_dim": obs_keys}})
    sets = {split: SequenceDataset(hdf5_path=str(path), obs_keys=obs_keys, dataset_keys=("actions", "rewards", "dones"),
                                   seq_length=CHUNK, filter_by_attribute=split, hdf5_cache_mode=None)
            for split in ("train", "valid")}
    assert sets["train"].demos == ["demo_0"] and sets["valid"].demos == ["demo_1"]  # every tenth from the last
    assert len(sets["train"]) == len(demos[0].time) and len(sets["valid"]) == len(demos[1].time)
    batch = next(iter(torch.utils.data.DataLoader(sets["train"], batch_size=4, shuffle=False)))
    assert batch["actions"].shape == (4, CHUNK, 6) and batch["obs"]["joints"].shape == (4, CHUNK, 5)
    assert batch["obs"]["gripper"].shape == (4, CHUNK, 1)
    assert np.array_equal(batch["actions"][0].numpy(), actions[0][:CHUNK])  # robomimic keeps float64 here
    assert np.array_equal(batch["obs"]["joints"][1].numpy(), demos[0].joints[1:1 + CHUNK])
    print(f"SequenceDataset train {sets['train'].demos} ({len(sets['train'])} sequences), valid {sets['valid'].demos}; "
          f"batch: " + ", ".join(f"{k} {tuple(v.shape)} {v.dtype}" for k, v in
                                 [("actions", batch["actions"])] + [(f"obs/{k}", v) for k, v in batch["obs"].items()]))

    env_meta = FileUtils.get_env_metadata_from_dataset(dataset_path=str(path))  # robomimic's own reader
    env = envs.from_env_args(env_meta)
    physics = env.unwrapped.env.physics
    with h5py.File(path, "r") as f:
        g = f["data/demo_1"]
        condition, states, stored = json.loads(g.attrs["condition"]), g["states"][()], g["actions"][()]
        first = {k: g["obs"][k][0] for k in obs_keys}
    assert np.array_equal(stored, actions[1])
    obs, info = env.reset(options={"condition": condition, "state": states[0]})  # robomimic's reset_to
    assert np.array_equal(get_state(physics.model.ptr, physics.data.ptr), states[0])
    assert np.allclose(obs["joints"], first["joints"], atol=1e-9)  # the recorded start (set-up: < 2e-12 rad)
    assert np.allclose(obs["tcp_pos"], first["tcp_pos"], atol=1e-9)
    assert np.allclose(obs["cup_pos"][:2], first["cup_pos"][:2], atol=1e-9)
    assert np.allclose(obs["trash_pos"][:2], first["trash_pos"][:2], atol=1e-9)
    env.step(stored[0])
    assert np.array_equal(get_state(physics.model.ptr, physics.data.ptr), states[1])
    print(f"env_args {json.dumps(env_meta)} -> {env.spec.id}; demo_1 reset to states[0] and stepped to states[1] "
          f"bit for bit; first obs joints {obs['joints'].round(6).tolist()}")
