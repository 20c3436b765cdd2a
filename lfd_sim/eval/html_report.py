"""``report.html``: the harness's results to look at, in one offline page.

The summary table, the plots (embedded PNG), and short videos (MP4, 320x240, rendered with EGL from
the trial's saved MuJoCo states, :mod:`lfd_sim.eval.replay`) of a sample of successes and of the first
trial of each method's each failure reason (at most :data:`MAX_FAILURE_VIDEOS`); the command that reruns
the whole run, every flag included; every trial row gives its condition, its seed and the command that
reruns it alone (``python -m lfd_sim evaluate``, into a folder beside the run's), and links its video,
states file, played plan and tool path (:func:`lfd_sim.eval.trials.played_path`) and the figure of that
path against the demonstrations, where it has them. No external script, style sheet or font: the page
opens from the disk with the network off. Videos, states, plans and figures go to ``report/`` beside it.
"""

from __future__ import annotations

import base64
import html
import shlex
from pathlib import Path
from typing import Any

from lfd_sim.core.cli import Progress, atomic_write_text
from lfd_sim.core.errors import LfdSimError
from lfd_sim.eval.report import headline, table
from lfd_sim import tasks
from lfd_sim.eval.replay import render_states
from lfd_sim.eval.trials import _demos, played_path, record_trial_states
from lfd_sim.tasks.conditions import command_args
from lfd_sim.viz.plots import plot_played_path

REPORT_FILE = "report.html"
MEDIA_DIR = "report"
DEFAULT_VIDEOS = 2  # successes with a video; each method's failure reasons get one each (capped)

_STYLE = """
body { font-family: sans-serif; margin: 1.5em; color: #222; max-width: 1200px; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.5em; text-align: left; vertical-align: top; }
th { background: #eee; }
tr.ok td.verdict { color: #176117; } tr.fail td.verdict { color: #a11; }
code { font-size: 0.85em; background: #f4f4f4; padding: 0 0.2em; }
.videos { display: flex; flex-wrap: wrap; gap: 1em; }
figure { margin: 0; } figcaption { font-size: 0.85em; max-width: 320px; }
.note { color: #555; font-style: italic; }
"""


def _key(record: dict[str, Any]) -> tuple[str, int, int]:
    return (record["method"], int(record.get("set", 0)), int(record["trial"]))


RERUN = "python -m lfd_sim evaluate"  # the console script's own entry, needing no lfd-sim on the PATH


def rerun_all(config: Any, out: Path) -> str:
    """The command that reruns the whole run: every flag that shapes a record (task, methods, trials,
    seed, demonstrations, sets, the level with every changed knob), into ``OUT_rerun`` beside it."""

    words = ["--task", config.task, "--methods", *config.methods, "--trials", str(config.trials),
             "--seed", str(config.seed), "--demos", str(config.demos)]
    if getattr(config, "demo_sets", 1) > 1:
        words += ["--demo-sets", str(config.demo_sets)]
    if getattr(config, "only_trial", None) is not None:
        words += ["--only-trial", str(config.only_trial)]
    words += command_args(config.condition)
    words += ["--out", str(Path(out).resolve().parent / f"{Path(out).resolve().name}_rerun")]
    return RERUN + " " + shlex.join(words)


def _rerun(config: Any, record: dict[str, Any], out: Path) -> str:
    """The command that runs this trial alone and exactly: its method, its demonstration set's seed (set k
    of a run is the one-set run at that seed), trial i alone, the run's level with every changed knob;
    into a folder beside the run's (``OUT/rerun/...``), whatever the working folder."""

    i = int(record["trial"])
    where = f"_set{record['set']}" if record.get("set") else ""
    words = ["--task", config.task, "--methods", record["method"], "--seed", str(record["seed"]),
             "--demos", str(config.demos), "--trials", str(i + 1), "--only-trial", str(i), *command_args(config.condition),
             "--out", str(Path(out).resolve() / "rerun" / f"{record['method'].replace(':', '_')}{where}_trial{i}")]
    return RERUN + " " + shlex.join(words)


MAX_FAILURE_VIDEOS = 12  # a cap on the failure videos: one per method and reason, the first ones met


