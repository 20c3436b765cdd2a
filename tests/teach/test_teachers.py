"""The suite's teachers at every level: the nominal level's proficient teacher keeps every demonstration
and records each one's outcome; a profiled teacher (realistic's okay, hard's worse) keeps its failed
demonstrations out and counts them (``task_params["teacher"]``: ``attempts``, ``discarded``). The task
suite asks each new task's teacher to succeed in at least 90% of its tries at every level.

Measured in the tasks' pages over 4-54 tries a task and profile (91-100%; two-cups at hard 22 of 23).
Here, deterministic (same seed, same tries) and small, since at least 90% of n tries means none failed
for n < 10: at nominal the registry tests' own proficient set (``recorded(task, 2, 2)``, no new
recording), at realistic and hard the first 2 demonstrations at seed 0 (1 for two-cups: its
demonstrations are 41 s). Measured before the test was written, on 4 demonstrations at seed 0: the
okay and worse teachers kept 4 of 4 tries on every task but two-cups at hard (4 of 5; 2 of 2 on its
first 2, and its first 1 is this test's)."""

import pytest

from lfd_sim import tasks
from lfd_sim.data.demofile import load_demonstrations
from lfd_sim.tasks.conditions import level

NEW_TASKS = ("pick-place", "pick-place-wall", "peg-in-hole", "two-cups")


@pytest.mark.slow
@pytest.mark.parametrize("level_name", ["nominal", "realistic", "hard"])
@pytest.mark.parametrize("name", NEW_TASKS)
def test_each_new_tasks_teacher_succeeds_in_at_least_90_percent_of_its_tries(name, level_name, recorded):
    task = tasks.get(name)
    if level_name == "nominal":  # the registry tests' proficient set: every demonstration kept, with its outcome
        demos = load_demonstrations(recorded(name, 2, 2))
        ok = sum(bool(d.outcome.get("success")) for d in demos.demos)
        assert ok / len(demos.demos) >= 0.9, f"{name}, proficient: {ok} of {len(demos.demos)} demonstrations succeeded"
        return
    n = 1 if name == "two-cups" else 2
    demos = task.demonstrations(n, seed=0, workers=1, **task.teacher_options(level(level_name)))
    teacher = demos.task_params["teacher"]
    assert len(demos.demos) == n and teacher["profile"] == level(level_name).teacher
    assert n / teacher["attempts"] >= 0.9, (f"{name}, {teacher['profile']}: kept {n} of {teacher['attempts']} "
                                            f"tries (discarded {teacher['discarded']})")
