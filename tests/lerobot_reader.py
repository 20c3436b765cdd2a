"""Read an ``lfd-sim export --format lerobot`` folder with LeRobot itself and check it against the
demonstrations file: items, a DataLoader batch and ``delta_timestamps`` action chunks.

    python tests/lerobot_reader.py DATASET_DIR DEMOS.npz ACTIONS.npz

Runs in any environment with lerobot[dataset]==0.6.1 (Python >= 3.12, torch, numpy < 2.3): lfd_sim's own
with the [lerobot] extra, or a separate LeRobot one; it imports only numpy, torch and lerobot, and reads the
demonstrations file with numpy. ACTIONS.npz holds ``demo_<i>`` (T, 6), the actions the export stored. LeRobot hands every
float column over as a float32 tensor (``hf_transform_to_torch``), so values are compared with the float32
of the float64 in the files. Prints what it read as one JSON line; exits non-zero on the first mismatch.
"""

from __future__ import annotations

import json
import sys

import numpy as np
import torch
from lerobot.datasets.lerobot_dataset import LeRobotDataset

CHUNK = 10  # action chunk length [samples]


def f32(a: np.ndarray) -> torch.Tensor:
    return torch.from_numpy(np.asarray(a, dtype=np.float32))


def check(root: str, demos_path: str, actions_path: str) -> dict:
    demos, acts = np.load(demos_path), np.load(actions_path)
    meta = json.loads(str(demos["metadata"]))
    n = int(meta["n_demos"])
    lengths = [len(demos[f"demo_{i:03d}/time"]) for i in range(n)]
    actions = [acts[f"demo_{i}"] for i in range(n)]
    ds = LeRobotDataset(repo_id="local/katana", root=root)
    assert len(ds) == sum(lengths) and ds.num_episodes == n and ds.fps == int(round(meta["rate_hz"])), ds

    i, t = n - 1, 50  # sample 50 of the last demo
    d = {k: demos[f"demo_{i:03d}/{k}"] for k in ("time", "joints", "gripper", "objects")}
    item = ds[sum(lengths[:i]) + t]
    assert item["episode_index"].item() == i and item["frame_index"].item() == t
    assert torch.equal(item["observation.joints"], f32(d["joints"][t]))
    assert torch.equal(item["observation.state"], f32(np.append(d["joints"][t], d["gripper"][t])))
    assert item["observation.gripper"].shape == () and item["observation.gripper"].item() == np.float32(d["gripper"][t])
    assert item["observation.time"].item() == np.float32(d["time"][t])
    if len(d["objects"]):
        assert torch.equal(item["observation.environment_state"], f32(d["objects"].ravel()))
    assert torch.equal(item["action"], f32(actions[i][t]))
    assert item["next.done"].dtype == torch.bool and not item["next.done"].item()

    batch = next(iter(torch.utils.data.DataLoader(ds, batch_size=16, shuffle=False)))
    assert batch["action"].shape == (16, 6) and torch.equal(batch["action"], f32(actions[0][:16]))
    assert batch["observation.gripper"].shape == (16,) and len(batch["task"]) == 16

    chunked = LeRobotDataset(repo_id="local/katana", root=root,
                             delta_timestamps={"action": [k / ds.fps for k in range(CHUNK)]})
    chunks = {}
    for t in (0, lengths[0] - 4):  # a full chunk, and one running past the end of demo 0 (padded)
        c = chunked[t]
        want = actions[0][np.minimum(np.arange(t, t + CHUNK), lengths[0] - 1)]  # LeRobot repeats the last
        assert c["action"].shape == (CHUNK, 6) and torch.equal(c["action"], f32(want)), t
        assert c["action_is_pad"].tolist() == [t + k >= lengths[0] for k in range(CHUNK)], t
        pad = "".join("1" if p else "0" for p in c["action_is_pad"])
        chunks[t] = {"action": tuple(c["action"].shape), "action_is_pad": pad}

    stats = ds.meta.stats
    assert {"min", "max", "mean", "std", "count", "q01", "q99"} <= stats["action"].keys()
    assert np.allclose(stats["action"]["mean"], np.vstack(actions).mean(0))
    shapes = lambda x: {k: f"{tuple(v.shape)} {str(v.dtype).removeprefix('torch.')}"  # noqa: E731
                        if hasattr(v, "shape") else type(v).__name__ for k, v in x.items()}
    return {"frames": len(ds), "episodes": ds.num_episodes, "item": shapes(item), "task": item["task"],
            "batch": shapes(batch), "action_chunks": chunks, "stats_keys": sorted(stats["action"])}


if __name__ == "__main__":
    print(json.dumps(check(*sys.argv[1:4])))
