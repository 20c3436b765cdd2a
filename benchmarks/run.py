"""Where the time of a trial goes: every stage of the pipeline next to the same work done by a reference.

Stages: recording demonstrations, DTW alignment, GP fitting, reproduction (Algorithm 3.2),
actuated playback, rendering a frame and a short video, and a whole grasp trial. Each is timed
in the same run against an established library or raw MuJoCo doing the same work:

- demonstrations, playback, whole trial: a bare ``mujoco.mj_step`` loop of the same number of
  physics steps on the same scene (the floor any Python-driven rollout pays);
- a grasp trial (play and score), natively (``lfd_sim.sim.native``) and in the Python loop that hooks
  need: ``mujoco.rollout`` (C++, no Python per step) of exactly the controls the trial applies, from
  the state it starts in (the same steps and contacts: checked), in rounds that run all three in turn;
- DTW: dtaidistance's C ``dtw_ndim.distance`` on the same sequences (distance only, no path);
- GP fitting: scikit-learn's ``GaussianProcessRegressor`` (ConstantKernel * RBF + WhiteKernel, no
  restarts) on the same aligned data, fitted on ``--sklearn-outputs`` of the 12 outputs and scaled;
- the grasp playback's per-step contact check (the stricter success): the same playback with
  ``GraspMonitor.contacts`` replaced by a no-op;
- reproduction: the raw ``mj_kinematics`` + ``mj_comPos`` + ``mj_jacSite`` calls it needs;
- rendering: a plain ``mujoco.Renderer`` at the same size.

    python benchmarks/run.py [--seed 0] [--repeats 3] [--sklearn-outputs 2]

scikit-learn and dtaidistance are optional (``pip install 'lfd_sim[bench]'``); without them the
ratio reads "-". Prints a Markdown table and writes it with the machine to benchmarks/RESULTS_run.md.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from lfd_sim.core.runtime import configure_command_line

configure_command_line()  # first, before NumPy and MuJoCo load: one BLAS thread, EGL without a display

import mujoco  # noqa: E402
import mujoco.rollout  # noqa: E402
import numpy as np  # noqa: E402
from _machine import best_time, cpu_model, interleaved_best  # noqa: E402  (benchmarks/ is on sys.path for its scripts)

RESULTS = Path(__file__).resolve().parent / "RESULTS_run.md"


def bare_steps(model: mujoco.MjModel, placement, n_steps: int, q0: np.ndarray) -> None:
    """n_steps of mj_step on the scene with the objects placed and the servos holding q0."""
    from lfd_sim.sim.model import arm_index
    from lfd_sim.tasks.grasp_empty.task import place_objects

    data = mujoco.MjData(model)
    index = arm_index(model)
    data.qpos[index.qpos] = q0
    data.ctrl[index.actuators] = q0
    place_objects(model, data, placement)
    for _ in range(n_steps):
        mujoco.mj_step(model, data)


def trial_steps(model: mujoco.MjModel, duration: float) -> int:
    from lfd_sim.tasks.grasp_empty.scene import SETTLE
    from lfd_sim.tasks.tabletop.trial import FINAL_SETTLE

    dt = model.opt.timestep
    return int(round(SETTLE / dt)) + int(round((duration + FINAL_SETTLE) / dt))




def trial_rollout(model: mujoco.MjModel, placement, traj, q0: np.ndarray, gripper: float):
    """What ``run_trial`` rolls out, as ``mujoco.rollout`` inputs: the full physics state it starts in
    (objects placed, before the balls settle), (1, n) and the controls of its n steps, (1, n, nu): the
    settling, then the servo commands; and the number of settling steps."""
    from lfd_sim.sim.model import arm_index
    from lfd_sim.sim.playback import at_rest, servo_actuators, servo_controls
    from lfd_sim.tasks.grasp_empty.task import place_objects
    from lfd_sim.tasks.grasp_empty.scene import SETTLE
    from lfd_sim.tasks.tabletop.trial import FINAL_SETTLE

    data = at_rest(model, q0, gripper)
    place_objects(model, data, placement)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)
    n_settle = int(round(SETTLE / model.opt.timestep))
    servo = servo_controls(model, traj, FINAL_SETTLE)
    ctrl = np.empty((n_settle + len(servo), model.nu))
    ctrl[:] = data.ctrl
    ctrl[n_settle:, servo_actuators(arm_index(model))] = servo
    return state[None], ctrl[None], n_settle


def row(stage: str, ours: float, ref_name: str, ref: float | None, note: str = "") -> str:
    ratio = f"{ours / ref:.2f}" if ref else "-"
    ref_s = f"{ref * 1e3:.1f}" if ref else "-"
    return f"| {stage} | {ours * 1e3:.1f} | {ref_name} | {ref_s} | {ratio} | {note} |"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=3, help="calls of every stage and reference; the best time counts (default 3)")
    parser.add_argument("--sklearn-outputs", type=int, default=2, help="outputs scikit-learn fits (of 12; time scaled)")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)

    from lfd_sim import tasks
    from lfd_sim.tasks.grasp_empty.task import placement_condition, placement_of
    from lfd_sim.learn.align import align
    from lfd_sim.learn.dtw import dtw
    from lfd_sim.learn.multi import fit_independent
    from lfd_sim.learn.resample import resample
    from lfd_sim.methods.gp_policy import demo_matrix, learn
    from lfd_sim.methods.thesis import GPPlanner
    from lfd_sim.sim.plan import servo_trajectory
    from lfd_sim.sim.model import arm_index, load_model
    from lfd_sim.tasks.grasp_empty.task import sample_placement
    from lfd_sim.tasks.grasp_empty.teacher import demonstrations
    from lfd_sim.tasks.grasp_empty.trial import run_trial

    rows: list[str] = []
    model = load_model("cup_trash")
    log = lambda s: print(s, file=sys.stderr, flush=True)  # noqa: E731

    log("demonstrations ...")
    # lfd_sim against each reference in one process, like for like; the experiments' own stages use two
    t_demo, demos = best_time(lambda: demonstrations(4, seed=args.seed, workers=1), args.repeats)
    t_demo2, _ = best_time(lambda: demonstrations(4, seed=args.seed, workers=2), args.repeats)
    steps = sum(trial_steps(model, d.duration) for d in demos.demos)
    t_bare, _ = best_time(lambda: [bare_steps(model, placement_of(d), trial_steps(model, d.duration), d.joints[0])
                              for d in demos.demos], 1)
    rows.append(row("record 4 demonstrations (plan, IK, physics, score)", t_demo, f"bare mj_step x {steps}", t_bare))
    rows.append(row("record 4 demonstrations, 2 processes (as the experiments do)", t_demo2, f"bare mj_step x {steps}",
                    t_bare))

    log("DTW ...")
    frames = tuple(sorted(demos.demos[0].objects))
    mats, times = demo_matrix(demos, frames), [d.time for d in demos.demos]
    t_align, _ = best_time(lambda: align(mats, T=100, by=list(range(5)), times=times), args.repeats)
    n_work = max(len(m) for m in mats)
    work = [np.ascontiguousarray(resample(m, n_work, t).values[:, :5]) for m, t in zip(mats, times)]
    pairs = [(p, q) for p in range(4) for q in range(p + 1, 4)]
    t_one, _ = best_time(lambda: dtw(work[0], work[1]), args.repeats)
    try:
        from dtaidistance import dtw_ndim

        t_c1, _ = best_time(lambda: dtw_ndim.distance(work[0], work[1], use_c=True), args.repeats)
        t_c6, _ = best_time(lambda: [dtw_ndim.distance(work[p], work[q], use_c=True) for p, q in pairs], args.repeats)
        name = "dtaidistance C (distance only)"
    except ImportError:
        t_c1 = t_c6 = None
        name = "dtaidistance (not installed)"
    rows.append(row(f"DTW one pair {n_work}x{n_work}x5 (distance + path)", t_one, name, t_c1))
    rows.append(row("align 4 demonstrations (medoid: 6 DTWs, warp, resample)", t_align, name + " x 6", t_c6))

    log("GP fitting ...")
    aligned = align(mats, T=100, by=list(range(5)), times=times).aligned  # (4, 100, 12)
    x = np.tile(np.arange(100, dtype=float), 4)
    Y = aligned.reshape(400, -1)
    Y = (Y - Y.mean(0)) / np.where(Y.std(0) > 1e-12, Y.std(0), 1.0)
    t_hgp, _ = best_time(lambda: fit_independent(x, Y, heteroscedastic=True, seed=args.seed), args.repeats)
    t_gp, _ = best_time(lambda: fit_independent(x, Y, heteroscedastic=False, seed=args.seed), args.repeats)
    try:
        from sklearn.gaussian_process import GaussianProcessRegressor
        from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

        k = max(1, min(args.sklearn_outputs, Y.shape[1]))

        def sk() -> None:
            for j in range(k):
                kernel = ConstantKernel() * RBF(length_scale=10.0) + WhiteKernel(1e-2)
                GaussianProcessRegressor(kernel, n_restarts_optimizer=0, random_state=args.seed).fit(x[:, None], Y[:, j])

        t_sk, _ = best_time(sk, args.repeats)
        t_sk *= Y.shape[1] / k
        sk_name = f"sklearn GPR ({k} of {Y.shape[1]} outputs fitted, scaled)"
    except ImportError:
        t_sk, sk_name = None, "scikit-learn (not installed)"
    rows.append(row(f"fit {Y.shape[1]} homoscedastic GPs on 4 x 100", t_gp, sk_name, t_sk))
    rows.append(row(f"fit {Y.shape[1]} heteroscedastic GPs (Algorithm 3.1)", t_hgp, sk_name, t_sk))
    t_learn, policy = best_time(lambda: learn(demos, seed=args.seed, workers=1), args.repeats)
    rows.append(row("learn (resample, DTW, 12 HGPs): whole stage", t_learn, "-", None))
    t_learn2, _ = best_time(lambda: learn(demos, seed=args.seed, workers=2), args.repeats)
    rows.append(row("learn, 2 processes (as the experiments do)", t_learn2, "-", None))

    log("reproduction ...")
    placement = sample_placement(np.random.default_rng(args.seed + 1))
    objects = {"cup": np.append(placement.cup_xy, 0.0), "trash": np.append(placement.trash_xy, 0.0)}
    planner, task = GPPlanner(policy, "joint+task"), tasks.get("grasp-empty")
    t_rep, rep = best_time(lambda: planner.reproduce(objects), args.repeats)
    data = mujoco.MjData(model)
    site = arm_index(model).tcp
    jacp = np.zeros((3, model.nv))

    def raw_kinematics() -> None:
        for _ in range(2 * (policy.T - 1)):  # one fk and one Jacobian per step, as Algorithm 3.2 needs
            mujoco.mj_kinematics(model, data)
            mujoco.mj_comPos(model, data)
            mujoco.mj_jacSite(model, data, jacp, None, site)

    t_raw, _ = best_time(raw_kinematics, args.repeats)
    rows.append(row(f"reproduce, Algorithm 3.2 joint+task ({policy.T} steps)", t_rep,
                    "raw mj_kinematics + mj_jacSite", t_raw))

    log("playback ...")
    traj = servo_trajectory(planner.plan(rep))
    n_play = trial_steps(model, traj.duration)
    gripper = float(traj.gripper[0])
    t_play, _ = best_time(lambda: run_trial(model, placement, traj, rep.joints[0], gripper), args.repeats)
    t_bare, _ = best_time(lambda: bare_steps(model, placement, n_play, rep.joints[0]), args.repeats)
    rows.append(row(f"playback + scoring ({traj.duration:.1f} s motion), native", t_play, f"bare mj_step x {n_play}",
                    t_bare))
    from unittest import mock

    from lfd_sim.tasks.grasp_empty.score import GraspMonitor

    python = lambda: run_trial(model, placement, traj, rep.joints[0], gripper, native=False)  # noqa: E731
    t_python, _ = best_time(python, args.repeats)
    with mock.patch.object(GraspMonitor, "contacts", lambda self, m, d: None):  # what the per-step check costs
        t_unchecked, _ = best_time(python, args.repeats)
    rows.append(row("playback + scoring in the Python loop: its per-step contact check (stricter success)", t_python,
                    "the same loop without it", t_unchecked, "the check costs the difference"))

    log("native rollout ...")
    state0, controls, n_settle = trial_rollout(model, placement, traj, rep.joints[0], gripper)
    rollout_data = mujoco.MjData(model)
    reference = lambda: mujoco.rollout.rollout(model, rollout_data, state0, controls)  # noqa: E731
    trial = run_trial(model, placement, traj, rep.joints[0], gripper)
    last = n_settle + int(round(trial.log.time[-1] / model.opt.timestep))  # the step of the trial's last sample
    qadr = arm_index(model).qpos
    same = np.array_equal(reference()[0][0, last - 1, 1 + qadr], trial.log.joints[-1])
    wall, cpu = interleaved_best({"native": lambda: run_trial(model, placement, traj, rep.joints[0], gripper),
                                  "python": python, "rollout": reference}, args.repeats)
    ref_name = f"mujoco.rollout of the trial's own controls from its start state ({controls.shape[1]} steps)"
    check = "same steps: its state matches the trial's" if same else "NOT the trial's steps"
    for key, stage in (("native", "grasp trial (play and score), native playback"),
                       ("python", "grasp trial (play and score), Python loop (as hooks need)")):
        rows.append(row(stage, wall[key], ref_name, wall["rollout"],
                        f"CPU time {cpu[key] / cpu['rollout']:.2f} x; {check}"))
    condition = placement_condition(placement)
    t_trial, _ = best_time(lambda: task.play(planner(objects), condition, demos), args.repeats)
    rows.append(row("whole grasp trial (reproduce, play, score)", t_trial, f"bare mj_step x {n_play}", t_bare))

    log("rendering ...")
    try:
        from lfd_sim.sim.render import Camera, write_video

        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        cam = Camera(model, "front", 320, 240)
        t_frame, _ = best_time(lambda: cam.render(data), max(5, args.repeats))
        plain = mujoco.Renderer(model, height=240, width=320)

        def plain_frame() -> np.ndarray:
            plain.update_scene(data, camera="front")
            return plain.render()

        t_plain, _ = best_time(plain_frame, max(5, args.repeats))
        rows.append(row("render one 320x240 frame", t_frame, "plain mujoco.Renderer", t_plain))
        tmp = Path("/tmp") / f"lfd_sim_bench_{os.getpid()}.mp4"
        t_video, _ = best_time(lambda: write_video(tmp, [cam.render(data) for _ in range(50)], 25.0), args.repeats)
        t_plain50, _ = best_time(lambda: [plain_frame() for _ in range(50)], args.repeats)
        tmp.unlink(missing_ok=True)
        rows.append(row("video: 50 frames rendered + MP4 encoded", t_video, "plain Renderer, 50 frames, no encoding",
                        t_plain50))
        cam.close()
        plain.close()
    except Exception as exc:  # noqa: BLE001 - no OpenGL here: say so in the table
        rows.append(f"| rendering | - | not available: {type(exc).__name__}: {str(exc)[:80]} | - | - | |")

    head = ["| stage | lfd_sim [ms] | reference | reference [ms] | ratio | note |", "|---|---|---|---|---|---|"]
    table = "\n".join(head + rows)
    import scipy

    machine = (f"- nproc: {os.cpu_count()}; CPU: {cpu_model()}\n"
               f"- Python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}, "
               f"mujoco {mujoco.__version__}; OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}\n"
               f"- command: `{' '.join(['python benchmarks/run.py', *(argv if argv is not None else sys.argv[1:])])}`")
    text = ("# Pipeline stages: time per stage against a reference doing the same work\n\n" + table +
            "\n\nratio = lfd_sim / reference (above 1: lfd_sim is slower). Every stage and reference: the best of "
            f"{args.repeats} calls (this shared machine's speed varies from minute to minute); the grasp trial against "
            f"mujoco.rollout: the best of {args.repeats} rounds that run the native trial, the Python trial and the "
            "rollout in turn, wall time, and in the note the ratio of the thread's CPU times (which another "
            f"process on the machine disturbs less).\n\nMachine:\n{machine}\n")
    from lfd_sim.core.cli import atomic_write_text

    atomic_write_text(args.out, text)
    import json

    from lfd_sim.core.versions import versions  # the build the numbers describe (lfd-sim stale reads it)

    atomic_write_text(args.out.with_suffix(".json"), json.dumps({"versions": versions(), "results": text}, indent=1) + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
