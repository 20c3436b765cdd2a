"""Tests of lfd_sim.data.demofile: the demonstrations file format."""

from __future__ import annotations

import dataclasses
import json
import tempfile
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from lfd_sim.core.errors import DemonstrationFileError, InputError
from lfd_sim import tasks
from lfd_sim.data import demofile
from lfd_sim.data.demofile import (
    FORMAT_VERSION,
    Demonstration,
    DemonstrationSet,
    describe,
    load_demonstrations,
    save_demonstrations,
)

HYPO = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def make_demo(rng: np.random.Generator, n: int = 40, n_joints: int = 5, n_objects: int = 2,
              seed: int = 0) -> Demonstration:
    """A synthetic demonstration with n samples at 100 Hz (random values, unit quaternions)."""
    quat = rng.normal(size=(n, 4))  # (n, 4)
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    names = ["cup", "trash", "ball", "table"][:n_objects]
    return Demonstration(
        time=np.arange(n) / 100.0 + rng.uniform(0.0, 0.5),
        joints=rng.normal(size=(n, n_joints)),
        gripper=rng.uniform(0.0, 0.03, size=n),
        tcp_pos=rng.normal(size=(n, 3)),
        tcp_quat=quat,
        objects={name: rng.normal(size=3) for name in names},
        outcome={"lifted": bool(rng.integers(2)), "balls_in_trash": int(rng.integers(13)),
                 "balls_total": 12, "score": float(rng.uniform())},
        seed=seed,
        perturbation={"delay_s": float(rng.uniform(0, 0.3)), "warp_amplitude": float(rng.uniform())},
    )


def make_set(seed: int = 0, n_demos: int = 3, n_joints: int = 5, n_objects: int = 2,
             task: str = "grasp-empty") -> DemonstrationSet:
    rng = np.random.default_rng(seed)
    demos = tuple(make_demo(rng, n=int(rng.integers(20, 60)), n_joints=n_joints, n_objects=n_objects,
                            seed=seed * 100 + i) for i in range(n_demos))
    return DemonstrationSet(
        task=task, seed=seed, rate_hz=100.0,
        joint_names=tuple(f"joint{j + 1}" for j in range(n_joints)), gripper_name="finger_left",
        task_params={"cup_region": {"centre": (0.3, 0.0, 0.05), "half_size": [0.05, 0.1]},
                     "scale": np.float64(0.2)},
        demos=demos,
    )


