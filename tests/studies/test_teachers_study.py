"""The teacher tables' study (lfd_sim.studies.teachers): rows from the demonstrations files' own metadata."""

import json

import pytest

from lfd_sim.core.cli import run
from lfd_sim.studies.teachers import markdown, run_teachers


def test_a_scripted_and_a_profiled_teacher_are_counted_from_their_files(tmp_path):
    found = run_teachers("grasp-empty", {"proficient": 1, "worse": 1}, seeds=(2,), workers=1, log=lambda s: None)
    scripted, worse = found["rows"]
    assert scripted == {"profile": "proficient", "seed": 2, "kept": 1, "tries": 1, "succeeded": scripted["succeeded"],
                        "discarded": {}}
    assert worse["kept"] == 1 and worse["tries"] >= 1 and sum(worse["discarded"].values()) == worse["tries"] - 1
    assert "MuJoCo" in json.dumps(found["versions"]) or "mujoco" in found["versions"]
    assert "| proficient | 2 | 1 of 1 |" in markdown(found)


def test_the_table_names_why_demonstrations_were_discarded():
    found = {"task": "t", "rows": [{"profile": "worse", "seed": 0, "kept": 6, "tries": 7, "succeeded": 6,
                                     "discarded": {"unreachable": 1}}]}
    assert "| worse | 0 | 6 of 7 | 86% | unreachable 1 |" in markdown(found)


@pytest.mark.parametrize("args, says", [(["--task", "grasp-empty", "--demos", "0"], "--demos"),
                                        (["--task", "grasp-empty", "--out", "x.txt"], "--out")])
def test_the_command_refuses_bad_input(args, says, tmp_path, capsys):
    from lfd_sim.commands.teachers import main

    assert run(main, args + ([] if "--out" in args else ["--out", str(tmp_path / "t.json")])) == 1  # an lfd_sim error
    assert says in capsys.readouterr().err
