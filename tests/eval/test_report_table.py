"""summary.json, summary.md and report.html from the same trial records: statistics that say when the
sets cannot tell (never a p of 0 or an interval of zero width) and one table, cell for cell."""

import html
import re

from lfd_sim.eval.harness import EvalConfig
from lfd_sim.eval.html_report import _summary_table, choose, rerun_all
from lfd_sim.eval.report import markdown, summarize
from lfd_sim.tasks.conditions import LEVELS


def _records(method: str, per_set: list[int], trials: int = 5) -> list[dict]:
    return [{"method": method, "set": k, "trial": i, "seed": k, "success": i < s,
             "failure": None if i < s else ("missed grasp" if i % 2 else "dropped"), "wall_time_s": 2.0}
            for k, s in enumerate(per_set) for i in range(trials)]


def _summary(per_set_full, per_set_other, sets):
    config = EvalConfig(task="grasp-empty", methods=("full", "nearest-demo"), trials=5, seed=0, demos=3, demo_sets=sets)
    records = _records("full", per_set_full) + _records("nearest-demo", per_set_other)
    return config, records, summarize(config, records, {})


def _md_cells(text: str) -> list[list[str]]:
    rows = [line for line in text.splitlines() if line.startswith("| ") and not line.startswith("|---")]
    return [[c.strip() for c in line.strip("|").split(" | ")] for line in rows]


def _html_cells(text: str) -> list[list[str]]:
    return [[html.unescape(c) for c in re.findall(r"<t[hd]>(.*?)</t[hd]>", row)]
            for row in re.findall(r"<tr>(.*?)</tr>", text)]


def test_two_sets_that_agree_exactly_give_no_p_of_0_and_no_interval_of_zero_width():
    """The newcomer's case: 8/10 against 4/10 on two sets of 5 that agree exactly (+40 pp in each)."""
    _, _, s = _summary([4, 4], [2, 2], sets=2)
    cmp = s["vs_full"]["nearest-demo"]
    assert cmp["per_set_difference"] == [-0.4, -0.4]
    assert cmp["t_p_over_sets"] is None and cmp["difference95_over_sets"] is None
    assert "no between-set variance" in cmp["t_over_sets_why"]
    for m in s["methods"].values():  # two sets: no interval over sets (it would span about 0-100%)
        assert m["interval95"] is None and "needs 3" in m["interval95_why"]
    md = markdown(s)
    assert "p = 0" not in md and "| 0 |" not in md and "[-40, -40]" not in md
    assert "no between-set variance" in md and "too few for an interval over sets" in md


def test_with_three_sets_that_differ_the_tests_and_intervals_are_given():
    _, _, s = _summary([5, 4, 3], [2, 3, 0], sets=3)
    cmp = s["vs_full"]["nearest-demo"]
    assert 0 < cmp["t_p_over_sets"] < 1 and cmp["difference95_over_sets"][0] < cmp["difference95_over_sets"][1]
    for m in s["methods"].values():
        lo, hi = m["interval95"]
        assert lo < m["rate"] < hi


def test_summary_md_and_report_html_agree_cell_for_cell():
    for full, other, sets in (([4, 4], [2, 2], 2), ([5, 4, 3], [2, 3, 0], 3), ([4], [2], 1)):
        _, _, s = _summary(full, other, sets)
        md, page = markdown(s), _summary_table(s)
        assert _md_cells(md) == _html_cells(page), (sets, md, page)
        notes_md = re.findall(r"^\[(\d+)\] (.*)$", md, flags=re.M)
        notes_html = [(n, html.unescape(t)) for n, t in re.findall(r"<p class=note>\[(\d+)\] (.*?)</p>", page)]
        assert notes_md == notes_html


def test_failure_videos_are_one_per_method_and_reason_and_capped():
    records = _records("full", [3, 3]) + _records("nearest-demo", [0, 1]) + _records("gmr", [0, 0])
    picked = choose(records, n_successes=1, max_failures=5)
    failures = [(r["method"], r["failure"]) for r in picked if not r["success"]]
    assert len(failures) == 5 and len(set(failures)) == 5
    assert {m for m, _ in failures[:3]} == {"full", "nearest-demo", "gmr"}  # every method filmed first
    assert len([r for r in choose(records, 0, max_failures=100) if not r["success"]]) == 6  # 3 methods x 2 reasons


def test_rerun_everything_gives_every_flag_of_the_run(tmp_path):
    from dataclasses import replace

    level = replace(LEVELS["realistic"], name="realistic+", perception_sigma_m=0.004)
    config = EvalConfig(task="pick-place", methods=("full", "gmr"), trials=7, seed=3, demos=10, demo_sets=4,
                        condition=level)
    command = rerun_all(config, tmp_path / "run")
    assert command.startswith("python -m lfd_sim evaluate --task pick-place --methods full gmr --trials 7 --seed 3 "
                              "--demos 10 --demo-sets 4 --condition realistic --set perception_sigma_m=0.004")
    assert command.endswith(f"--out {tmp_path.resolve()}/run_rerun")


def test_recording_and_rendering_each_give_a_progress_line(monkeypatch, tmp_path):
    """The two steps that were silent for 40-100 s: the harness's recording of demonstrations and the
    report's videos (the task's teacher and the rendering replaced by stand-ins that call back)."""
    from types import SimpleNamespace

    from lfd_sim.eval import harness, html_report

    def demonstrations(n, seed, progress=None, **teacher):
        for i in range(1, n + 1):
            progress(i, n)
        return SimpleNamespace(demos=[None] * n)

    config = EvalConfig(task="grasp-empty", methods=("full",), demos=3, demo_sets=2)
    task = SimpleNamespace(trial_demonstrations=False, teacher_options=lambda level: {}, demonstrations=demonstrations)
    monkeypatch.setattr(harness.task_registry, "get", lambda name: task)
    monkeypatch.setattr(harness, "save_demonstrations", lambda path, demos: path)
    lines: list[str] = []
    harness.prepare_demos(config, tmp_path, log=lines.append)
    assert [line.split(",")[0] for line in lines if line.startswith("[teach]")] == ["[teach] 1/3", "[teach] 2/3",
                                                                                    "[teach] 3/3"] * 2
    monkeypatch.setattr(html_report, "record_trial_states", lambda spec, path: path.write_bytes(b"x"))
    monkeypatch.setattr(html_report, "render_states", lambda states, video: video.write_bytes(b"x"))
    told: list[tuple] = []
    records = _records("full", [1])[:2]
    specs = {("full", 0, i): None for i in (0, 1)}
    html_report.render_videos(tmp_path, records, specs, progress=lambda i, n, extra: told.append((i, n, extra)))
    assert told == [(1, 2, "full trial 0"), (2, 2, "full trial 1")]