def raw_arrays(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as f:
        return {k: f[k] for k in f.files}


def write_raw(path: Path, arrays: dict[str, Any]) -> Path:
    """Write arrays to an npz with plain numpy, bypassing every check of save_demonstrations."""
    with open(path, "wb") as file:
        np.savez_compressed(file, **arrays)
    return path


def set_metadata(arrays: dict[str, Any], **changes: Any) -> dict[str, Any]:
    meta = json.loads(str(arrays["metadata"]))
    meta.update(changes)
    return {**arrays, "metadata": np.asarray(json.dumps(meta))}


@pytest.fixture
def saved(tmp_path: Path) -> Path:
    return save_demonstrations(tmp_path / "demos.npz", make_set())


def assert_file_error(path: Path, *fragments: str) -> str:
    with pytest.raises(DemonstrationFileError) as info:
        load_demonstrations(path)
    message = str(info.value)
    assert message.startswith(str(path)), message
    for fragment in fragments:
        assert fragment in message, message
    return message


# ---------------------------------------------------------------- round trip and layout
def test_round_trip_is_exact(tmp_path: Path) -> None:
    original = make_set(seed=3)
    loaded = load_demonstrations(save_demonstrations(tmp_path / "d.npz", original))
    assert loaded == original
    for a, b in zip(original, loaded):
        for field in ("time", "joints", "gripper", "tcp_pos", "tcp_quat"):
            x, y = getattr(a, field), getattr(b, field)
            assert y.dtype == np.float64 and x.shape == y.shape and x.tobytes() == y.tobytes()
            assert not y.flags.writeable
        assert list(b.objects) == list(a.objects)
        assert all(a.objects[k].tobytes() == b.objects[k].tobytes() for k in a.objects)
        assert dict(b.outcome) == dict(a.outcome) and b.seed == a.seed
        assert dict(b.perturbation) == dict(a.perturbation)
    assert dict(loaded.task_params) == dict(original.task_params)
    assert loaded.task_params["cup_region"]["centre"] == [0.3, 0.0, 0.05]  # JSON form: tuple -> list
    assert (loaded.task, loaded.seed, loaded.rate_hz, loaded.joint_names, loaded.gripper_name) == (
        "grasp-empty", 3, 100.0, tuple(f"joint{j}" for j in range(1, 6)), "finger_left")


def test_figure_eight_without_objects_or_outcome_round_trips(tmp_path: Path) -> None:
    rng = np.random.default_rng(5)
    demo = make_demo(rng, n_objects=0)
    demo = Demonstration(demo.time, demo.joints, demo.gripper, demo.tcp_pos, demo.tcp_quat, {}, {}, 7, {})
    ds = DemonstrationSet("figure-eight", 1, 100.0, tuple(f"joint{j}" for j in range(1, 6)),
                          "finger_left", {"centre": [0.3, 0.0, 0.3], "scale": 0.1}, (demo,))
    path = save_demonstrations(tmp_path / "eight.npz", ds)
    assert load_demonstrations(path) == ds
    assert raw_arrays(path)["demo_000/objects"].shape == (0, 3)


def test_file_is_readable_with_plain_numpy_and_json(saved: Path) -> None:
    ds = make_set()
    with np.load(saved, allow_pickle=False) as f:
        arrays = {k: f[k] for k in f.files}
    assert int(arrays["format_version"]) == FORMAT_VERSION
    assert all(a.dtype.kind in "iufU" for a in arrays.values())
    meta = json.loads(str(arrays["metadata"]))
    assert meta["task"] == "grasp-empty" and meta["n_demos"] == 3 and meta["rate_hz"] == 100.0
    assert meta["joint_names"] == [f"joint{j}" for j in range(1, 6)]
    assert meta["object_names"] == ["cup", "trash"]
    assert meta["units"]["joints"] == "rad" and meta["units"]["time"] == "s"
    assert "demo_" in meta["layout"]
    assert [d["seed"] for d in meta["demos"]] == [0, 1, 2]
    assert meta["demos"][1]["outcome"] == dict(ds[1].outcome)
    for i, demo in enumerate(ds):
        np.testing.assert_array_equal(arrays[f"demo_{i:03d}/joints"], demo.joints)
        np.testing.assert_array_equal(arrays[f"demo_{i:03d}/objects"][1], demo.objects["trash"])
    assert len(arrays) == 2 + 6 * 3


def test_same_set_saved_twice_gives_identical_bytes(tmp_path: Path) -> None:
    # Members carry a fixed zip timestamp, so the bytes do not depend on the time of saving.
    a = save_demonstrations(tmp_path / "a.npz", make_set(seed=2))
    with zipfile.ZipFile(a) as zf:
        assert {info.date_time for info in zf.infolist()} == {(1980, 1, 1, 0, 0, 0)}
    b = save_demonstrations(tmp_path / "b.npz", make_set(seed=2))
    assert a.read_bytes() == b.read_bytes()
    c = save_demonstrations(tmp_path / "c.npz", make_set(seed=4))
    assert c.read_bytes() != a.read_bytes()


@pytest.mark.parametrize(("name", "written"), [("run1", "run1.npz"), ("run1.npz", "run1.npz"),
                                               ("a.v1", "a.v1.npz")])
def test_npz_suffix_is_appended_when_missing(tmp_path: Path, name: str, written: str) -> None:
    path = save_demonstrations(tmp_path / name, make_set(n_demos=1))
    assert path == tmp_path / written and path.is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == [written]
    assert load_demonstrations(tmp_path / name) == load_demonstrations(path)


def test_describe_is_one_line() -> None:
    ds = make_set(n_demos=3)
    text = describe(ds)
    lo, hi = min(d.duration for d in ds), max(d.duration for d in ds)
    assert "\n" not in text
    assert text == f"grasp-empty: 3 demonstrations, duration {lo:.2f}-{hi:.2f} s, 100 Hz, seed 0"


def test_the_teacher_record_is_read_from_the_task_params(tmp_path: Path) -> None:
    plain = make_set()
    assert plain.teacher == {} and plain.teacher_profile == "proficient"  # today's teacher records nothing
    record = {"profile": "worse", "attempts": 5, "discarded": [3]}
    profiled = dataclasses.replace(plain, task_params={**plain.task_params, "teacher": record})
    back = load_demonstrations(save_demonstrations(tmp_path / "d.npz", profiled))
    assert back.teacher == record and back.teacher_profile == "worse"


def test_set_behaves_like_a_sequence() -> None:
    ds = make_set(n_demos=4)
    assert len(ds) == 4 and list(ds) == list(ds.demos) and ds[-1] is ds.demos[3]


def test_arrays_are_copied_and_read_only() -> None:
    rng = np.random.default_rng(0)
    joints = rng.normal(size=(40, 5))
    demo = make_demo(rng)
    demo = Demonstration(demo.time, joints, demo.gripper, demo.tcp_pos, demo.tcp_quat, {}, {}, 0, {})
    joints[0, 0] = 99.0
    assert demo.joints[0, 0] != 99.0
    with pytest.raises(ValueError):
        demo.joints[0, 0] = 1.0


# ---------------------------------------------------------------- atomic writes
def test_failed_save_leaves_no_temp_file_and_keeps_old_file(tmp_path: Path,
                                                            monkeypatch: pytest.MonkeyPatch) -> None:
    path = save_demonstrations(tmp_path / "d.npz", make_set(seed=1))
    before = path.read_bytes()
    calls = {"n": 0}
    real = np.lib.format.write_array

    def failing(*args: Any, **kwargs: Any) -> None:
        calls["n"] += 1
        if calls["n"] == 4:
            raise RuntimeError("disk on fire")
        real(*args, **kwargs)

    monkeypatch.setattr(np.lib.format, "write_array", failing)
    with pytest.raises(RuntimeError, match="disk on fire"):
        save_demonstrations(path, make_set(seed=2))  # fails while writing the 4th array
    calls["n"] = 0
    with pytest.raises(RuntimeError, match="disk on fire"):
        save_demonstrations(tmp_path / "new.npz", make_set(seed=2))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.npz"]
    assert path.read_bytes() == before


def test_failed_save_without_old_file_leaves_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def failing(*args: Any, **kwargs: Any) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(np.lib.format, "write_array", failing)
    with pytest.raises(DemonstrationFileError, match="cannot write"):
        save_demonstrations(tmp_path / "d.npz", make_set())
    assert list(tmp_path.iterdir()) == []


def test_save_over_a_directory_fails_cleanly(tmp_path: Path) -> None:
    (tmp_path / "d.npz").mkdir()
    with pytest.raises(DemonstrationFileError, match="cannot write"):
        save_demonstrations(tmp_path / "d.npz", make_set())
    assert [p.name for p in tmp_path.iterdir()] == ["d.npz"]


def test_save_into_missing_directory(tmp_path: Path) -> None:
    with pytest.raises(DemonstrationFileError, match="does not exist"):
        save_demonstrations(tmp_path / "nope" / "d.npz", make_set())


def test_save_rejects_non_set(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="DemonstrationSet"):
        save_demonstrations(tmp_path / "d.npz", [make_set()[0]])  # type: ignore[arg-type]


# ---------------------------------------------------------------- malformed files
@pytest.mark.parametrize("fraction", [0.02, 0.3, 0.5, 0.9, 0.999])
def test_truncated_file(saved: Path, fraction: float) -> None:
    data = saved.read_bytes()
    saved.write_bytes(data[: int(len(data) * fraction)])
    assert_file_error(saved)


def test_empty_file(tmp_path: Path) -> None:
    (tmp_path / "d.npz").write_bytes(b"")
    assert_file_error(tmp_path / "d.npz", "not a readable .npz")


def test_text_file(tmp_path: Path) -> None:
    (tmp_path / "d.npz").write_text("time,joint1\n0.0,0.1\n")
    assert_file_error(tmp_path / "d.npz", "not a readable .npz")


def test_single_npy_file(tmp_path: Path) -> None:
    with open(tmp_path / "d.npz", "wb") as f:
        np.save(f, np.zeros(3))
    assert_file_error(tmp_path / "d.npz", "single .npy")


def test_missing_file_and_directory(tmp_path: Path) -> None:
    assert_file_error(tmp_path / "absent.npz", "no such file")
    assert_file_error(tmp_path, "is not a file")


def test_pickled_object_array(saved: Path) -> None:
    arrays = raw_arrays(saved)
    arrays["demo_000/time"] = np.array([0.0, "x", None], dtype=object)
    write_raw(saved, arrays)
    assert_file_error(saved, "demo_000/time")


@pytest.mark.parametrize(("value", "word"), [(np.nan, "nan"), (np.inf, "inf"), (-np.inf, "-inf")])
def test_non_finite_joint(saved: Path, value: float, word: str) -> None:
    arrays = raw_arrays(saved)
    joints = arrays["demo_001/joints"].copy()
    joints[7, 2] = value
    joints[9, 0] = value
    arrays["demo_001/joints"] = joints
    write_raw(saved, arrays)
    assert_file_error(saved, "demo 1", "'joints'", word, "(7, 2)", "expected finite")


def test_infinite_time(saved: Path) -> None:
    arrays = raw_arrays(saved)
    time = arrays["demo_002/time"].copy()
    time[-1] = np.inf
    arrays["demo_002/time"] = time
    write_raw(saved, arrays)
    assert_file_error(saved, "demo 2", "'time'", f"index {len(time) - 1}")


def test_time_not_increasing(saved: Path) -> None:
    arrays = raw_arrays(saved)
    time = arrays["demo_000/time"].copy()
    time[5] = time[4]
    arrays["demo_000/time"] = time
    write_raw(saved, arrays)
    assert_file_error(saved, "demo 0", "not strictly increasing", "time[5]")


def test_missing_array(saved: Path) -> None:
    arrays = raw_arrays(saved)
    del arrays["demo_001/gripper"]
    write_raw(saved, arrays)
    assert_file_error(saved, "lacks the arrays", "demo_001/gripper")


def test_extra_demo_array(saved: Path) -> None:
    arrays = raw_arrays(saved)
    arrays["demo_003/time"] = np.arange(3.0)
    write_raw(saved, arrays)
    assert_file_error(saved, "unexpected arrays", "demo_003/time")


@pytest.mark.parametrize(("field", "shape"), [("tcp_pos", (20, 2)), ("tcp_quat", (20, 3)),
                                              ("gripper", (20, 1)), ("joints", (20, 4)),
                                              ("objects", (3, 3))])
def test_wrong_shape(saved: Path, field: str, shape: tuple[int, ...]) -> None:
    arrays = raw_arrays(saved)
    n = arrays["demo_000/time"].shape[0]
    arrays[f"demo_000/{field}"] = np.zeros((n if field != "objects" else shape[0], *shape[1:]))
    write_raw(saved, arrays)
    assert_file_error(saved, "demo 0" if field != "joints" else "demos[0]", field, "expected")


def test_string_array(saved: Path) -> None:
    arrays = raw_arrays(saved)
    arrays["demo_000/gripper"] = np.array(["a", "b"])
    write_raw(saved, arrays)
    assert_file_error(saved, "demo 0", "'gripper'", "dtype")


def test_future_format_version(saved: Path) -> None:
    arrays = raw_arrays(saved)
    arrays["format_version"] = np.asarray(FORMAT_VERSION + 1)
    write_raw(saved, arrays)
    assert_file_error(saved, f"format version {FORMAT_VERSION + 1}", "newer", "reads versions (1,)")


def test_missing_format_version(saved: Path) -> None:
    arrays = raw_arrays(saved)
    del arrays["format_version"]
    write_raw(saved, arrays)
    assert_file_error(saved, "'format_version'", "missing")


def test_bad_metadata_json(saved: Path) -> None:
    arrays = raw_arrays(saved)
    arrays["metadata"] = np.asarray('{"task": "grasp-empty", ')
    write_raw(saved, arrays)
    assert_file_error(saved, "not valid JSON")


def test_metadata_not_a_string(saved: Path) -> None:
    arrays = raw_arrays(saved)
    arrays["metadata"] = np.zeros(3)
    write_raw(saved, arrays)
    assert_file_error(saved, "'metadata'", "0-d unicode")


def test_metadata_missing_field(saved: Path) -> None:
    arrays = raw_arrays(saved)
    meta = json.loads(str(arrays["metadata"]))
    del meta["rate_hz"]
    arrays["metadata"] = np.asarray(json.dumps(meta))
    write_raw(saved, arrays)
    assert_file_error(saved, "lacks the fields", "rate_hz")


@pytest.mark.parametrize(("changes", "fragment"), [
    ({"task": "juggling"}, "'task'"), ({"rate_hz": -100.0}, "'rate_hz'"), ({"n_demos": 2}, "n_demos = 2"),
    ({"n_demos": "3"}, "'n_demos'"), ({"joint_names": ["joint1"]}, "joint_names"),
    ({"object_names": ["cup"]}, "objects"), ({"object_names": ["cup", "cup"]}, "distinct"),
    ({"demos": [{"seed": 0}] * 3}, "demos[0]"), ({"seed": -1}, "'seed'"),
])
def test_invalid_metadata_values(saved: Path, changes: dict[str, Any], fragment: str) -> None:
    write_raw(saved, set_metadata(raw_arrays(saved), **changes))
    assert_file_error(saved, fragment)


def test_invalid_per_demo_outcome(saved: Path) -> None:
    arrays = raw_arrays(saved)
    meta = json.loads(str(arrays["metadata"]))
    meta["demos"][2]["outcome"] = {"lifted": "yes"}
    arrays["metadata"] = np.asarray(json.dumps(meta))
    write_raw(saved, arrays)
    assert_file_error(saved, "demo 2", "'outcome'", "lifted")


# ---------------------------------------------------------------- dataclass validation
def _demo_kwargs(seed: int = 0) -> dict[str, Any]:
    d = make_demo(np.random.default_rng(seed), n=30)
    return {f: getattr(d, f) for f in ("time", "joints", "gripper", "tcp_pos", "tcp_quat", "objects",
                                       "outcome", "seed", "perturbation")}


def _with_nan(a: np.ndarray, index: tuple[int, ...]) -> np.ndarray:
    b = a.copy()
    b[index] = np.nan
    return b


@pytest.mark.parametrize(("change", "fragment"), [
    (lambda k: {"time": _with_nan(k["time"], (3,))}, "'time'"),
    (lambda k: {"time": k["time"][::-1].copy()}, "strictly increasing"),
    (lambda k: {"time": k["time"][:1], "joints": k["joints"][:1]}, "at least 2"),
    (lambda k: {"joints": k["joints"][:-1]}, "'joints'"),
    (lambda k: {"joints": _with_nan(k["joints"], (4, 1))}, "(4, 1)"),
    (lambda k: {"gripper": k["gripper"][:, None]}, "'gripper'"),
    (lambda k: {"tcp_pos": k["tcp_pos"][:, :2]}, "'tcp_pos'"),
    (lambda k: {"tcp_quat": k["tcp_quat"][:, :3]}, "'tcp_quat'"),
    (lambda k: {"tcp_quat": 2 * k["tcp_quat"]}, "unit quaternion"),
    (lambda k: {"objects": {"cup": np.zeros(2)}}, "objects['cup']"),
    (lambda k: {"objects": {"": np.zeros(3)}}, "'objects'"),
    (lambda k: {"objects": [np.zeros(3)]}, "'objects'"),
    (lambda k: {"outcome": {"score": float("nan")}}, "'outcome'"),
    (lambda k: {"outcome": {"label": "ok"}}, "'outcome'"),
    (lambda k: {"perturbation": {"delay_s": True}}, "'perturbation'"),
    (lambda k: {"perturbation": {"delay_s": "0.1"}}, "'perturbation'"),
    (lambda k: {"seed": -1}, "'seed'"),
    (lambda k: {"seed": True}, "'seed'"),
    (lambda k: {"seed": 1.5}, "'seed'"),
    (lambda k: {"joints": [[0.0, 1.0], [2.0]]}, "'joints'"),
    (lambda k: {"gripper": np.full(30, "a")}, "dtype"),
])
def test_demonstration_rejects_bad_fields(change: Any, fragment: str) -> None:
    kwargs = _demo_kwargs()
    kwargs.update(change(kwargs))
    with pytest.raises(InputError) as info:
        Demonstration(**kwargs)
    assert fragment in str(info.value)


@pytest.mark.parametrize(("changes", "fragment"), [
    ({"task": "juggling"}, "figure-eight"), ({"rate_hz": 0.0}, "'rate_hz'"),
    ({"rate_hz": float("nan")}, "'rate_hz'"), ({"rate_hz": True}, "'rate_hz'"),
    ({"seed": -3}, "'seed'"), ({"joint_names": ("joint1",) * 5}, "'joint_names'"),
    ({"joint_names": "joint1"}, "'joint_names'"), ({"joint_names": tuple("abcd")}, "demos[0].joints"),
    ({"gripper_name": ""}, "'gripper_name'"), ({"task_params": {"f": object()}}, "'task_params'"),
    ({"task_params": {"x": float("inf")}}, "'task_params'"), ({"task_params": [1]}, "'task_params'"),
    ({"demos": ()}, "at least one"), ({"demos": ({"time": [0, 1]},)}, "demos[0]"),
    ({"demos": None}, "'demos'"),
])
def test_set_rejects_bad_fields(changes: dict[str, Any], fragment: str) -> None:
    ds = make_set(n_demos=2)
    kwargs = {f: getattr(ds, f) for f in ("task", "seed", "rate_hz", "joint_names", "gripper_name",
                                           "task_params", "demos")}
    kwargs.update(changes)
    with pytest.raises(InputError) as info:
        DemonstrationSet(**kwargs)
    assert fragment in str(info.value)


def test_set_rejects_demos_with_different_objects() -> None:
    rng = np.random.default_rng(1)
    demos = (make_demo(rng, n_objects=2), make_demo(rng, n_objects=1))
    with pytest.raises(InputError, match=r"demos\[1\]\.objects"):
        DemonstrationSet("grasp-empty", 0, 100.0, tuple(f"j{i}" for i in range(5)), "f", {}, demos)


# ---------------------------------------------------------------- property-based tests
@HYPO
@given(seed=st.integers(0, 2**32), n_demos=st.integers(1, 3), n_joints=st.integers(1, 6),
       n_objects=st.integers(0, 4), task=st.sampled_from(tasks.names()))
def test_random_valid_sets_round_trip(seed: int, n_demos: int, n_joints: int, n_objects: int,
                                      task: str) -> None:
    ds = make_set(seed, n_demos, n_joints, n_objects, task)
    with tempfile.TemporaryDirectory() as tmp:
        assert load_demonstrations(save_demonstrations(Path(tmp) / "d", ds)) == ds


_ARRAY_KEYS = ["format_version", "metadata"] + [f"demo_001/{f}" for f in demofile.ARRAY_FIELDS]
_dtypes = st.sampled_from([np.float64, np.float32, np.int64, np.bool_, np.dtype("<U3")])
_random_arrays = _dtypes.flatmap(lambda dt: hnp.arrays(dt, hnp.array_shapes(min_dims=0, max_dims=3, min_side=0,
                                                                            max_side=45)))


@HYPO
@given(key=st.sampled_from(_ARRAY_KEYS), value=_random_arrays, drop=st.booleans())
def test_loader_on_random_arrays_loads_or_raises_file_error(key: str, value: np.ndarray, drop: bool) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = save_demonstrations(Path(tmp) / "d.npz", make_set(n_demos=2))
        arrays = raw_arrays(path)
        if drop:
            del arrays[key]
        else:
            arrays[key] = value
        write_raw(path, arrays)
        try:
            result = load_demonstrations(path)
        except DemonstrationFileError as exc:
            assert str(exc).startswith(str(path))
        else:
            assert isinstance(result, DemonstrationSet) and not drop


_json = st.recursive(st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=5),
                     lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=5), inner,
                                                                                 max_size=4), max_leaves=10)
