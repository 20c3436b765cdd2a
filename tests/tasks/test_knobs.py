"""The knobs of a level as a typed table (lfd_sim.tasks.conditions.KNOB_TABLE): every task's claim of
the knobs that act on it (``Task.knobs``) checked against what its trials draw, and the table's
readers (the ``--set`` help, the conditions page) generated from it."""

import argparse
import json
import re
from pathlib import Path

import pytest

from lfd_sim import tasks
from lfd_sim.core.errors import InputError
from lfd_sim.tasks import conditions as cond

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "topics" / "conditions.md"


def _setting(knob):
    """--set arguments that turn ``knob`` on alone (a push needs its size and its duration)."""
    if knob in ("push_force_n", "push_duration_s"):
        return ["push_force_n=10", "push_duration_s=0.2"]
    if knob == "teacher":
        return ["teacher=worse"]
    value = 0.5 if knob == "gravcomp" else cond.PERTURBED.cup_shift_m if knob.endswith("_shift_m") else getattr(cond.HARD, knob)
    return [f"{knob}={value}"]


@pytest.mark.parametrize("name", tasks.names())
def test_a_task_names_exactly_the_knobs_that_change_its_trials(name):
    task = tasks.get(name)
    assert task.knobs <= set(cond.KNOB), sorted(task.knobs - set(cond.KNOB))
    placements = [task.nominal_condition()]
    nominal = task.varied(placements, 3, cond.NOMINAL)
    acting = set()
    for knob in cond.KNOB:
        lv = cond.level("nominal", _setting(knob))
        drawn = task.varied(placements, 3, lv) != nominal
        told = task.teacher_options(lv) != task.teacher_options(cond.NOMINAL)
        if drawn or told:
            acting.add(knob)
    assert acting == set(task.knobs)


def test_every_field_of_a_level_is_a_knob_of_the_table_and_the_ranges_are_its():
    fields = [f for f in cond.Level.__dataclass_fields__ if f != "name"]
    assert fields == [k.name for k in cond.KNOB_TABLE]
    assert all(cond.ALL_KNOBS[k.name] == (k.low, k.high) for k in cond.KNOB_TABLE if k.low is not None)
    assert list(cond.PERTURBATION_KNOBS) == [k.name for k in cond.KNOB_TABLE if k.perturbation]
    units = {k.unit for k in cond.KNOB_TABLE}
    assert units <= {"m", "deg", "N", "s", "relative", "fraction", "profile"}
    with pytest.raises(InputError, match="perception_sigma_m"):
        tasks.acting_on("perception_sigma")


def test_the_set_help_gives_every_knob_with_its_unit_and_range():
    from lfd_sim.commands.condition import add_condition_args

    parser = argparse.ArgumentParser()
    add_condition_args(parser)
    text = " ".join(parser.format_help().split())
    for k in cond.KNOB_TABLE:
        assert f"{k.name} [{k.unit}] {k.accepted()}".replace(" ", "") in text.replace(" ", ""), k.name


def test_the_conditions_page_carries_the_generated_tables():
    from lfd_sim.tasks.entries import entry_markdown

    text = PAGE.read_text(encoding="utf-8")
    for name, table in (("knobs", cond.knob_markdown(tasks.acting_on)), ("entries", entry_markdown())):
        m = re.search(rf"<!-- {name} -->\n(.*?)<!-- /{name} -->", text, re.S)
        assert m, f"{PAGE}: no <!-- {name} --> block"
        assert m.group(1) == table, f"the {name} table is stale: regenerate it with `lfd-sim conditions --write`"


def test_the_readable_list_says_every_pinned_condition_as_before():
    """112 conditions of every task at every level (tests/data/described_conditions.json, said by the
    suffix rules the typed entries replaced): each said word for word as then."""
    import json

    pinned = json.loads((ROOT / "tests" / "data" / "described_conditions.json").read_text())
    assert len(pinned) == 112
    for label, case in pinned.items():
        assert tasks.get(label.split()[0]).describe_condition(case["condition"]) == case["described"], label


def test_every_key_a_task_draws_is_a_typed_entry():
    from lfd_sim.tasks.entries import entry

    pinned = json.loads((ROOT / "tests" / "data" / "described_conditions.json").read_text())
    keys = {k for case in pinned.values() for k in case["condition"]}
    assert keys, "no keys"
    assert sorted(k for k in keys if entry(k) is None) == []


def test_lfd_sim_conditions_lists_the_knobs_of_a_task(capsys):
    from lfd_sim.commands.conditions import main

    assert main(["--task", "lasa-writing"]) == 0
    out = capsys.readouterr().out
    assert "gravcomp" in out and "push_force_n" in out and "every task" in out
    assert "perception_sigma_m" not in out and "teacher" not in out.split("\n", 1)[1]


def test_a_knob_set_for_a_task_it_does_not_act_on_gets_a_note(capsys):
    from lfd_sim.commands.condition import note_idle_knobs

    assert note_idle_knobs("grasp-empty", ["perception_sigma_m=0.004", "gravcomp=0.5"]) == []
    notes = note_idle_knobs("figure-eight", ["perception_sigma_m=0.004", "bin_shift_m=0.01"])
    assert len(notes) == 2 and "acts on grasp-empty, peg-in-hole" in notes[0] and notes[1].endswith("(it acts on grasp-empty; lfd-sim conditions)")
    assert capsys.readouterr().err.count("note: --set") == 2
