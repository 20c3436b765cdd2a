"""The novelty rule (lfd_sim.tasks.grasp_empty.scene.NOVELTY_DEMOS): trial placements new to a set's first
demonstrations, the same rule for an evaluation and for the data-efficiency study.

Demonstration sets here are stand-ins: real :class:`~lfd_sim.data.demofile.DemonstrationSet` objects
whose demonstrations hold only where the objects stood (two samples of joints), at placements drawn
from the task's regions as its teacher draws them. Conditions read nothing else of a set, so a set of
200 costs milliseconds instead of the teacher's 2 s a demonstration.
"""

from dataclasses import replace
from typing import Any, Callable

import numpy as np
import pytest

from lfd_sim import tasks
from lfd_sim.commands.evaluate import main as evaluate_main
from lfd_sim.core.errors import InputError
from lfd_sim.data.demofile import Demonstration, DemonstrationSet
from lfd_sim.studies.data_efficiency import COUNTS, Study, set_conditions
from lfd_sim.eval.harness import EvalConfig, plan
from lfd_sim.tasks.grasp_empty import scene as grasp_scene
from lfd_sim.tasks.peg_in_hole import scene as peg_scene
from lfd_sim.tasks.pick_place import scene as pick_place_scene
from lfd_sim.tasks.two_cups import scene as two_cups_scene
from lfd_sim.tasks.conditions import level
from lfd_sim.tasks.grasp_empty.scene import MAX_REDRAWS, NOVELTY, NOVELTY_DEMOS

# Before the rule had a bound, a task's placements were new to every demonstration of the set. Each
# task's draw and the objects that had to be new, as the scene modules drew them: the reference the
# rule must reproduce bit for bit for a set of up to NOVELTY_DEMOS.
DRAW: dict[str, tuple[Callable[[np.random.Generator], Any], tuple[str, ...]]] = {
    "grasp-empty": (grasp_scene.sample_placement, ("cup", "trash")),
    "pick-place": (lambda rng: pick_place_scene.sample_placement(rng, False), ("cup", "coaster")),
    "pick-place-wall": (lambda rng: pick_place_scene.sample_placement(rng, True), ("cup", "coaster")),
    "peg-in-hole": (peg_scene.sample_placement, ("peg", "block")),
    "two-cups": (two_cups_scene.sample_placement, ("cup_a", "cup_b", "trash")),
}
TABLETOP = tuple(sorted(DRAW))


def test_the_reference_covers_the_tasks_that_had_placements_before_the_bound():
    assert set(TABLETOP) <= {n for n in tasks.names() if not tasks.get(n).trial_demonstrations}


def placements_new_to_every(name: str, n: int, seed: int, demos: Any) -> list[dict[str, Any]]:
    """Trial placements new to every demonstration of ``demos``, drawn as the tasks drew them before the
    rule had a bound: trial i from child i of SeedSequence([seed, 1]), redrawn while an object lies within
    NOVELTY of where it stood in any demonstration."""
    draw, names = DRAW[name]
    task = tasks.get(name)
    out = []
    for child in np.random.SeedSequence([seed, 1]).spawn(n):
        rng = np.random.default_rng(child)
        for _ in range(MAX_REDRAWS):
            p = draw(rng)
            if all(np.linalg.norm(getattr(p, f"{k}_xy") - d.objects[k][:2]) >= NOVELTY for d in demos.demos for k in names):
                break
        else:
            raise AssertionError(f"{name}: no placement new to {len(demos.demos)} demonstrations")
        out.append(task.to_condition(p))
    return out


def stand_in_set(name: str, size: int, seed: int) -> DemonstrationSet:
    """``size`` demonstrations of ``name`` that hold only where the objects stood: placements drawn from
    the regions (the task's draw with no demonstration to avoid), as the teacher draws its own."""
    task = tasks.get(name)

    class NoDemos:
        demos = ()

    demos = tuple(Demonstration(time=np.array([0.0, 0.01]), joints=np.zeros((2, 5)), gripper=None, tcp_pos=None,
                                tcp_quat=None, objects=task.objects_for(c), outcome={}, seed=i, perturbation={})
                  for i, c in enumerate(task.conditions(size, 10_000 + seed, NoDemos())))
    return DemonstrationSet(task=name, seed=seed, rate_hz=100.0, joint_names=tuple(f"joint{j}" for j in range(1, 6)),
                            gripper_name=None, task_params={}, demos=demos)