_META_KEYS = ["task", "seed", "rate_hz", "joint_names", "gripper_name", "task_params", "n_demos",
              "object_names", "demos"]


@HYPO
@given(key=st.sampled_from(_META_KEYS), value=_json)
def test_loader_on_random_metadata_loads_or_raises_file_error(key: str, value: Any) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = save_demonstrations(Path(tmp) / "d.npz", make_set(n_demos=2))
        write_raw(path, set_metadata(raw_arrays(path), **{key: value}))
        try:
            load_demonstrations(path)
        except DemonstrationFileError as exc:
            assert str(exc).startswith(str(path))


@HYPO
@given(cut=st.floats(0.0, 1.0), flips=st.lists(st.tuples(st.floats(0.0, 1.0), st.integers(1, 255)), max_size=3))
def test_loader_on_damaged_bytes_loads_or_raises_file_error(cut: float, flips: list[tuple[float, int]]) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = save_demonstrations(Path(tmp) / "d.npz", make_set(n_demos=1))
        data = bytearray(path.read_bytes())
        for where, mask in flips:
            data[min(int(where * len(data)), len(data) - 1)] ^= mask
        path.write_bytes(bytes(data[: max(int(cut * len(data)), 1)] if cut < 1.0 else data))
        try:
            load_demonstrations(path)
        except DemonstrationFileError as exc:
            assert str(exc).startswith(str(path))


