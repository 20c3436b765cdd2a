"""report.html: written by every evaluation (with --no-plots and without OpenGL too, saying why there
are no videos), offline, and rendered by headless Chromium with no console error."""

import json
import os
import shutil
import subprocess

import numpy as np
import pytest

from lfd_sim.core.errors import RenderError
from lfd_sim.data.demofile import save_demonstrations
from lfd_sim.eval import html_report
from lfd_sim.eval.harness import EvalConfig, evaluate

pytestmark = pytest.mark.filterwarnings("ignore:only 2 demonstrations")
slow_setup = pytest.mark.slow  # the module's evaluation takes ~15 s on two cores
CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync", "--no-first-run")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A small evaluation: 2 grasp-empty trials of nearest-demo, one video per failure reason."""
    from lfd_sim.sim import render
    from lfd_sim.tasks.grasp_empty.teacher import demonstrations

    root = tmp_path_factory.mktemp("report")
    demos = str(save_demonstrations(root / "demos.npz", demonstrations(2, seed=5, workers=1)))
    config = EvalConfig(task="grasp-empty", methods=("nearest-demo",), trials=2, seed=1, demos=demos, workers=1)
    try:
        render.ensure_available()
        plots = True
    except RenderError:
        plots = False
    result = evaluate(config, root / "out", plots=plots, log=lambda s: None, report_videos=1)
    return result, config, plots


def _chromium() -> str:
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.skip("chromium is not installed (.ci/run installs Debian's chromium with apt-get)")
    try:
        subprocess.run([exe, "--version"], capture_output=True, timeout=30, check=True)
    except (OSError, subprocess.SubprocessError) as exc:
        pytest.skip(f"chromium cannot run here: {exc}")
    return exe


@slow_setup
def test_report_is_offline_and_links_every_trial(run):
    result, config, plots = run
    text = (result.out / "report.html").read_text()
    assert "http://" not in text and "https://" not in text and "<script" not in text  # offline, no scripts
    assert text.count("<tr class=") == 2  # a row per trial, each with its rerun command
    for i in (0, 1):
        assert (f"python -m lfd_sim evaluate --task grasp-empty --methods nearest-demo --seed 1 --demos {config.demos} "
                f"--trials {i + 1} --only-trial {i}") in text
    assert f"--out {result.out.resolve()}/rerun/nearest-demo_trial{i}" in text  # beside the run, not in the cwd
    assert (f"Rerun everything: <code>python -m lfd_sim evaluate --task grasp-empty --methods nearest-demo --trials 2 "
            f"--seed 1 --demos {config.demos} --out {result.out.resolve()}_rerun</code>") in text
    assert text.count("cup at (") == 2 and "cup_xy" not in text  # each row's condition, readable
    if plots:
        assert "data:image/png;base64," in text and '<video src="report/' in text
        assert (result.out / "placements.png").is_file() and "alt=\"placements\"" in text
        for link in [s.split('"')[0] for s in text.split('href="')[1:]]:
            assert (result.out / link).is_file(), link
        # each filmed trial: the plan that was played and the tool's path, and its figure against the demos
        assert 'alt="played path"' in text
        played = sorted((result.out / "report").glob("*.played.npz"))
        assert played and sorted((result.out / "report").glob("*_path.png"))
        with np.load(played[0]) as f:
            assert f["plan_joints"].shape[1] == 5 and f["plan_time"].shape == f["plan_gripper"].shape
            assert f["tcp_pos"].shape == (f["tcp_time"].size, 3) and f["tcp_time"][0] == 0.0


@slow_setup
def test_a_rows_rerun_command_reproduces_that_trial_alone(run, tmp_path):
    import html
    import shlex

    from lfd_sim.commands.evaluate import main
    from lfd_sim.core.cli import run as run_cli

    result, config, _ = run
    text = (result.out / "report.html").read_text()
    commands = [html.unescape(c.split("</code>")[0]) for c in text.split("<code>python -m lfd_sim evaluate ")[1:]]
    command = next(c for c in commands if "--only-trial 1" in c)  # the second trial's row
    args = shlex.split(command)
    args[args.index("--out") + 1] = str(tmp_path / "rerun")
    assert run_cli(main, [*args, "--no-plots", "--workers", "1", "--report-videos", "0"]) == 0
    (again,) = [json.loads(line) for line in (tmp_path / "rerun" / "trials.jsonl").read_text().splitlines()]
    original = next(r for r in result.records if r["trial"] == again["trial"] == 1)
    untimed = lambda r: {k: v for k, v in r.items() if k != "wall_time_s"}  # noqa: E731
    assert untimed(again) == untimed(original)


@pytest.mark.slow
def test_report_renders_in_headless_chromium_without_console_errors(run, tmp_path):
    exe = _chromium()
    result, _, plots = run
    shot = tmp_path / "report.png"
    url = (result.out / "report.html").as_uri()
    common = [exe, *CHROMIUM_FLAGS, f"--user-data-dir={tmp_path / 'profile'}"]
    proc = subprocess.run([*common, "--enable-logging=stderr", "--v=0", "--window-size=1200,1600",
                           f"--screenshot={shot}", url], capture_output=True, text=True, timeout=120)
    if proc.returncode != 0 and not shot.exists():
        pytest.skip(f"chromium cannot run here (exit {proc.returncode}): {proc.stderr.strip()[-300:]}")
    console = [line for line in proc.stderr.splitlines() if "CONSOLE" in line]
    assert not console, console
    assert shot.stat().st_size > 10_000 and shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    dom = subprocess.run([*common, "--dump-dom", url], capture_output=True, text=True, timeout=120).stdout
    assert "Evaluation of grasp-empty" in dom and "nearest-demo" in dom
    if plots:
        assert "<video" in dom
    keep = os.environ.get("LFD_SIM_KEEP_SCREENSHOT")
    if keep:
        shutil.copy(shot, keep)


@slow_setup
def test_without_opengl_or_with_no_plots_the_report_says_why(run, monkeypatch, tmp_path):
    result, config, _ = run
    records = [json.loads(line) for line in (result.out / "trials.jsonl").read_text().splitlines()]

    def no_gl(*args, **kwargs):
        raise RenderError("cannot create an OpenGL context with MUJOCO_GL=egl")

    monkeypatch.setattr(html_report, "render_videos", no_gl)
    page = html_report.write_html_report(tmp_path, config, result.summary, records, {}, videos=2).read_text()
    assert "no videos: videos not rendered: cannot create an OpenGL context" in page and "<video" not in page
    page = html_report.write_html_report(tmp_path, config, result.summary, records, {},
                                         no_videos="run with --no-plots (no figures, no rendering)").read_text()
    assert "no videos: run with --no-plots" in page


def test_report_videos_option_is_checked(tmp_path):
    from lfd_sim.commands.evaluate import main

    from lfd_sim.core.cli import CliError

    with pytest.raises(CliError, match="--report-videos: expected an integer >= 0, got -1"):
        main(["--report-videos", "-1", "--out", str(tmp_path)])


@slow_setup
def test_a_trials_method_note_is_shown_beside_the_scorers_detail(run, tmp_path):
    result, config, _ = run
    records = [json.loads(line) for line in (result.out / "trials.jsonl").read_text().splitlines()]
    records[0] = {**records[0], "method_note": "unreachable: cup target missed by 12 mm along x at step 37"}
    page = html_report.write_html_report(tmp_path, config, result.summary, records, {},
                                         no_videos="run with --no-plots (no figures, no rendering)").read_text()
    assert "<th>detail</th><th>method's note</th>" in page
    assert "<td>unreachable: cup target missed by 12 mm along x at step 37</td>" in page