def first(demos: DemonstrationSet, n: int) -> DemonstrationSet:
    return replace(demos, demos=demos.demos[:n])


@pytest.mark.parametrize("name", TABLETOP)
def test_a_set_of_up_to_novelty_demos_plays_the_placements_new_to_every_demonstration(name):
    task = tasks.get(name)
    for size in (1, 2, 4, NOVELTY_DEMOS):  # 4: evaluate's default --demos
        for seed in (0, 1, 7):
            demos = stand_in_set(name, size, seed)
            old = placements_new_to_every(name, 12, seed, demos)
            assert task.conditions(12, seed, demos) == old, (size, seed)
            hard = level("hard")  # a level's realised values drawn on top, as before
            assert task.conditions(12, seed, demos, hard) == task.varied(old, seed, hard), (size, seed)


@pytest.mark.parametrize("name", TABLETOP)
def test_a_large_set_draws_its_placements_new_to_its_first_novelty_demos(name):
    """``evaluate --demos 50`` and ``--demos 200``: sets that cover the regions (no placement is new to
    all of 30 demonstrations in some sets: docs/topics/conditions.md), whose first NOVELTY_DEMOS do not."""
    task = tasks.get(name)
    _, names = DRAW[name]
    for size in (NOVELTY_DEMOS + 1, 50, 200):
        demos = stand_in_set(name, size, seed=3)
        conditions = task.conditions(20, 3, demos)
        assert conditions == placements_new_to_every(name, 20, 3, first(demos, NOVELTY_DEMOS)), size
        for c in conditions:
            told = task.objects_for(c)
            for d in demos.demos[:NOVELTY_DEMOS]:
                assert all(np.linalg.norm(told[k][:2] - d.objects[k][:2]) >= NOVELTY for k in names)


@pytest.mark.parametrize("name", ("grasp-empty", "two-cups"))
def test_the_harness_plans_trials_for_a_set_of_50(name):
    config = EvalConfig(task=name, methods=("nearest-demo",), trials=5, seed=2, demos=50, workers=1)
    (seed,) = config.set_seeds()
    demos = stand_in_set(name, 50, seed=seed)
    specs, skipped = plan(config, [(None, demos)])
    assert not skipped and [s.trial for s in specs] == list(range(5))
    assert [s.condition for s in specs] == placements_new_to_every(name, 5, seed, first(demos, NOVELTY_DEMOS))


@pytest.mark.parametrize("name", TABLETOP)
def test_the_data_efficiency_study_plays_placements_new_to_its_smallest_count(name):
    task = tasks.get(name)
    largest = stand_in_set(name, max(COUNTS), seed=4)
    for lv in (level("nominal"), level("realistic")):
        # the default counts start at 1: the placements new to the set's first demonstration, as before
        study = Study(task=name, methods=("nearest-demo",), levels=(lv,), trials=5)
        old = placements_new_to_every(name, 5, 4, first(largest, 1))
        assert set_conditions(study, lv, largest, 4) == task.varied(old, 4, lv)
    nominal = level("nominal")
    # counts from 3: new to the 3 every count holds; from 30: to the first NOVELTY_DEMOS
    for counts, common in (((3, 10, 30), 3), ((30, 200), NOVELTY_DEMOS)):
        study = Study(task=name, methods=("nearest-demo",), counts=counts, levels=(nominal,), trials=5)
        old = placements_new_to_every(name, 5, 4, first(largest, common))
        assert set_conditions(study, nominal, first(largest, counts[-1]), 4) == task.varied(old, 4, nominal), counts


def test_two_cups_stops_with_the_rules_error_instead_of_drawing_forever(monkeypatch):
    monkeypatch.setattr(two_cups_scene, "NOVELTY", 10.0)  # [m] every draw is near a demonstrated placement
    demos = stand_in_set("two-cups", 2, seed=0)
    with pytest.raises(InputError, match=rf"of the 2 demonstrated ones in {MAX_REDRAWS} draws: they cover the "
                                         rf"regions \(the novelty rule .* first {NOVELTY_DEMOS} demonstrations"):
        tasks.get("two-cups").conditions(1, 0, demos)


def test_evaluate_help_states_the_rule(capsys):
    with pytest.raises(SystemExit):
        evaluate_main(["--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert f"at least 3 cm from where it stood in the set's first {NOVELTY_DEMOS} (the novelty rule)" in text