def _planar_set(n_demos: int = 2) -> DemonstrationSet:
    """A 2-D data set (like LASA): joints (n, 2) [mm], no gripper, TCP or objects."""
    rng = np.random.default_rng(3)
    demos = tuple(Demonstration(time=np.arange(30) / 10.0, joints=rng.normal(size=(30, 2)), gripper=None,
                                tcp_pos=None, tcp_quat=None, objects={}, outcome={}, seed=0, perturbation={})
                  for _ in range(n_demos))
    return DemonstrationSet(task="lasa-handwriting", seed=0, rate_hz=10.0, joint_names=("x", "y"),
                            gripper_name=None, task_params={"shape": "test"}, demos=demos, joint_units="mm")


def test_planar_data_set_round_trip(tmp_path: Path) -> None:
    ds = _planar_set()
    path = save_demonstrations(tmp_path / "planar.npz", ds)
    assert sorted(raw_arrays(path)) == ["demo_000/joints", "demo_000/objects", "demo_000/time",
                                        "demo_001/joints", "demo_001/objects", "demo_001/time",
                                        "format_version", "metadata"]
    back = load_demonstrations(path)
    assert back == ds and back.joint_units == "mm" and back.absent_fields == ("gripper", "tcp_pos", "tcp_quat")


def test_robot_metadata_has_no_new_fields(tmp_path: Path) -> None:
    meta = json.loads(str(raw_arrays(save_demonstrations(tmp_path / "r.npz", make_set()))["metadata"]))
    assert "joint_units" not in meta and "absent_fields" not in meta  # robot files keep their bytes