def choose(records: list[dict[str, Any]], n_successes: int,
           max_failures: int = MAX_FAILURE_VIDEOS) -> list[dict[str, Any]]:
    """Up to ``n_successes`` successes (spread over the methods) and the first trial of each (method,
    failure reason), at most ``max_failures`` of those (taken in turn over the methods, so that each
    method's failures are filmed before any method's second reason)."""
    by_method: dict[str, list[dict[str, Any]]] = {}
    for r in records:
        if r["success"]:
            by_method.setdefault(r["method"], []).append(r)
    picked: list[dict[str, Any]] = []
    rounds = max((len(v) for v in by_method.values()), default=0)
    for i in range(rounds):
        for rs in by_method.values():
            if i < len(rs) and len(picked) < n_successes:
                picked.append(rs[i])
    firsts: dict[str, list[dict[str, Any]]] = {}
    seen: set[tuple[str, str]] = set()
    for r in records:
        if not r["success"] and (r["method"], r["failure"]) not in seen:
            seen.add((r["method"], r["failure"]))
            firsts.setdefault(r["method"], []).append(r)
    failures: list[dict[str, Any]] = []
    for i in range(max((len(v) for v in firsts.values()), default=0)):
        failures += [rs[i] for rs in firsts.values() if i < len(rs)]
    return picked + failures[:max_failures]


def render_videos(out: Path, chosen: list[dict[str, Any]], specs: dict[tuple[str, int, int], Any],
                  progress: Any = None) -> dict[tuple[str, int, int], dict[str, str]]:
    """Re-run each chosen trial saving its states, render them; key -> {"video", "states"} or {"why"}.
    ``progress(done, total, extra=)``: called after each video (default: a line on stderr)."""

    media = out / MEDIA_DIR
    media.mkdir(parents=True, exist_ok=True)
    done: dict[tuple[str, int, int], dict[str, str]] = {}
    progress = progress or Progress("videos", len(chosen))
    for i, r in enumerate(chosen, start=1):
        key = _key(r)
        where = f"_set{key[1]:02d}" if key[1] else ""
        stem = f"{r['method'].replace(':', '_').replace('/', '_')}{where}_trial{r['trial']:03d}"
        states = media / f"{stem}.npz"
        record_trial_states(specs[key], states)
        if not states.exists():
            done[key] = {"why": "the trial never reached the physics"}
            continue
        render_states(states, media / f"{stem}.mp4")
        done[key] = {"video": f"{MEDIA_DIR}/{stem}.mp4", "states": f"{MEDIA_DIR}/{stem}.npz"}
        played = played_path(states)
        if played.exists():
            done[key]["played"] = f"{MEDIA_DIR}/{played.name}"
            spec = specs[key]
            demos = _demos(tasks.get(spec.task), spec)[1]
            if demos is not None and demos.demos and demos.demos[0].tcp_pos is not None:
                plot_played_path(played, demos, media / f"{stem}_path.png",
                                 title=f"{r['method']} trial {_trial_label(r)}: {_outcome(r)}")
                done[key]["path"] = f"{MEDIA_DIR}/{stem}_path.png"
        progress(i, len(chosen), extra=f"{r['method']} trial {_trial_label(r)}")
    return done


def _condition(config: Any, spec: Any) -> str:
    """The trial's condition as its task describes it (a short readable list)."""
    if spec is None:
        return ""

    return tasks.get(config.task).describe_condition(spec.condition)


def _outcome(record: dict[str, Any]) -> str:
    return "success" if record["success"] else f"failure: {record['failure']}"


def _trial_label(record: dict[str, Any]) -> str:
    return f"{record.get('set', 0)}/{record['trial']}" if record.get("set") else str(record["trial"])


def _png(path: Path) -> str:
    return f'<img alt="{html.escape(path.stem)}" src="data:image/png;base64,{base64.b64encode(path.read_bytes()).decode()}">'


