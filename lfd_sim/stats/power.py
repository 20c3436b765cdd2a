"""How many demonstration sets and placements a verdict needs: the measured spread between sets, the
power of the stratified tests and the coverage of the interval over sets, by simulation.

:func:`spread` reads the discrimination table over sets (``factors.json`` of
:func:`lfd_sim.studies.factors.run_factors` with ``demo_sets`` > 1) and estimates, per level and method,
the spread of the sets' true rates (:func:`lfd_sim.stats.clustered.between_set_sd`). :func:`power_table`
then asks, for a reference rate and that spread, how often each test of :mod:`lfd_sim.stats.clustered`
tells apart two methods 10 or 20 points apart with K sets of N placements, and :func:`coverage_table`
how often the interval over sets (Korn-Graubard) and the pooled Wilson interval contain the mean rate of
new sets. Everything is drawn from one seed.
"""

from __future__ import annotations

from typing import Any, Iterable

import numpy as np

from lfd_sim.core.errors import InputError
from lfd_sim.stats.clustered import draw_set_rates, between_set_sd, clustered_interval, power
from lfd_sim.stats.proportions import wilson_interval


def spread(levels: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per point and method of a ``levels`` factor result: rate, sets, placements per set and the
    between-set spread (None where a point has a single set)."""
    rows = []
    for p in levels:
        for m, s in p["methods"].items():
            per, n = s.get("per_set"), s.get("per_set_n")
            if not per or len(per) < 2:
                continue
            k = [round(r * nn) for r, nn in zip(per, n)]
            rows.append({"level": p["label"], "method": m, "rate": s["rate"], "sets": len(per), "trials": max(n),
                         "per_set": per, "sd_between": between_set_sd(k, n)})
    if not rows:
        raise InputError("spread: the levels have no point with several demonstration sets "
                         "(run experiments/factors.py --factors levels --demo-sets K with K >= 2)")
    return rows


def power_table(reference_rate: float, sd_between: float, differences: Iterable[float], sets: Iterable[int],
                trials: Iterable[int], seed: int = 0, studies: int = 2000) -> list[dict[str, Any]]:
    """The power of the tests over sets for each difference, number of sets and placements per set
    (a lower rate for the other method where the reference is above 0.5, a higher one below)."""
    rng = np.random.default_rng(seed)
    rows = []
    for d in differences:
        signed = -d if reference_rate > 0.5 else d
        for k in sets:
            for n in trials:
                pw = power(reference_rate, signed, sd_between, k, n, rng, studies=studies)
                rows.append({"difference": d, "sets": k, "trials": n, "cmh": pw.cmh, "t_over_sets": pw.t_over_sets})
    return rows


def coverage_table(cases: Iterable[tuple[float, float]], designs: Iterable[tuple[int, int]], seed: int = 0,
                   studies: int = 1000) -> list[dict[str, Any]]:
    """For each (mean rate, between-set spread) and (sets, placements) design: how often the interval over
    sets and the pooled Wilson interval contain the mean rate, and their mean widths."""
    rng = np.random.default_rng(seed)
    rows = []
    for mean, sd in cases:
        for k, n in designs:
            hit = {"sets": 0, "wilson": 0}
            width = {"sets": 0.0, "wilson": 0.0}
            for _ in range(studies):
                y = rng.binomial(n, draw_set_rates(mean, sd, k, rng))
                ci = clustered_interval(y, [n] * k)
                w = wilson_interval(int(y.sum()), k * n)
                for name, (lo, hi) in (("sets", (ci.low, ci.high)), ("wilson", (w.low, w.high))):
                    hit[name] += lo <= mean <= hi
                    width[name] += hi - lo
            rows.append({"rate": mean, "sd_between": sd, "sets": k, "trials": n,
                         "coverage_sets": hit["sets"] / studies, "coverage_wilson": hit["wilson"] / studies,
                         "width_sets": width["sets"] / studies, "width_wilson": width["wilson"] / studies})
    return rows


def markdown(spread_rows: list[dict[str, Any]], power_rows: list[dict[str, Any]], reference: dict[str, Any],
             coverage_rows: list[dict[str, Any]]) -> str:
    """The three tables: the measured spread, the power of the tests, the coverage of the intervals."""
    out = ["### The spread between demonstration sets, measured", "",
           "| level | method | sets x placements | rate | per set | between-set SD |", "|---|---|---|---|---|---|"]
    for r in spread_rows:
        per = " ".join(f"{100 * x:.0f}" for x in r["per_set"])
        out.append(f"| {r['level']} | {r['method']} | {r['sets']} x {r['trials']} | {100 * r['rate']:.0f}% | {per} | "
                   f"{100 * r['sd_between']:.1f} pp |")
    out += ["", f"### Power to tell apart two methods (reference rate {100 * reference['rate']:.0f}%, between-set SD "
                f"{100 * reference['sd_between']:.1f} pp: {reference['method']} at {reference['level']}, "
                f"{reference['sets']} sets x {reference['trials']})", "",
            "| difference | sets | placements per set | CMH p < 0.05 | t over sets p < 0.05 |", "|---|---|---|---|---|"]
    for r in power_rows:
        out.append(f"| {100 * r['difference']:.0f} pp | {r['sets']} | {r['trials']} | {100 * r['cmh']:.0f}% | "
                   f"{100 * r['t_over_sets']:.0f}% |")
    out += ["", "### Coverage of the 95% intervals for the mean rate of new sets", "",
            "| rate | between-set SD | sets x placements | over sets (Korn-Graubard) | pooled Wilson | width over sets | width Wilson |",
            "|---|---|---|---|---|---|---|"]
    for r in coverage_rows:
        out.append(f"| {100 * r['rate']:.0f}% | {100 * r['sd_between']:.0f} pp | {r['sets']} x {r['trials']} | "
                   f"{100 * r['coverage_sets']:.1f}% | {100 * r['coverage_wilson']:.1f}% | {100 * r['width_sets']:.0f} pp | "
                   f"{100 * r['width_wilson']:.0f} pp |")
    return "\n".join(out) + "\n"
