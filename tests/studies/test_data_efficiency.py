"""The data-efficiency study (lfd_sim.studies.data_efficiency, experiments/data_efficiency.py)."""

import json
import shutil
from dataclasses import replace

import numpy as np
import pytest

from lfd_sim.core.errors import InputError
from lfd_sim.data.demofile import load_demonstrations, save_demonstrations
from lfd_sim.studies.data_efficiency import Study, cannot_learn, markdown, plot, run_study
from lfd_sim.tasks.conditions import level
from lfd_sim.tasks.grasp_empty.scene import MAX_REDRAWS, novel_draw

@pytest.fixture(scope="module")
def study_run(tmp_path_factory):
    """nearest-demo and full on the first 1 and 2 of one set's demonstrations, 1 placement (3 trials played)."""
    out = tmp_path_factory.mktemp("de")
    study = Study(task="grasp-empty", methods=("full", "nearest-demo"), counts=(1, 2), levels=(level("nominal"),),
                  demo_sets=1, trials=1, seed=3)
    return study, out, run_study(study, out, workers=1, log=lambda s: None)


@pytest.mark.slow
def test_the_sets_are_nested_and_every_count_plays_the_same_placements(study_run):
    study, out, found = study_run
    one = load_demonstrations(out / "nominal" / "set00_n001.npz")
    two = load_demonstrations(out / "nominal" / "set00_n002.npz")
    assert len(one.demos) == 1 and np.array_equal(one.demos[0].joints, two.demos[0].joints)
    assert one.task_params["subset_of"] == {"file": "set00_n002.npz", "first": 1, "of": 2}
    recs = {n: [json.loads(line) for line in (out / "nominal" / f"n00{n}" / "trials.jsonl").read_text().splitlines()]
            for n in (1, 2)}
    places = {n: sorted(tuple(r["cup_xy"]) for r in rs if r["method"] == "nearest-demo") for n, rs in recs.items()}
    assert places[1] == places[2] and len(places[1]) == 1
    assert all(r["n_demos"] == n and r["learn_s"] >= 0 for n, rs in recs.items() for r in rs)


@pytest.mark.slow
def test_a_method_that_cannot_learn_from_one_says_so_and_the_table_does_not_call_it_zero(study_run):
    study, out, found = study_run
    full_one = found["results"]["nominal"]["1"]["full"]
    assert cannot_learn(full_one) and "at least 2" in full_one["learn_error"]
    text = markdown(found)
    assert "| full | cannot learn |" in text and "cannot learn: full:" in text
    assert "cmh_p" in found["results"]["nominal"]["2"]["nearest-demo"]
    assert plot(found, out / "de.png").stat().st_size > 0


@pytest.mark.slow
def test_a_rerun_resumes_and_plays_nothing_new(study_run):
    study, out, found = study_run
    lines = []
    again = run_study(study, out, workers=1, log=lines.append)
    assert any("resuming" in line for line in lines)
    assert again["results"] == found["results"]


@pytest.mark.slow
def test_a_subset_that_is_not_the_first_n_of_the_largest_is_written_again_and_its_trials_played_again(
        study_run, tmp_path):
    # an earlier study's files in the folder (here: a subset file naming another largest set) must not
    # be taken for this study's first n, nor its trials on file resumed
    study, out, found = study_run
    copy = tmp_path / "de"
    shutil.copytree(out, copy)
    sub = copy / "nominal" / "set00_n001.npz"
    old = load_demonstrations(sub)
    save_demonstrations(sub, replace(old, task_params={**old.task_params, "subset_of": {"file": "other.npz"}}))
    lines = []
    again = run_study(study, copy, workers=1, log=lines.append)
    assert any("n=1: the demonstrations of set(s) [0] changed" in line for line in lines)
    assert load_demonstrations(sub).task_params["subset_of"] == {"file": "set00_n002.npz", "first": 1, "of": 2}

    def outcomes(results):
        return {n: {m: (r["n"], r["successes"]) for m, r in by.items()} for n, by in results["nominal"].items()}
    assert outcomes(again["results"]) == outcomes(found["results"])  # played again (timings differ), same outcome


@pytest.mark.slow
def test_a_set_added_to_a_study_leaves_the_other_sets_trials_on_file(study_run, tmp_path):
    study, out, found = study_run
    copy = tmp_path / "de"
    shutil.copytree(out, copy)
    before = (copy / "nominal" / "n002" / "trials.jsonl").read_text().splitlines()
    lines = []
    again = run_study(replace(study, demo_sets=2), copy, workers=1, log=lines.append)
    assert not any("changed" in line for line in lines) and any("resuming" in line for line in lines)
    after = (copy / "nominal" / "n002" / "trials.jsonl").read_text().splitlines()
    assert after[:len(before)] == before  # set 0's records kept as they were, set 1's appended
    assert {json.loads(line)["set"] for line in after[len(before):]} == {1}
    assert again["results"]["nominal"]["2"]["nearest-demo"]["n"] == 2
    # the smaller study again in the same folder: set 1's trials stay on file, out of its summary
    smaller = run_study(study, copy, workers=1, log=lambda s: None)
    assert smaller["results"] == found["results"]
    assert (copy / "nominal" / "n002" / "trials.jsonl").read_text().splitlines() == after


@pytest.mark.parametrize("kw, match", [
    ({"task": "figure-eight"}, "record their own"),
    ({"counts": (3, 2)}, "increasing"),
    ({"counts": (0, 2)}, "increasing"),
    ({"methods": ("no-such-method",)}, "no-such-method"),
    ({"demo_sets": 0}, "demo_sets"),
])
def test_a_bad_study_is_refused_naming_the_field(kw, match):
    with pytest.raises(InputError, match=match):
        Study(**{"levels": (level("nominal"),), **kw})


def test_new_placements_stop_with_an_error_when_the_demonstrations_cover_the_regions():
    calls = []
    with pytest.raises(InputError, match="cover the regions"):
        novel_draw(lambda: calls.append(1), lambda p: False, used=200)
    assert len(calls) == MAX_REDRAWS
    assert novel_draw(iter(range(5)).__next__, lambda p: p == 3, used=1) == 3
