"""Faults a user or the physics can cause, and what lfd_sim does about each (README, Reliability)."""

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np
import pytest

from lfd_sim.core.errors import InputError, SimulationDiverged
from lfd_sim import tasks
from lfd_sim.methods.gp_policy import learn
from lfd_sim.methods.thesis import GPPlanner
from lfd_sim.tasks.grasp_empty.task import FIXED_PLACEMENT, placement_condition
from lfd_sim.sim.model import arm_index, load_model
from lfd_sim.sim.playback import JointTrajectory, check_state, play
from lfd_sim.tasks.figure_eight import teacher as figure_eight
from lfd_sim.tasks.grasp_empty import teacher as grasp_empty

ROOT = Path(__file__).resolve().parents[2]


def _script(*args, env=None, timeout=300):
    return subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, **(env or {})})


def _hold(model, seconds=0.6):
    t = np.linspace(0, seconds, 7)
    return JointTrajectory(t, np.tile([3.0, 1.0, 2.0, 2.5, 3.0], (7, 1)), np.full(7, 0.03))


# --- simulation: divergence is detected after every step and reported, never hidden ---------------

@pytest.mark.parametrize("fault", ["nan_ctrl", "inf_velocity", "absurd_gain"])
def test_injected_faults_end_the_rollout_as_diverged(fault):
    model = load_model("katana")
    data = mujoco.MjData(model)
    index = arm_index(model)
    if fault == "absurd_gain":
        model.actuator_gainprm[index.actuators[1], 0] = 1e12
        model.actuator_biasprm[index.actuators[1], 1] = -1e12
        model.actuator_forcerange[index.actuators[1]] = [-1e15, 1e15]  # the force cap would save it

    def inject(d):
        if d.time > 0.1:
            if fault == "nan_ctrl":
                d.ctrl[0] = np.nan
            elif fault == "inf_velocity":
                d.qvel[2] = np.inf

    log = play(model, data, _hold(model), on_step=inject)
    assert log.diverged is not None and log.diverged.startswith("diverged at t =")
    assert log.time[-1] < 0.6
    # the time of the step that diverged, not the clock MuJoCo reset to 0 when it restarted the state
    t = float(log.diverged.split("t = ")[1].split(" s")[0])
    start = 0.0 if fault == "absurd_gain" else 0.1  # the absurd gain acts from the first step
    assert start < t <= start + 2 * model.opt.timestep


def test_check_state_raises_on_a_warning_counter():
    model = load_model("katana")
    data = mujoco.MjData(model)
    data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number = 1
    with pytest.raises(SimulationDiverged, match="qacc"):
        check_state(model, data)


@pytest.mark.slow
def test_a_diverging_trial_is_scored_as_diverged_and_the_next_one_runs():
    demos = grasp_empty.demonstrations(2, seed=2)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        policy = learn(demos)
    task = tasks.get("grasp-empty")
    condition = placement_condition(FIXED_PLACEMENT)
    plan = GPPlanner(policy)(task.objects_for(condition))

    def nan(d):
        if d.time > 1.0:
            d.qvel[0] = np.nan

    bad = task.play(plan, condition, demos, on_step=nan).record
    assert not bad["success"] and bad["failure"] == "diverged" and "diverged" in bad["detail"]
    good = task.play(plan, condition, demos).record
    assert good["failure"] != "diverged"


# --- demonstrations ------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def f8():
    return figure_eight.demonstrations(3, seed=4)


def test_demonstrations_of_very_different_lengths_are_resampled(f8):
    d = f8.demos[0]
    slow = replace(d, time=d.time * 2.0)  # the same motion at half the speed: twice as long
    policy = learn(replace(f8, demos=(slow, *f8.demos[1:])), T=50)
    assert policy.joint_mean.shape == (50, 6) and np.all(np.isfinite(policy.joint_mean))


@pytest.mark.filterwarnings("ignore:only 2 demonstrations")
def test_a_demonstration_that_does_not_reach_the_objects_is_refused():
    demos = grasp_empty.demonstrations(2, seed=3, workers=1)
    far = replace(demos.demos[1], objects={"cup": demos.demos[1].objects["cup"] + [0.0, 0.3, 0.0],
                                            "trash": demos.demos[1].objects["trash"]})
    with pytest.raises(InputError, match="demonstration 1 never comes within 5 cm of the cup"):
        learn(replace(demos, demos=(demos.demos[0], far)))


def test_placement_outside_the_region_is_refused_unless_allowed(tmp_path):
    proc = _script("experiments/grasp_empty.py", "--cup", "0.2", "0.0", "--trash", "0.5", "-0.2",
                   "--out", str(tmp_path / "o"), "--no-video")
    assert proc.returncode == 1 and "outside its region" in proc.stderr and "--allow-outside" in proc.stderr
    assert "Traceback" not in proc.stderr and not (tmp_path / "o").exists()


# --- rendering -----------------------------------------------------------------------------------

