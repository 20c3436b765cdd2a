"""The Katana writes a LASA handwriting shape: learned from 6 of its 7 human demonstrations, traced
under physics, scored against the held-out one.

    python experiments/lasa_writing.py [--shape NAME] [--held-out K] [--method M] [--seed S] [--out DIR]
                                       [--no-video] [--no-plots]

Writes DIR/metrics.json (the trial's record), DIR/writing.png (the strokes and the executed path) and
DIR/writing.mp4 (the arm writing, front camera). The harness runs the same task over many shapes:
``python experiments/evaluate.py --task lasa-writing --trials 30 --demos 6``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from lfd_sim.core.cli import CliError, add_debug_flag, atomic_write_json, prepare_out_dir
from lfd_sim.core.gl import physics_only

RESULTS = Path("results")  # relative to the working folder; the experiments/ scripts pass the repository's


def main(argv: list[str] | None = None, results: Path = RESULTS, prog: str | None = None) -> int:
    parser = argparse.ArgumentParser(prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--shape", default="Angle", help="LASA shape (default Angle)")
    parser.add_argument("--held-out", type=int, default=0, help="the human demonstration held out, 0-6 (default 0)")
    parser.add_argument("--method", default="full", help="method to learn with (default full)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the encoders' noise and the method (default 0)")
    parser.add_argument("--out", type=Path, default=results / "lasa_writing", help="output folder")
    parser.add_argument("--no-video", action="store_true", help="skip the MP4 (no OpenGL needed)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG figure")
    add_debug_flag(parser)
    args = parser.parse_args(argv)
    if not 0 <= args.held_out <= 6 or args.seed < 0:
        raise CliError(f"--held-out: expected 0 to 6, --seed >= 0; got {args.held_out}, {args.seed}")
    out = prepare_out_dir(args.out)
    if args.no_video:
        physics_only()
    from lfd_sim import methods, tasks
    from lfd_sim.datasets.lasa import SHAPES

    if args.shape not in SHAPES:
        raise CliError(f"--shape {args.shape!r}: expected one of {', '.join(SHAPES)}")
    start = time.perf_counter()
    task = tasks.get("lasa-writing")
    method = methods.get(args.method)
    condition = {"shape": args.shape, "held_out": args.held_out, "n_demos": 6, "demo_seed": args.seed}
    demos = task.trial_demos(condition)
    policy = method.fit(demos, seed=args.seed)
    recorder = None
    if not args.no_video:
        from lfd_sim.studies.experiment import VideoRecorder

        recorder = VideoRecorder(task.model(), "front")
    from lfd_sim.sim.plan import check_plan

    from lfd_sim.sim.log import logging_into

    kin = task.kinematics()
    with logging_into(out):  # MuJoCo's warnings beside the results, not in the working folder
        result = task.play(check_plan(policy({}), kin.lower, kin.upper), condition, demos, on_sample=recorder)
    files = []
    if recorder is not None:
        files += [p.name for p in recorder.write(out / "writing.mp4")]
    if not args.no_plots and result.log is not None:
        from lfd_sim.viz.plots import plot_writing

        held, train, plane = task.strokes(condition)
        r = result.record
        title = (f"{args.shape}: {r['rms_to_held_out_m'] * 1e3:.1f} mm from the held-out stroke "
                 f"(humans {r['human_rms_to_held_out_m'] * 1e3:.1f} mm)")
        files.append(plot_writing(plane.to_plane(result.log.tcp_pos), train, held, title, out / "writing.png").name)
    from lfd_sim.core.versions import versions

    metrics = {**result.record, "method": args.method, "seed": args.seed, "files": files, "versions": versions(),
               "wall_time_s": time.perf_counter() - start}
    atomic_write_json(out / "metrics.json", metrics)
    r = result.record
    print(f"lasa writing {args.shape} (held out {args.held_out}): {'success' if r['success'] else r['failure']}, "
          f"{r['rms_to_held_out_m'] * 1e3:.1f} mm from the held-out stroke (a human stroke: "
          f"{r['human_rms_to_held_out_m'] * 1e3:.1f} mm), {r['rms_to_mean_m'] * 1e3:.1f} mm from the strokes' mean; "
          f"wrote {out}/metrics.json")
    return 0
