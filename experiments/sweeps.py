"""The questions the harness answers: success against demonstrations, hand noise, warps and distance;
GP-mean recovery and band calibration; fusion weights over time; failures by reason.

    python experiments/sweeps.py [--sweeps demos noise warp map recovery fusion failures] [--quick]
                                 [--seed S] [--workers W] [--figures DIR] [--summary FILE]

--quick sizes each sweep to about two minutes on two cores. Figures go to docs/figures/ by default,
the numbers to FIGURES/sweeps.json. "failures" plots FILE (an evaluation's summary.json; default
results/evaluate/summary.json) and is skipped when there is none.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

from lfd_sim.core.runtime import configure_command_line

configure_command_line()  # first, before NumPy and MuJoCo load: one BLAS thread, EGL without a display
from lfd_sim.core.cli import CliError, add_debug_flag, atomic_write_json, run  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SWEEPS = ("demos", "noise", "warp", "map", "recovery", "fusion", "failures")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sweeps", nargs="+", default=list(SWEEPS), help=f"which (default all: {' '.join(SWEEPS)})")
    parser.add_argument("--quick", action="store_true", help="small sizes, about 2 minutes per sweep")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--figures", type=Path, default=ROOT / "docs" / "figures", help="where the PNGs go")
    parser.add_argument("--summary", type=Path, default=ROOT / "results" / "evaluate" / "summary.json",
                        help="an evaluation's summary.json, for the failures plot")
    add_debug_flag(parser)
    args = parser.parse_args(argv)
    bad = [s for s in args.sweeps if s not in SWEEPS]
    if bad:
        raise CliError(f"--sweeps: unknown {bad}; valid: {list(SWEEPS)}")
    if args.workers < 1 or args.seed < 0:
        raise CliError(f"--workers >= 1 and --seed >= 0 expected, got {args.workers}, {args.seed}")
    from lfd_sim import tasks
    from lfd_sim.core.versions import versions
    from lfd_sim.studies import sweeps as S
    from lfd_sim.viz import sweep_plots as P

    task = tasks.get("grasp-empty")  # the sweeps of Experiment II

    q = args.quick
    fig = args.figures
    fig.mkdir(parents=True, exist_ok=True)
    results_file = fig / "sweeps.json"
    results = json.loads(results_file.read_text()) if results_file.exists() else {}
    kw = {"seed": args.seed, "workers": args.workers}
    with tempfile.TemporaryDirectory(prefix="lfd_sim_sweeps_") as tmp:
        work = Path(tmp)
        for name in args.sweeps:
            t0 = time.perf_counter()
            if name == "demos":
                pts = S.sweep_demos(task, work, trials=4 if q else 20, **kw)
                P.plot_rates(pts, "demonstrations", "success vs number of demonstrations", fig / "sweep_demos.png")
                results[name] = [p._asdict() for p in pts]
            elif name == "noise":
                vals = (0.0, 0.006, 0.015, 0.03) if q else (0.0, 0.003, 0.006, 0.01, 0.015, 0.02, 0.03)
                pts = S.sweep_perturbation(task, work, "hand_rms", vals, trials=4 if q else 20, **kw)
                P.plot_rates(pts, "hand noise RMS [mm]", "success vs hand noise", fig / "sweep_noise.png", 1000.0)
                results[name] = [p._asdict() for p in pts]
            elif name == "warp":
                vals = (0.0, 0.35, 0.7, 0.9) if q else (0.0, 0.15, 0.35, 0.5, 0.7, 0.9)
                pts = S.sweep_perturbation(task, work, "warp_amplitude", vals, trials=4 if q else 20, **kw)
                P.plot_rates(pts, "warp amplitude a", "success vs time-warp size", fig / "sweep_warp.png")
                results[name] = [p._asdict() for p in pts]
            elif name == "map":
                res = S.sweep_distance(task, work, grid=(5, 4) if q else (10, 8), **kw)
                P.plot_map(res, fig / "sweep_map.png")
                results[name] = {"cup_xy": res.cup_xy.tolist(), "success": res.success.tolist(),
                                 "distance_m": res.distance.tolist(), "trash_xy": res.trash_xy.tolist()}
            elif name == "recovery":
                pts = S.sweep_recovery(task, counts=(2, 3, 4, 6) if q else (2, 3, 4, 6, 8), pool=8 if q else 12, **kw)
                P.plot_recovery(pts, fig / "sweep_recovery.png")
                results[name] = [p._asdict() for p in pts]
            elif name == "fusion":
                rep, policy, _ = S.fusion_weights(task, seed=args.seed)
                P.plot_weights(rep, policy, fig / "fusion_weights.png")
                results[name] = {"frames": ["joint policy", *policy.frames], "weights": rep.weights.round(4).tolist()}
            elif name == "failures":
                if not args.summary.is_file():
                    print(f"[sweeps] failures: skipped, no {args.summary} (run experiments/evaluate.py first)",
                          file=sys.stderr)
                    continue
                P.plot_failures(json.loads(args.summary.read_text()), fig / "failure_reasons.png")
            print(f"[sweeps] {name}: {time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)
            atomic_write_json(results_file, {**results, "quick": q, "seed": args.seed, "versions": versions()})
    print(f"wrote figures and {results_file}")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
