"""Methods as plug-ins: the registry, import paths, entry points, and malformed plans as failures."""

from importlib.metadata import EntryPoint

import numpy as np
import pytest

import lfd_sim
from lfd_sim import methods, tasks
from lfd_sim.core.errors import InputError, PlanError
from lfd_sim.eval.harness import EvalConfig, evaluate, plan
from lfd_sim.sim.plan import check_plan

pytestmark = pytest.mark.filterwarnings("ignore:only 2 demonstrations")
LOWER, UPPER = np.full(5, -1.0), np.full(5, 1.0)


def _plan(**kw):
    t = np.linspace(0, 1, 4)
    return lfd_sim.Plan(**{"time": t, "joints": np.zeros((4, 5)), "gripper": np.full(4, 0.02), **kw})


def test_builtins_are_listed_and_unknown_names_list_the_choices():
    assert set(methods.BUILTIN) <= set(methods.names())
    assert "full" in methods.names() and "replay-ceiling" in methods.names()
    with pytest.raises(InputError, match=r"expected one of .*nearest-demo.* or an import path"):
        methods.get("best")


@pytest.mark.parametrize("name, message", [
    ("no_such_module_xyz:learn", "cannot import module 'no_such_module_xyz'"),
    ("os:no_such_function", "has no attribute 'no_such_function'"),
    ("os:sep", "expected a learn function"),
    (":learn", "not an import path"),
])
def test_import_paths_that_do_not_resolve_say_why(name, message):
    with pytest.raises(InputError, match=message):
        methods.get(name)


def test_a_module_outside_the_current_folder_is_found_through_method_path(tmp_path, monkeypatch):
    """The import path of an outside method no longer depends silently on the working folder: the error
    says where lfd_sim looked and how to point it elsewhere; --method-path (the environment variable
    the worker processes inherit) finds it."""
    (tmp_path / "lfd_sim_test_outside_method.py").write_text("def learn(demos, **kw):\n    return None\n")
    monkeypatch.delenv(methods.METHOD_PATH_ENV, raising=False)
    monkeypatch.setattr("sys.path", list(__import__("sys").path))
    with pytest.raises(InputError, match=r"looked in the installed packages and in .*--method-path DIR"):
        methods.get("lfd_sim_test_outside_method:learn")
    methods.add_method_path([str(tmp_path)])
    assert methods.get("lfd_sim_test_outside_method:learn").available() is None
    with pytest.raises(InputError, match="not a folder"):
        methods.add_method_path([str(tmp_path / "absent")])


def test_an_import_path_is_a_method():
    m = methods.get("plugin_methods:learn_mean")
    assert m.name == "plugin_methods:learn_mean" and m.conditions == "new" and m.available() is None


def test_a_method_at_its_demonstrations_is_its_positive_control_with_one_trial_per_demonstration(demos_file):
    m = methods.get("plugin_methods:learn_mean@demonstrated")
    assert m.conditions == "demonstrated" and m.learn == "plugin_methods:learn_mean"
    assert methods.get("nearest-demo@demonstrated").learn == methods.get("replay-ceiling").learn
    for bad in ("full@new", "@demonstrated", "full@"):
        with pytest.raises(InputError, match="expected '<method>@demonstrated'"):
            methods.get(bad)
    demos = lfd_sim.load_demonstrations(demos_file)
    config = EvalConfig(methods=("full", "nearest-demo@demonstrated"), trials=3, seed=3, demos=demos_file, workers=1)
    specs, skipped = plan(config, [(demos_file, demos)])
    assert not skipped and [s.method for s in specs].count("full") == 3
    control = [s for s in specs if s.method == "nearest-demo@demonstrated"]
    assert len(control) == len(demos)  # one trial per demonstration, whatever --trials says
    assert [s.condition for s in control] == tasks.get(demos.task).demonstrated_conditions(demos)


def test_an_entry_point_is_a_method(monkeypatch):
    ep = EntryPoint(name="mine", value="plugin_methods:learn_mean", group=methods.ENTRY_POINT_GROUP)
    monkeypatch.setattr(methods, "_entry_points", lambda: {"mine": ep})
    assert "mine" in methods.names()
    assert methods.get("mine").learn_function().__name__ == "learn_mean"


@pytest.mark.parametrize("plan, message", [
    ("not a plan", "expected an lfd_sim.Plan"),
    (_plan(time=np.array([0.0, 1.0, 1.0, 2.0])), "not strictly increasing at index 2"),
    (_plan(joints=np.zeros((4, 4))), r"plan joints: shape \(4, 4\); expected \(4, 5\)"),
    (_plan(gripper=np.array([0.0, np.inf, 0.0, 0.0])), "non-finite value inf at index"),
    (_plan(joints=np.full((4, 5), 1.5)), r"theta1 = 1.5000 rad at step 0 is outside its limits"),
    (_plan(time=np.zeros(1), joints=np.zeros((1, 5)), gripper=np.zeros(1)), "T >= 2"),
    (_plan(info=[1]), "plan info"),
])
def test_malformed_plans_are_named(plan, message):
    with pytest.raises(PlanError, match=message):
        check_plan(plan, LOWER, UPPER)


def test_a_plan_within_the_limits_passes():
    plan = _plan()
    assert check_plan(plan, LOWER, UPPER) is plan


@pytest.fixture(scope="module")
def demos_file(tmp_path_factory):
    from lfd_sim.data.demofile import save_demonstrations

    demos = tasks.get("grasp-empty").demonstrations(2, seed=5)
    return str(save_demonstrations(tmp_path_factory.mktemp("demos") / "demos2.npz", demos))