def test_planar_set_inconsistencies_raise() -> None:
    ds = _planar_set()
    with pytest.raises(InputError, match="'gripper_name' is 'finger'"):
        DemonstrationSet(**{**_fields(ds), "gripper_name": "finger"})
    robot = make_set(n_demos=1).demos[0]
    with pytest.raises(InputError, match=r"demos\[1\] lacks \[\]"):
        DemonstrationSet(**{**_fields(ds), "joint_names": tuple(f"j{i}" for i in range(5)),
                            "demos": (Demonstration(**{**_fields(ds.demos[0]), "joints": np.zeros((30, 5))}), robot)})
    with pytest.raises(InputError, match="'joint_units'"):
        DemonstrationSet(**{**_fields(ds), "joint_units": ""})
    with pytest.raises(InputError, match="lasa-handwriting"):
        DemonstrationSet(**{**_fields(ds), "task": "handwriting"})


def _fields(obj: Any) -> dict[str, Any]:
    return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}


def test_absent_fields_in_a_file_are_checked(tmp_path: Path) -> None:
    path = save_demonstrations(tmp_path / "planar.npz", _planar_set())
    arrays = raw_arrays(path)
    meta = json.loads(str(arrays["metadata"]))
    meta["absent_fields"] = ["gripper", "elbow"]
    arrays["metadata"] = np.asarray(json.dumps(meta))
    with pytest.raises(DemonstrationFileError, match="'absent_fields'"):
        load_demonstrations(write_raw(tmp_path / "bad.npz", arrays))