def test_unavailable_gl_backend_names_the_fix_and_no_video_still_runs(tmp_path):
    env = {"MUJOCO_GL": "osmesa", "PYOPENGL_PLATFORM": "osmesa"}
    proc = _script("experiments/figure_eight.py", "--out", str(tmp_path / "v"), "--no-plots", env=env)
    if proc.returncode == 0:
        pytest.skip("OSMesa is installed here: the back end is available")
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    assert "MUJOCO_GL" in proc.stderr and "--no-video" in proc.stderr
    assert not (tmp_path / "v" / "metrics.json").exists()
    ok = _script("experiments/figure_eight.py", "--out", str(tmp_path / "n"), "--no-video", "--no-plots", env=env)
    assert ok.returncode == 0, ok.stderr
    assert json.loads((tmp_path / "n" / "metrics.json").read_text())["hausdorff_m"] < 0.02


# --- determinism and interruption ----------------------------------------------------------------

def _metrics_without_timing(path):
    m = json.loads(Path(path).read_text())
    m.pop("timings"), m.pop("wall_time_s")
    for t in m.get("trials", []):
        t.pop("wall_time_s", None)
    return m


@pytest.mark.slow
def test_same_command_same_metrics(tmp_path):
    for name in ("a", "b"):
        proc = _script("experiments/figure_eight.py", "--seed", "3", "--out", str(tmp_path / name), "--no-video", "--no-plots")
        assert proc.returncode == 0, proc.stderr
    assert _metrics_without_timing(tmp_path / "a/metrics.json") == _metrics_without_timing(tmp_path / "b/metrics.json")


def _group_members(pgid: int) -> list[int]:
    """Processes of process group ``pgid`` that can still run (zombies cannot write a byte)."""
    members = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()  # after "pid (comm)": state, ppid, pgrp, ...
        except (OSError, IndexError):
            continue  # the process ended while we looked
        if int(fields[2]) == pgid and fields[0] not in "ZX":
            members.append(int(stat.parent.name))
    return members


def _kill_group(proc: subprocess.Popen) -> None:
    """SIGKILL the run and every process it forked (its figure server, the server's jobs, its pool),
    then wait until the kernel has ended all of them: after this, nothing of the run writes any more.
    SIGKILL cannot be caught, so the wait ends by construction; its bound only turns a kernel that
    never delivers into a clear failure."""
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    for _ in range(3000):
        if not _group_members(proc.pid):
            return
        time.sleep(0.01)
    raise AssertionError(f"processes {_group_members(proc.pid)} of the killed run are still alive")


@pytest.mark.slow
def test_sigkill_leaves_only_complete_files_and_the_rerun_cleans_up(tmp_path):
    from lfd_sim.core.atomic import TEMP_MARK

    out = tmp_path / "run"
    rng = np.random.default_rng(11)
    for delay in rng.uniform(0.8, 3.0, size=2):  # any moment must do: the product has no unsafe window
        proc = subprocess.Popen([sys.executable, "experiments/figure_eight.py", "--out", str(out)], cwd=ROOT,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        time.sleep(delay)
        _kill_group(proc)
        files = list(out.glob("*")) if out.exists() else []
        temporaries = [f for f in files if TEMP_MARK in f.name]
        for f in temporaries:  # a writer killed mid-write leaves its hidden temporary, never the target
            assert f.name.startswith(".") and f.is_file(), f
        for f in set(files) - set(temporaries):  # the finished outputs: each one complete
            if f.suffix == ".json":
                json.loads(f.read_text())  # complete, or it would not parse
            elif f.suffix == ".png":
                assert f.read_bytes().endswith(b"IEND\xaeB`\x82"), f  # a PNG's last chunk: complete
            elif f.suffix == ".mp4":
                import imageio.v2 as imageio

                assert sum(1 for _ in imageio.get_reader(f)) > 0, f
    done = _script("experiments/figure_eight.py", "--out", str(out), "--no-video")
    assert done.returncode == 0, done.stderr
    assert not [f for f in out.iterdir() if TEMP_MARK in f.name]  # leftovers of the killed runs are gone
    assert _metrics_without_timing(out / "metrics.json")["rms_error_m"] > 0


def test_mujocos_log_goes_into_the_runs_folder_not_the_working_folder(tmp_path, monkeypatch):
    """A warning MuJoCo logs (here a non-finite velocity) lands in the folder logging_into names; the
    working folder stays clean, and the routing before the block comes back after it."""
    import mujoco

    from lfd_sim.sim.log import LOG_NAME, logging_into

    monkeypatch.chdir(tmp_path)
    out = tmp_path / "run"
    out.mkdir()
    model = mujoco.MjModel.from_xml_string("<mujoco><worldbody><body><freejoint/><geom size='0.1'/></body>"
                                           "</worldbody></mujoco>")
    data = mujoco.MjData(model)
    before = mujoco.MjLogConfig.get().logfile
    with logging_into(out) as path:
        data.qvel[0] = np.nan
        mujoco.mj_step(model, data)
    assert path == out.resolve() / LOG_NAME and "QVEL" in path.read_text()
    assert not (tmp_path / LOG_NAME).exists()
    assert mujoco.MjLogConfig.get().logfile == before