BROKEN = {
    "plugin_methods:learn_wrong_shape": ("invalid plan", "plan joints: shape"),
    "plugin_methods:learn_nan": ("invalid plan", "non-finite value nan at index (3, 2)"),
    "plugin_methods:learn_outside_limits": ("invalid plan", "theta1 = 10.0000 rad at step 5 is outside its limits"),
    "plugin_methods:learn_not_a_plan": ("invalid plan", "returned a tuple"),
    "plugin_methods:learn_raises": ("policy error", "RuntimeError: this policy is broken"),
    "plugin_methods:learn_fails": ("learn error", "ValueError: cannot learn from these"),
}


def test_a_broken_method_fails_its_trials_with_the_reason_and_the_others_run(demos_file, tmp_path):
    names = ("plugin_methods:learn_with_seed", *BROKEN)
    config = EvalConfig(methods=names, trials=2, seed=3, demos=demos_file, workers=1)
    result = evaluate(config, tmp_path, plots=False, log=lambda s: None)
    by = {(r["method"], r["trial"]): r for r in result.records}
    assert len(by) == 2 * len(names)  # every trial ran
    for name, (failure, detail) in BROKEN.items():
        for i in range(2):
            r = by[(name, i)]
            assert not r["success"] and r["failure"] == failure and detail in r["detail"], r
    assert by[("plugin_methods:learn_with_seed", 0)]["seed"] == 3  # the harness's seed reached learn
    assert set(result.summary["methods"]) == set(names)


@pytest.mark.slow
@pytest.mark.parametrize("task", ["grasp-empty", "figure-eight"])
def test_the_evaluate_script_runs_an_outside_method_next_to_full(task, tmp_path):
    """The issue's done criterion, as a user types it: module:function beside full, the same statistics."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    cmd = [sys.executable, "experiments/evaluate.py", "--task", task, "--methods", "full", "examples.frame_switching:learn",
           "--trials", "1", "--demos", "2", "--workers", "1", "--no-plots", "--out", str(tmp_path)]
    proc = subprocess.run(cmd, cwd=root, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    outside = summary["methods"]["examples.frame_switching:learn"]
    assert outside["n"] == 1 and set(outside) == set(summary["methods"]["full"])  # the same statistics
    assert "examples.frame_switching:learn" in summary["vs_full"]


@pytest.mark.slow
def test_the_dmp_example_written_with_the_toolkit_grasps_and_empties():
    """examples/dmp.py uses only the public contract and toolkit; measured at seed 0, nominal: 4 of 4
    new placements. Asserted on 2 of them (from 2 demonstrations here, a harder case): at least 1."""
    pytest.importorskip("movement_primitives.dmp")
    from examples.dmp import learn as learn_dmp
    from lfd_sim import tasks
    from lfd_sim.eval.trials import play_trial

    task = tasks.get("grasp-empty")
    demos = task.demonstrations(2, seed=0)
    policy = learn_dmp(demos)
    records = [play_trial(task, policy, c, demos) for c in task.conditions(2, 0, demos)]
    assert all("dmp_max_ik_error_m" in r for r in records)  # the plan's info reached the record
    assert sum(r["success"] for r in records) >= 1, [(r["failure"], r["detail"]) for r in records]


@pytest.mark.parametrize("kw, note", [
    ({}, None),
    ({"unreachable": "cup target missed by 12 mm along x at step 37"}, "unreachable: cup target missed by 12 mm along x at step 37"),
    ({"clipped": 12}, "12 reproduction steps clipped at a joint limit"),
    ({"unreachable": "far", "clipped": 1}, "unreachable: far; 1 reproduction step clipped at a joint limit"),
    ({"clipped": 14, "clipped_at": {"theta3 upper": 12, "theta5 lower": 2}},
     "14 reproduction steps clipped at a joint limit (theta3 upper 12, theta5 lower 2)"),
])
def test_what_a_plan_says_of_itself_becomes_its_method_note(kw, note):
    from lfd_sim.sim.plan import method_note, plan_fields

    plan = _plan(info={"source": "x"}, **kw)
    assert method_note(plan) == note
    assert plan_fields(plan) == {"source": "x", **({"method_note": note} if note else {})}


def test_a_reproduction_says_which_joint_limit_it_was_clipped_at(demos_file):
    """Algorithm 3.2 counts its clipped steps per joint and limit: a joint policy driven past theta3's
    upper limit is clipped there, and the plan's note names it."""
    from lfd_sim.methods.reproduce import reproduce
    from lfd_sim.sim.plan import method_note

    task = tasks.get("grasp-empty")
    kin = task.kinematics()
    policy = methods.get("full").fit(lfd_sim.load_demonstrations(demos_file))
    lower, upper = kin.lower.copy(), kin.upper.copy()
    mid = policy.policy.joint_mean[:, 2]
    upper[2] = float(np.median(mid))  # half the steps of theta3's mean now lie above its upper limit
    rep = reproduce(policy.policy, {}, kin.fk, kin.jacobian, lower, upper, mode="joint")
    assert rep.clipped > 0 and set(rep.clipped_at) == {"theta3 upper"} and rep.clipped_at["theta3 upper"] == rep.clipped
    from lfd_sim.sim.plan import Plan

    note = method_note(Plan(rep.time, rep.joints, rep.gripper, clipped=rep.clipped, clipped_at=rep.clipped_at))
    assert note.endswith(f"(theta3 upper {rep.clipped})")
