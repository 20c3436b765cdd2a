"""Dataset export and import: robomimic HDF5 and LeRobot v3.0, checked with h5py and pyarrow, round trips bit for bit."""

import json

import numpy as np
import pytest

from lfd_sim import InputError, tasks
from lfd_sim.core.errors import DatasetFormatError
from lfd_sim.data.demofile import ARRAY_FIELDS, demo_arrays, load_demonstrations, save_demonstrations

h5py = pytest.importorskip("h5py")
pq = pytest.importorskip("pyarrow.parquet")
from lfd_sim.exports import FORMATS, export, import_  # noqa: E402


@pytest.fixture(scope="module", params=tasks.names())
def demos(request, format_demo):
    """The first of the registry tests' two demonstrations of the task (``demonstrations(1, seed=2)``;
    two-cups': its first 20 s, conftest's FORMAT_SECONDS)."""
    return format_demo(request.param)


@pytest.fixture(scope="module")
def robomimic_path(demos, tmp_path_factory):
    """One robomimic export of ``demos``, read by several tests (an export replays every demo)."""
    return export(demos, "robomimic", tmp_path_factory.mktemp("robomimic") / "out.hdf5")


def _assert_same_arrays(a, b):
    assert a == b
    aa, bb = demo_arrays(a), demo_arrays(b)
    assert aa.keys() == bb.keys() and all(np.array_equal(aa[k], bb[k]) and aa[k].dtype == bb[k].dtype for k in aa)


def test_robomimic_round_trip_and_layout(demos, robomimic_path):
    path = robomimic_path
    _assert_same_arrays(import_("robomimic", path), demos)
    with h5py.File(path, "r") as f:
        data = f["data"]
        env_args = json.loads(data.attrs["env_args"])
        assert {"env_name", "env_type", "env_kwargs"} <= env_args.keys() and env_args["env_name"].startswith("lfd_sim/")
        assert data.attrs["total"] == sum(len(d.time) for d in demos)
        g = data["demo_0"]
        n = len(demos[0].time)
        assert g.attrs["num_samples"] == n and "<mujoco" in g.attrs["model_file"]
        import mujoco

        model = mujoco.MjModel.from_xml_string(g.attrs["model_file"])  # self-contained, the placement in it
        assert mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_INTEGRATION) == g["states"].shape[1]
        for name, xyz in demos[0].objects.items():
            if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name) >= 0 and name == "trash":
                assert np.allclose(model.body(name).pos[:2], xyz[:2], atol=1e-6)
        assert g["actions"].shape == (n, 6) and g["rewards"].shape == (n,) and g["dones"].shape == (n,)
        assert g["states"].shape[0] == n and g["dones"][-1] == 1
        assert set(g["obs"]) == set(g["next_obs"]) >= {"joints", "gripper", "tcp_pos", "tcp_quat"}
        assert np.array_equal(g["next_obs/joints"][:-1], g["obs/joints"][1:])
        assert list(f["mask/train"]) == [b"demo_0"] and len(f["mask/valid"]) == 0  # a single demo trains
        assert json.loads(g.attrs["condition"]) == (tasks.get(demos.task).demonstrated_conditions(demos)[0]
                                                   if demos.object_names else tasks.get(demos.task).nominal_condition())