def _summary_table(summary: dict[str, Any]) -> str:
    """summary.md's table (:func:`lfd_sim.eval.report.table`, the same cells) as HTML, its footnotes below."""
    t = table(summary)
    rows = ["<tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in t.header) + "</tr>"]
    rows += ["<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in t.rows]
    rows += [f"<tr><td>{html.escape(name)}</td><td>0</td><td colspan={len(t.header) - 2}>skipped: {html.escape(why)}</td></tr>"
             for name, why in t.skipped]
    notes = "".join(f"<p class=note>[{i}] {html.escape(why)}.</p>" for i, why in enumerate(t.notes, 1))
    return f"<p>{html.escape(headline(summary))}</p><table>" + "".join(rows) + "</table>" + notes


def write_html_report(out: Path, config: Any, summary: dict[str, Any], records: list[dict[str, Any]],
                      specs: dict[tuple[str, int, int], Any], videos: int = DEFAULT_VIDEOS,
                      no_videos: str | None = None) -> Path:
    """Write ``out/report.html`` (and its videos under ``out/report/``). ``videos``: successes to film
    (each method's failure reasons get one each, at most MAX_FAILURE_VIDEOS; 0: none); ``no_videos``: why there are none (said on the page)."""
    out = Path(out)
    media: dict[tuple[str, int, int], dict[str, str]] = {}
    why = no_videos
    if why is None and videos > 0:
        try:
            media = render_videos(out, choose(records, videos), specs)
        except LfdSimError as exc:  # no OpenGL back end (RenderError), a video that cannot be written
            why = f"videos not rendered: {exc}"
    plots = [p for p in (out / "success.png", out / "failures.png", out / "placements.png") if p.exists()]
    parts = [f"<!DOCTYPE html><html lang=en><head><meta charset=utf-8><title>lfd_sim evaluation: "
             f"{html.escape(summary['task'])}</title><style>{_STYLE}</style></head><body>",
             f"<h1>Evaluation of {html.escape(summary['task'])}</h1>",
             f"<p>seed {summary['seed']}, demonstrations {html.escape(str(summary['demos']))}, "
             f"{summary['trials_per_method']} trials per method. Rerun everything: "
             f"<code>{html.escape(rerun_all(config, out))}</code></p>",
             "<h2>Summary</h2>", _summary_table(summary), "<h2>Plots</h2>"]
    parts.append("".join(_png(p) for p in plots) if plots else '<p class=note>no plots (run without --no-plots)</p>')
    parts.append("<h2>Videos</h2>")
    if media:
        figs = []
        for key, m in media.items():
            r = next(x for x in records if _key(x) == key)
            label = "success" if r["success"] else f"failure: {r['failure']}"
            body = (f'<video src="{m["video"]}" width=320 height=240 controls muted preload=metadata></video>'
                    if "video" in m else f"<p class=note>{html.escape(m['why'])}</p>")
            if "path" in m:  # the played path against the demonstrations, beside the video
                body += f'<img alt="played path" width=400 src="{m["path"]}">'
            where = f" set {key[1]}" if key[1] else ""
            figs.append(f'<figure id="video-{html.escape(key[0])}-{key[1]}-{key[2]}">{body}<figcaption>'
                        f"{html.escape(key[0])}{where} trial {key[2]}: {html.escape(label)}</figcaption></figure>")
        parts.append(f"<div class=videos>{''.join(figs)}</div>")
    else:
        parts.append(f"<p class=note>no videos: {html.escape(why or 'none asked for (--report-videos 0)')}</p>")
    parts.append("<h2>Trials</h2><table><tr><th>method</th><th>trial</th><th>result</th><th>detail</th>"
                 "<th>method's note</th><th>condition</th><th>seed</th><th>video</th><th>rerun</th></tr>")
    for r in records:
        key = _key(r)
        spec = specs.get(key)
        m = media.get(key, {})
        link = (f'<a href="{m["video"]}">video</a> <a href="{m["states"]}">states</a>' if "video" in m else "-")
        for what in ("played", "path"):  # the played plan and tool path; its figure
            if what in m:
                link += f' <a href="{m[what]}">{what}</a>'
        result = "success" if r["success"] else f"failure: {r['failure']}"
        parts.append(f"<tr class={'ok' if r['success'] else 'fail'}><td>{html.escape(r['method'])}</td><td>{_trial_label(r)}</td>"
                     f"<td class=verdict>{html.escape(result)}</td><td>{html.escape(str(r.get('detail') or ''))[:200]}</td>"
                     f"<td>{html.escape(str(r.get('method_note') or ''))[:200]}</td>"
                     f"<td>{html.escape(_condition(config, spec))}</td><td>{r['seed']}</td>"
                     f"<td>{link}</td><td><code>{html.escape(_rerun(config, r, out))}</code></td></tr>")
    parts.append("</table></body></html>\n")
    return atomic_write_text(out / REPORT_FILE, "".join(parts))
