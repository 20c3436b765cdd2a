"""Every registered task, as dm_control's suite test runs over every domain: two demonstrations,
learn, one trial through the harness; deterministic, finite, with the task's record fields."""

import math

import numpy as np
import pytest

from lfd_sim import methods, tasks
from lfd_sim.core.errors import InputError
from lfd_sim.data.demofile import load_demonstrations
from lfd_sim.eval.harness import EvalConfig, evaluate
from lfd_sim.tasks.base import Task

pytestmark = [pytest.mark.slow, pytest.mark.filterwarnings("ignore:only 2 demonstrations")]
COMMON = {"method", "set", "trial", "task", "seed", "success", "failure", "detail", "wall_time_s"}


def test_the_registry_lists_and_gets_every_task():
    assert tasks.names() == tuple(sorted(tasks.REGISTRY)) and tasks.DEFAULT in tasks.names()
    for name in tasks.names():
        task = tasks.get(name)
        assert isinstance(task, Task) and task.name == name and tasks.get(task) is task
    with pytest.raises(InputError, match=r"task 'juggling': expected one of \['figure-eight', 'grasp-empty', "):
        tasks.get("juggling")


@pytest.mark.parametrize("name", tasks.names())
def test_a_task_learns_and_runs_a_trial_deterministically(name, tmp_path, recorded):
    task = tasks.get(name)
    for m in task.default_methods:
        methods.get(m)  # every default method resolves
    demos_file = None if task.trial_demonstrations else recorded(name, 2, 2)  # the harness records it alike
    runs = []
    for out in ("a", "b"):
        config = EvalConfig(task=name, methods=("full",), trials=1, seed=2, demos=str(demos_file) if demos_file else 2,
                            workers=1)
        runs.append(evaluate(config, tmp_path / out, plots=False, log=lambda s: None).records)
    (first,), (second,) = runs
    keys = set(first) - {"method_note"}  # present when the method said something of its plan (plan_fields)
    assert keys == COMMON | set(task.record_fields), sorted(keys ^ (COMMON | set(task.record_fields)))
    first.pop("wall_time_s"), second.pop("wall_time_s")
    assert first == second  # the same seed, the same record, bit for bit
    assert first["task"] == name and first["failure"] != "diverged", first
    for key in task.record_fields:
        if isinstance(first[key], str) or first[key] is None:
            continue
        values = np.ravel(first[key])
        assert all(isinstance(v, (bool, np.bool_)) or math.isfinite(float(v)) for v in values), (key, first[key])
    demos = None if task.trial_demonstrations else load_demonstrations(demos_file)
    condition = task.conditions(1, 2, 2 if task.trial_demonstrations else demos)[0]
    assert sorted(task.objects_for(condition)) == sorted(task.objects)
    assert task.conditions(2, 2, 2 if task.trial_demonstrations else demos) != task.conditions(2, 3, 2 if
                                                                                               task.trial_demonstrations else demos)


@pytest.mark.parametrize("name", tasks.names())
def test_a_played_plan_keeps_the_scorers_verdict_and_the_methods_note_beside_it(name, recorded, format_demo):
    """A plan that says it misses a target and was clipped is played and scored like any other: the
    record's failure and detail are the scorer's (what the physics did), the method's account is
    ``method_note`` beside them, never in their place."""
    from lfd_sim import Plan

    task = tasks.get(name)
    demos = None if task.trial_demonstrations else load_demonstrations(recorded(name, 2, 2))
    condition = task.conditions(1, 2, 2 if task.trial_demonstrations else demos)[0]
    demos = task.trial_demos(condition) if task.trial_demonstrations else demos
    # the first demonstration (two-cups': its first 20 s), replayed as it was recorded: at a new placement
    # the grasp fails
    d = demos.demos[0] if task.trial_demonstrations else format_demo(name).demos[0]
    plain = task.play(Plan(d.time, d.joints, d.gripper), condition, demos).record
    noted = task.play(Plan(d.time, d.joints, d.gripper, unreachable="cup target missed by 12 mm along x at step 37",
                           clipped=3), condition, demos).record
    assert noted.pop("method_note") == ("unreachable: cup target missed by 12 mm along x at step 37; "
                                        "3 reproduction steps clipped at a joint limit")
    assert "method_note" not in plain and noted == plain, (plain, noted)
    assert plain["failure"] not in ("unreachable", "joint limit")
    if name == "grasp-empty":
        assert not plain["success"] and plain["failure"] is not None  # a failed trial keeps its physical failure


def test_a_missed_grasp_says_how_close_the_tcp_came_and_which_pads_touched():
    """The monitor's account of a missed grasp, from samples: the tcp's closest approach to the cup's
    axis before the cup was first held, and the pads that touched it; a collision names the body."""
    from lfd_sim.tasks.grasp_empty.score import GraspMonitor

    task = tasks.get("grasp-empty")
    model = task.model()
    monitor = GraspMonitor(model)
    cup, eye = np.array([0.5, 0.1, 0.0]), np.eye(3).ravel()
    for i, (x, pads) in enumerate([(0.10, (False, False)), (0.03, (True, False)), (0.05, (False, False))]):
        monitor.observe(0.1 * i, 0.004, 0.0, cup, eye, cup + np.array([x, 0.0, 0.06]), all(pads), pads)
    text = monitor.missed()
    assert text.startswith("only the left pad touched the cup") and "within 30 mm of the cup's axis" in text
    assert "t = 0.10 s, 6.0 cm above its base" in text
    table = int(np.flatnonzero(model.geom_bodyid == model.body("link3").id)[0])
    assert monitor._body_name(table) == "link3"