def test_robomimic_states_replay_bit_for_bit(demos, robomimic_path):
    """Setting states[t] and applying actions[t] for one control step gives states[t + 1]."""
    import mujoco

    from lfd_sim.envs.rollout import STATE_SPEC, get_state

    with h5py.File(robomimic_path, "r") as f:
        states, actions = f["data/demo_0/states"][()], f["data/demo_0/actions"][()]
    task = tasks.get(demos.task)
    model = task.model("replay-test")
    if task.objects:  # the bin stands where the demonstration put it (a model quantity)
        task.prepare(model, mujoco.MjData(model), task.demonstrated_conditions(demos)[0])
    data = mujoco.MjData(model)
    for t in (0, len(states) // 2):
        mujoco.mj_setState(model, data, states[t], STATE_SPEC)
        data.ctrl[:6] = actions[t]
        mujoco.mj_step(model, data, 5)
        assert np.array_equal(get_state(model, data), states[t + 1])


def test_robomimic_env_args_rebuild_the_environment_at_a_demos_state(demos, robomimic_path):
    """env_args -> :func:`lfd_sim.envs.from_env_args` (``gymnasium.make(env_name, **env_kwargs)``; the same
    env_kwargs load the dm_control environment); a demo's ``condition`` and ``states[t]`` -> ``reset``
    (robomimic's ``reset_to``), at the state bit for bit; ``actions[t]`` then gives ``states[t + 1]``."""
    pytest.importorskip("gymnasium")
    import lfd_sim.envs as envs
    from lfd_sim.envs.rollout import get_state

    with h5py.File(robomimic_path, "r") as f:
        env_args = f["data"].attrs["env_args"]
        g = f["data/demo_0"]
        condition, states, actions = json.loads(g.attrs["condition"]), g["states"][()], g["actions"][()]
        recorded = {k: g["obs"][k][0] for k in g["obs"]}
    meta = json.loads(env_args)
    assert meta["env_kwargs"] == {"task": demos.task, "condition": "random"}
    assert envs.load(**meta["env_kwargs"]).task.condition_kind == "random"
    env = envs.from_env_args(env_args)
    physics = env.unwrapped.env.physics
    for t in (0, len(states) // 2):
        obs, info = env.reset(options={"condition": condition, "state": states[t]})
        assert np.array_equal(get_state(physics.model.ptr, physics.data.ptr), states[t])
        assert info["condition"] == condition
        if t == 0:  # the replay starts at the recorded first joints (the scene's set-up moves them < 2e-12 rad)
            assert np.allclose(obs["joints"], recorded["joints"], atol=1e-9)
            assert np.allclose(obs["tcp_pos"], recorded["tcp_pos"], atol=1e-9)
            for name in demos.object_names:
                assert np.allclose(obs[f"{name}_pos"][:2], recorded[f"{name}_pos"][:2], atol=1e-9)
        env.step(actions[t])
        assert np.array_equal(get_state(physics.model.ptr, physics.data.ptr), states[t + 1])


def test_validation_split_is_every_tenth_demo_counted_back_from_the_last():
    from lfd_sim.exports.robomimic import validation_demos

    assert validation_demos(0) == validation_demos(1) == []
    assert validation_demos(2) == [1] and validation_demos(10) == [9] and validation_demos(11) == [0, 10]
    assert validation_demos(25) == [4, 14, 24] and validation_demos(5, every=2) == [0, 2, 4]
    for n in range(2, 60):
        assert validation_demos(n) and 0.05 <= len(validation_demos(n)) / n <= 0.5


def test_env_args_bad_input_names_the_choices():
    pytest.importorskip("gymnasium")
    import lfd_sim.envs as envs

    with pytest.raises(InputError, match=r"env_name 'Hopper-v4'; expected one of \['lfd_sim/FigureEight-v0'"):
        envs.from_env_args({"env_name": "Hopper-v4", "env_kwargs": {}})
    with pytest.raises(InputError, match="env_kwargs task 'figure-eight' is not the task of 'lfd_sim/GraspEmpty-v0'"):
        envs.from_env_args({"env_name": "lfd_sim/GraspEmpty-v0", "env_kwargs": {"task": "figure-eight"}})
    with pytest.raises(InputError, match="env_args: not JSON"):
        envs.from_env_args("{")


LEROBOT_STATS = {"min", "max", "mean", "std", "count", "q01", "q10", "q50", "q90", "q99"}


def test_lerobot_round_trip_and_layout(demos, tmp_path):
    """The layout lerobot 0.6.1 reads (tests/exports/test_export_readers.py loads it with LeRobotDataset itself)."""
    import pyarrow as pa

    out = export(demos, "lerobot", tmp_path / "ds")
    _assert_same_arrays(import_("lerobot", out), demos)
    info = json.loads((out / "meta/info.json").read_text())
    assert info["codebase_version"] == "v3.0" and info["fps"] == 100 and info["total_episodes"] == 1
    assert all({"dtype", "shape", "names"} <= v.keys() for v in info["features"].values())
    assert not [k for k in info if k.startswith("lfd_sim")]  # LeRobot's DatasetInfo has no such field
    assert info["features"]["next.done"]["dtype"] == "bool" and info["features"]["next.reward"]["dtype"] == "float32"
    data = pq.read_table(out / "data/chunk-000/file-000.parquet")
    assert set(data.column_names) == set(info["features"])
    for name, ft in info["features"].items():  # LeRobot's rule: shape [1] is a scalar column, wider a list
        typ, dtype = data.schema.field(name).type, pa.from_numpy_dtype(np.dtype(ft["dtype"]))
        if ft["shape"] == [1]:
            assert typ == dtype, name
        else:
            assert pa.types.is_fixed_size_list(typ) and typ.list_size == ft["shape"][0], name
            assert typ.value_type == dtype, name
    assert data.num_rows == info["total_frames"] == len(demos[0].time)
    episodes = pq.read_table(out / "meta/episodes/chunk-000/file-000.parquet")
    assert {"episode_index", "length", "dataset_from_index", "dataset_to_index",
            "stats/action/q99"} <= set(episodes.column_names)
    assert pq.read_table(out / "meta/tasks.parquet").column_names == ["task_index", "task"]
    stats = json.loads((out / "meta/stats.json").read_text())
    assert stats.keys() == info["features"].keys() and all(v.keys() == LEROBOT_STATS for v in stats.values())
    assert all(len(stats[k]["mean"]) == ft["shape"][0] for k, ft in info["features"].items())
    assert "lfd_sim_metadata" in json.loads((out / "meta/lfd_sim.json").read_text())
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary folder left


# The command line and a folder exported over are the generic code, whatever the task: checked on a task
# without objects and one with (every task's own export is checked above, so these do not run over the
# registry).
@pytest.mark.parametrize("name", ["figure-eight", "pick-place"])
def test_an_export_over_a_folder_replaces_it_whole(name, recorded, tmp_path):
    from dataclasses import replace

    both = load_demonstrations(recorded(name, 2, 2))
    out = export(both, "lerobot", tmp_path / "ds")
    one = replace(both, demos=both.demos[:1])
    export(one, "lerobot", out)  # replaced whole: nothing of the two-demonstration set is left
    _assert_same_arrays(import_("lerobot", out), one)
    assert json.loads((out / "meta/info.json").read_text())["total_episodes"] == 1


@pytest.mark.parametrize("name", ["figure-eight", "pick-place"])
def test_cli_round_trip_gives_the_same_file_bytes(name, recorded, tmp_path):
    from dataclasses import replace

    from lfd_sim.commands import export as cmd

    both = load_demonstrations(recorded(name, 2, 2))
    src = save_demonstrations(tmp_path / "demos.npz", replace(both, demos=both.demos[:1]))
    for fmt, out in (("robomimic", tmp_path / "d.hdf5"), ("lerobot", tmp_path / "d")):
        assert cmd.main([str(src), "--format", fmt, str(out)]) == 0
        assert cmd.main_import([str(out), "--format", fmt, str(tmp_path / f"back_{fmt}.npz")]) == 0
        assert (tmp_path / f"back_{fmt}.npz").read_bytes() == src.read_bytes()


def test_bad_input_names_the_file_and_the_field(tmp_path):
    demos = tasks.get("figure-eight").demonstrations(1, seed=0, workers=1)
    with pytest.raises(InputError, match=r"format 'csv': expected one of \['robomimic', 'lerobot'\]"):
        export(demos, "csv", tmp_path / "x")
    with pytest.raises(DatasetFormatError, match="missing.hdf5: no such file"):
        import_("robomimic", tmp_path / "missing.hdf5")
    npz = save_demonstrations(tmp_path / "demos.npz", demos)
    with pytest.raises(DatasetFormatError, match="demos.npz: not an HDF5 file"):
        import_("robomimic", npz)
    with pytest.raises(DatasetFormatError, match="lacks meta/info.json"):
        import_("lerobot", tmp_path)
    path = export(demos, "robomimic", tmp_path / "out.hdf5")
    with h5py.File(path, "a") as f:
        del f["data/demo_0/obs/tcp_pos"]
    with pytest.raises(DatasetFormatError, match=r"out.hdf5: lacks dataset data/demo_0/obs/'tcp_pos'"):
        import_("robomimic", path)
    with h5py.File(tmp_path / "other.hdf5", "w") as f:
        f.create_group("data")
    with pytest.raises(DatasetFormatError, match="other.hdf5: data has no attribute 'lfd_sim_metadata'"):
        import_("robomimic", tmp_path / "other.hdf5")
    out = export(demos, "lerobot", tmp_path / "ds")
    info = json.loads((out / "meta/info.json").read_text())
    (out / "meta/info.json").write_text(json.dumps({**info, "codebase_version": "v2.1"}))
    with pytest.raises(DatasetFormatError, match="field 'codebase_version' is 'v2.1'; expected 'v3.0'"):
        import_("lerobot", out)
    assert set(FORMATS) == {"robomimic", "lerobot"} and "objects" in ARRAY_FIELDS
