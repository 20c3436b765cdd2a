"""Which factor breaks a method: success at the named levels, and against each factor of a level alone.

A *factor* is a group of knobs of :mod:`lfd_sim.tasks.conditions` that belong together (the teacher,
the perception error, the arm's calibration, its dynamics, the objects); its points are the nominal
level with that group set to the values of ``realistic``, of ``hard`` and beyond, every other knob
nominal. ``levels`` is the three named levels themselves (the discrimination table). Each point is one
harness evaluation (:func:`lfd_sim.eval.harness.evaluate`) in a folder of its own, named by its level
(so the nominal point is run once for every factor, and a rerun resumes what is on file).

The points are built from the levels' own values (:data:`~lfd_sim.tasks.conditions.REALISTIC`,
:data:`~lfd_sim.tasks.conditions.HARD`): nothing here is tuned, a changed level changes its factors.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from lfd_sim.core.errors import InputError
from lfd_sim.stats.clustered import interval_cell
from lfd_sim.tasks.conditions import HARD, KNOBS, REALISTIC, TEACHERS, Level, level
from lfd_sim.data.demofile import load_demonstrations
from lfd_sim.eval.harness import EvalConfig, demos_file, evaluate

# the knobs of each factor (every knob of a level belongs to exactly one)
GROUPS: dict[str, tuple[str, ...]] = {
    "teacher": ("teacher",),
    "perception": ("perception_sigma_m",),
    "calibration": ("link_length_sigma_m", "joint_zero_sigma_deg"),
    "dynamics": ("gravcomp",),
    "objects": ("bin_yaw_max_deg", "bin_size_rel", "cup_size_rel", "cup_mass_rel", "friction_rel"),
}


@dataclass(frozen=True)
class Point:
    """One setting of a factor: its label on the plot, the level it is played under."""

    label: str
    condition: Level


def _set(lv: Level, knobs: tuple[str, ...], scale: float = 1.0) -> tuple[str, ...]:
    """``--set`` items giving ``knobs`` the values of ``lv`` (times ``scale``, clipped to a knob's range)."""
    items = []
    for k in knobs:
        v = getattr(lv, k)
        if k == "gravcomp":
            items.append(f"{k}={v:g}")
        elif float(v) != 0.0:
            lo, hi = KNOBS[k]
            items.append(f"{k}={min(hi, max(lo, float(v) * scale)):g}")
    return tuple(items)


def factor_points(name: str) -> tuple[Point, ...]:
    """The points of factor ``name`` (``levels`` or one of :data:`GROUPS`), nominal first."""
    nominal = Point("nominal", level("nominal"))
    if name == "levels":
        return nominal, Point("realistic", level("realistic")), Point("hard", level("hard"))
    if name not in GROUPS:
        raise InputError(f"factor {name!r}: expected one of {['levels', *GROUPS]}")
    if name == "teacher":
        return (Point("proficient (nominal)", nominal.condition), *(Point(t, level("nominal", (f"teacher={t}",))) for t in TEACHERS if t != "proficient"))
    knobs = GROUPS[name]
    settings = [("as realistic", _set(REALISTIC, knobs)), ("as hard", _set(HARD, knobs))]
    if name in ("perception", "calibration"):  # beyond hard: where does the method give out?
        settings.append(("2x hard", _set(HARD, knobs, 2.0)))
    points = [nominal]
    for tag, items in settings:
        lv = level("nominal", items)
        desc = ", ".join(_UNITS[k](getattr(lv, k)) for k in knobs if k in _UNITS)
        points.append(Point(f"{tag} ({desc})" if desc else tag, lv))
    return tuple(points)


_UNITS: dict[str, Callable[[float], str]] = {  # how a point's value reads on a plot
    "perception_sigma_m": lambda v: f"{1e3 * v:g} mm",
    "link_length_sigma_m": lambda v: f"{1e3 * v:g} mm",
    "joint_zero_sigma_deg": lambda v: f"{v:g} deg",
    "gravcomp": lambda v: f"gravcomp {v:g}",
}


FACTORS = ("levels", *GROUPS)


def point_dir(out: Path, lv: Level) -> Path:
    """The evaluation folder of a point: its level's name, made safe for a file system."""
    return out / lv.name.replace("+", "__").replace("=", "-")


def run_factors(task: str, factors: list[str], methods: list[str], out: Path, trials: int = 50, seed: int = 0,
                demos: int = 4, workers: int = 2, resume: bool = True,
                log: Callable[[str], None] = print, demo_sets: int = 1) -> dict[str, Any]:
    """Evaluate ``methods`` at every point of ``factors``; return {factor: [point results]} (JSON-ready).

    A point's result: label, its level (every knob), the harness's per-method summary (successes, n,
    rate, Wilson 95%, the rates per demonstration set and the interval over sets, failures), McNemar,
    and with several sets Cochran-Mantel-Haenszel and the t-test over sets, against ``full`` and, where
    the teacher recorded its own demonstrations, the teacher's tries and discards (summed over the sets).
    ``trials``: placements per demonstration set; ``demo_sets``: sets per point (the same at every point).
    """

    plan = {f: factor_points(f) for f in factors}
    unique: dict[str, Level] = {}
    for points in plan.values():
        for p in points:
            unique.setdefault(p.condition.name, p.condition)
    summaries: dict[str, dict[str, Any]] = {}
    for i, (name, lv) in enumerate(unique.items(), start=1):
        log(f"[factors] point {i}/{len(unique)}: {name}")
        config = EvalConfig(task=task, methods=tuple(methods), trials=trials, seed=seed, demos=demos,
                            workers=workers, condition=lv, demo_sets=demo_sets)
        folder = point_dir(out, lv)
        result = evaluate(config, folder, resume=resume and (folder / "run.json").exists(), plots=False,
                          log=log, report_videos=0)
        summaries[name] = {**result.summary, "teacher": _teacher(folder, demo_sets)}
    return {f: [point_result(p, summaries[p.condition.name]) for p in points] for f, points in plan.items()}


def _teacher(folder: Path, demo_sets: int = 1) -> dict[str, Any] | None:
    """The profiled teacher's record of the point's demonstrations (tries, discards, summed over the
    demonstration sets), None if proficient."""

    found = []
    for k in range(demo_sets):
        path = folder / demos_file(k)
        if path.exists():
            t = load_demonstrations(path).teacher
            if t:
                found.append(t)
    if not found:
        return None
    attempts = sum(int(t["attempts"]) for t in found)
    discarded = sum(len(t["discarded"]) for t in found)
    return {"profile": found[0]["profile"], "attempts": attempts, "discarded": discarded,
            "success_rate": (attempts - discarded) / attempts if attempts else float("nan"), "sets": len(found)}


def point_result(point: Point, summary: dict[str, Any]) -> dict[str, Any]:
    keep = ("successes", "n", "rate", "wilson95", "interval95", "per_set", "per_set_n", "sets", "failures")
    return {"label": point.label, "condition": point.condition.to_dict(),
            "demo_sets": summary.get("demo_sets", 1), "set_seeds": summary.get("set_seeds"),
            "methods": {m: {k: s[k] for k in keep if k in s} for m, s in summary["methods"].items()},
            "method_order": list(summary["methods"]),  # as asked for (the JSON file sorts the keys above)
            "mcnemar_vs_full": {m: c["mcnemar_exact_p"] for m, c in summary["vs_full"].items()},
            "cmh_vs_full": {m: c["cmh_p"] for m, c in summary["vs_full"].items() if "cmh_p" in c},
            "t_over_sets_vs_full": {m: c["t_p_over_sets"] for m, c in summary["vs_full"].items() if "t_p_over_sets" in c},
            "versions": summary.get("versions"),
            "teacher": summary.get("teacher")}


def markdown(results: dict[str, Any]) -> str:
    """One table per factor: a row per method, a column per point (successes/n and the 95% interval:
    over demonstration sets where a point has several, else Wilson's; at the levels also the p-value
    against full: Cochran-Mantel-Haenszel stratified by set where there are sets, else McNemar's)."""
    lines = []
    for factor, points in results.items():
        methods = list(points[0].get("method_order") or points[0]["methods"])
        lines += [f"### {factor}", "", "| method | " + " | ".join(p["label"] for p in points) + " |",
                  "|---" * (len(points) + 1) + "|"]
        for m in methods:
            cells = []
            for p in points:
                s = p["methods"].get(m)
                if s is None or not s["n"]:
                    cells.append("-")
                    continue
                cell = f"{s['successes']}/{s['n']} ({interval_cell(s)})"
                pv = (p.get("cmh_vs_full") or p["mcnemar_vs_full"]).get(m)
                if factor == "levels" and pv is not None:
                    cell += f", p={pv:.2g}"
                if factor == "levels" and s.get("sets", 1) > 1:
                    cell += "; sets " + " ".join(f"{100 * r:.0f}" for r in s["per_set"])
                cells.append(cell)
            lines.append(f"| {m} | " + " | ".join(cells) + " |")
        teachers = [f"{p['label']}: {p['teacher']['attempts'] - p['teacher']['discarded']}/{p['teacher']['attempts']}"
                    for p in points if p.get("teacher")]
        if teachers:
            lines += ["", "Teacher's demonstrations kept of its tries: " + ", ".join(teachers) + "."]
        lines.append("")
    return "\n".join(lines)
