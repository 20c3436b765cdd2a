"""Benchmark: fitting 12 GPs (one per output) on aligned demonstrations, vs scikit-learn.

Times ``lfd_sim.fit_independent`` (heteroscedastic, Algorithm 3.1, and homoscedastic ML-II)
on n demonstrations x T time stamps, and scikit-learn's GaussianProcessRegressor
(ConstantKernel * RBF + WhiteKernel, a standard GP) on the same data in the same run. Prints
a Markdown table and writes it, with the machine, to benchmarks/RESULTS_gp.md.

    python benchmarks/bench_gp.py                 # all sizes
    python benchmarks/bench_gp.py --quick         # N = 400 only

scikit-learn is optional (``pip install scikit-learn``); without it only lfd_sim is timed.
BLAS runs single-threaded by default (``--blas-threads``): for these small factorisations
threads cost more than they give, and on a shared 2-core machine OpenBLAS's spinning
threads made every fit 10-100x slower.
"""

from __future__ import annotations

import argparse
import os
import sys


def _parse() -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="only N = 400")
    p.add_argument("--outputs", type=int, default=12, help="output dimensions D")
    p.add_argument("--blas-threads", type=int, default=1, help="BLAS threads (set before numpy loads)")
    p.add_argument("--sklearn-restarts", type=int, default=2, help="n_restarts_optimizer for scikit-learn")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "RESULTS_gp.md"))
    return p.parse_args()


ARGS = _parse() if __name__ == "__main__" else None
if ARGS is not None:
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = str(ARGS.blas_threads)

import platform  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402
import scipy  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from lfd_sim.learn.multi import fit_independent  # noqa: E402

# (n_demos, T, how many of the outputs scikit-learn fits, its restarts or None for the
# --sklearn-restarts default). Its O(N^3) cost at N = 4000 would take hours for all 12
# outputs with restarts; its time is then scaled up to all outputs, marked *.
SIZES = [(4, 100, 12, None), (10, 100, 3, None), (40, 100, 1, 0), (10, 400, 1, 0)]


def make_data(n_demos: int, t: int, d: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """n_demos noisy copies of d smooth trajectories on a shared time grid [0, 1] s.

    The noise std varies along time (a tight bottleneck mid-way), as in demonstrations.
    Returns x (N,) and Y (N, d) with N = n_demos * t.
    """
    rng = np.random.default_rng(seed)
    tt = np.linspace(0.0, 1.0, t)
    x = np.tile(tt, n_demos)
    freq = rng.uniform(1.0, 4.0, d)
    phase = rng.uniform(0, 2 * np.pi, d)
    amp = rng.uniform(0.5, 2.0, d)
    sd_lo, sd_hi = rng.uniform(0.005, 0.02, d), rng.uniform(0.1, 0.3, d)
    shape = np.abs(np.sin(np.pi * x))[:, None]  # (N, 1) 0 at the ends, 1 mid-way
    sd = sd_hi[None] - (sd_hi - sd_lo)[None] * shape  # (N, d)
    f = amp * np.sin(2 * np.pi * freq * x[:, None] / 2 + phase)  # (N, d)
    return x, f + sd * rng.standard_normal(f.shape)


def time_ours(x: np.ndarray, y: np.ndarray, heteroscedastic: bool, seed: int) -> tuple[float, np.ndarray]:
    t0 = time.perf_counter()
    res = fit_independent(x, y, heteroscedastic=heteroscedastic, seed=seed)
    return time.perf_counter() - t0, res.log_marginal_likelihood()


def time_sklearn(x: np.ndarray, y: np.ndarray, restarts: int, seed: int) -> tuple[float, np.ndarray]:
    from sklearn.exceptions import ConvergenceWarning
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

    lmls = []
    t0 = time.perf_counter()
    for d in range(y.shape[1]):
        kernel = ConstantKernel(1.0, (1e-5, 1e5)) * RBF(1.0, (1e-3, 1e3)) + WhiteKernel(0.1, (1e-10, 1e1))
        gpr = GaussianProcessRegressor(kernel, n_restarts_optimizer=restarts, random_state=seed + d)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            gpr.fit(x[:, None], y[:, d])
        lmls.append(gpr.log_marginal_likelihood_value_)
    return time.perf_counter() - t0, np.array(lmls)


def machine() -> list[str]:
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next((ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name")), cpu)
    except OSError:
        pass
    try:
        import sklearn

        skv = sklearn.__version__
    except ImportError:
        skv = "not installed"
    return [
        f"- nproc: {os.cpu_count()}; CPU: {cpu}",
        f"- Python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}, "
        f"scikit-learn {skv}; BLAS threads: {os.environ.get('OPENBLAS_NUM_THREADS')}",
    ]


def main(args: argparse.Namespace) -> None:
    try:
        import sklearn  # noqa: F401

        have_sklearn = True
    except ImportError:
        have_sklearn = False
    sizes = SIZES[:1] if args.quick else SIZES
    d = args.outputs
    xw, yw = make_data(2, 30, 2, 99)  # warm-up: lazy imports and first-call costs
    fit_independent(xw, yw, seed=0)
    if have_sklearn:
        time_sklearn(xw, yw[:, :1], 0, 0)
    head = (
        "| N (demos x T) | lfd_sim HGP [s] | lfd_sim GP [s] | sklearn GP [s] | sklearn / lfd_sim GP "
        "| sklearn / lfd_sim HGP | LML lfd_sim GP | LML sklearn | LML lfd_sim HGP |"
    )
    rows = [head, "|" + "---|" * 9]
    for n_demos, t, k_sk, restarts in sizes:
        x, y = make_data(n_demos, t, d, args.seed)
        t_h, lml_h = time_ours(x, y, True, args.seed)
        t_g, lml_g = time_ours(x, y, False, args.seed)
        k = min(k_sk, d)
        if have_sklearn:
            r = args.sklearn_restarts if restarts is None else restarts
            t_s, lml_s = time_sklearn(x, y[:, :k], r, args.seed)
            t_s_all = t_s * d / k
            mark = "" if k == d else f"* ({k} of {d} fitted: {t_s:.1f} s)"
            mark += "" if r == args.sklearn_restarts else f", {r} restarts"
            sk = [f"{t_s_all:.2f}{mark}", f"{t_s_all / t_g:.0f}x", f"{t_s_all / t_h:.0f}x", f"{lml_s.sum():.1f}"]
        else:
            sk = ["n/a"] * 4
        rows.append(
            f"| {n_demos * t} ({n_demos} x {t}) | {t_h:.3f} | {t_g:.3f} | {sk[0]} | {sk[1]} | {sk[2]} "
            f"| {lml_g[:k].sum():.1f} | {sk[3]} | {lml_h[:k].sum():.1f} |"
        )
        print(rows[-1], flush=True)
    notes = [
        f"Fitting {d} independent GPs (one per output) with ML-II; times in seconds for all {d} outputs.",
        "lfd_sim: `fit_independent` (HGP: Algorithm 3.1 with `HeteroscedasticGP` defaults; GP: "
        "`GaussianProcess` defaults, 3 L-BFGS-B runs from screened data-derived starts), repeated time "
        "stamps collapsed exactly (O(T^3)).",
        f"scikit-learn: `GaussianProcessRegressor(ConstantKernel * RBF + WhiteKernel, "
        f"n_restarts_optimizer={args.sklearn_restarts})`, O(N^3); * = fitted on the first k outputs "
        "only, time scaled to all outputs (at N = 4000 also without restarts: one L-BFGS-B run).",
        "LML columns: sum of log marginal likelihoods over the outputs scikit-learn fitted (the same "
        "outputs for every column). lfd_sim GP and sklearn solve the same problem (zero-mean GP, SE "
        "kernel, constant noise); the HGP's LML is with its estimated input-dependent noise R(X).",
    ]
    cmd = "python " + " ".join([os.path.relpath(__file__, os.getcwd())] + sys.argv[1:])
    text = "\n".join(
        ["# GP fitting benchmark", "", *rows, "", *notes, "", "Machine:", *machine(), f"- command: `{cmd}`", ""]
    )
    print()
    print(text)
    with open(args.out, "w") as fh:
        fh.write(text)


if __name__ == "__main__":
    assert ARGS is not None
    main(ARGS)
