"""One HTML page per run: the metrics table and every picture, embedded (PNG as base64).

>>> import swarmnav, swarmnav.pictures.report
>>> swarmnav.pictures.report.write_report(swarmnav.load_run("runs/paper-wall"), "runs/paper-wall/report.html")
PosixPath('runs/paper-wall/report.html')
"""
from __future__ import annotations

import base64
import html
import json
from pathlib import Path

from . import insight, plot
from .cost import check_sight

STYLE = """
body { font: 14px/1.45 system-ui, -apple-system, "Segoe UI", "DejaVu Sans", sans-serif; color: #1d1d1f;
       max-width: 1200px; margin: 0 auto; padding: 16px 24px 48px; }
h1 { font-size: 22px; margin: 0 0 2px; } h2 { font-size: 17px; margin: 28px 0 8px; border-bottom: 1px solid #ddd; }
.sub { color: #555; margin: 0 0 12px; }
.badge { display: inline-block; padding: 1px 10px; border-radius: 10px; color: #fff; font-weight: 600; font-size: 13px; }
.ok { background: #1a9850; } .bad { background: #b2182b; }
table { border-collapse: collapse; font-variant-numeric: tabular-nums; }
td, th { padding: 3px 12px 3px 0; border-bottom: 1px solid #eee; text-align: left; vertical-align: top; }
th { color: #555; font-weight: 600; }
figure { margin: 12px 0 20px; } figure img { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { color: #555; font-size: 13px; margin-top: 4px; }
.note { color: #666; } code, pre { background: #f4f4f4; border-radius: 3px; } code { padding: 0 3px; }
pre { padding: 8px; overflow-x: auto; font-size: 12px; }
nav a { margin-right: 14px; }
"""


def _png_tag(png: bytes, alt: str) -> str:
    data = base64.b64encode(png).decode("ascii")
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'


def _figure(png: bytes, alt: str, caption: str, anchor: str) -> str:
    return (f'<figure id="{anchor}">{_png_tag(png, alt)}<figcaption>{caption}</figcaption></figure>')


def _fmt(v, unit: str = "", digits: int = 2) -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.{digits}f}{unit}"
    return f"{v}{unit}"


def metrics_rows(m: dict) -> list[tuple[str, str]]:
    """(label, value) rows of the metrics table."""
    c = m.get("collisions", {})
    ttg = m.get("time_to_goal", {})
    mc = m.get("min_clearance", {})
    rows = [
        ("scenario", _fmt(m.get("scenario"))),
        ("robots", _fmt(m.get("robots"))),
        ("arrived", f"{m.get('arrived')} / {m.get('robots')}"),
        ("success", _fmt(m.get("success"))),
        ("collisions robot–robot", _fmt(c.get("robot_robot"))),
        ("collisions robot–obstacle", _fmt(c.get("robot_obstacle"))),
        ("time to goal, mean", _fmt(ttg.get("mean"), " s")),
        ("time to goal, max", _fmt(ttg.get("max"), " s")),
        ("smallest gap robot–robot", _fmt(mc.get("robot_robot"), " m", 3)),
        ("smallest gap robot–obstacle", _fmt(mc.get("robot_obstacle"), " m", 3)),
        ("steps", _fmt(m.get("steps"))),
        ("simulated time", _fmt(m.get("sim_time"), " s")),
        ("wall-clock time", _fmt(m.get("wall_time"), " s", 3)),
    ]
    for key, label in (("seed", "seed"), ("threads", "threads"), ("controller", "controller"),
                       ("interrupted", "interrupted")):
        if key in m:
            rows.append((label, _fmt(m[key])))
    known = {"scenario", "robots", "arrived", "success", "collisions", "time_to_goal", "min_clearance", "steps",
             "sim_time", "wall_time", "seed", "threads", "controller", "interrupted", "groups"}
    for key, value in m.items():
        if key not in known and not isinstance(value, (dict, list)):
            rows.append((key.replace("_", " "), _fmt(value)))
    return rows


def report_html(result, *, run_dir=None, out_dir=None, snapshots: int = 6, sight: bool = True) -> str:
    """The report page as a string (every picture rendered now and embedded)."""
    m = result.metrics
    s = result.scenario
    parts = [f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
             f"<meta name='viewport' content='width=device-width, initial-scale=1'>"
             f"<title>swarmnav report: {html.escape(s.name)}</title><style>{STYLE}</style></head><body>"]
    ok = bool(m.get("success"))
    parts.append(f"<h1>{html.escape(s.name)} <span class='badge {'ok' if ok else 'bad'}'>"
                 f"{'success' if ok else 'no success'}</span></h1>")
    if s.description:
        parts.append(f"<p class='sub'>{html.escape(s.description)}</p>")
    has_intro = result.introspection is not None
    links = ["<a href='#metrics'>metrics</a>", "<a href='#fig4'>paths</a>", "<a href='#snapshots'>snapshots</a>"]
    if has_intro:
        links += ["<a href='#events'>events</a>", "<a href='#forces'>forces</a>"]
    links.append("<a href='#swarm'>swarm curves</a>")
    beside = Path(out_dir) if out_dir is not None else None
    extras = []
    if beside is not None:
        for name, what in (("replay.html", "interactive replay"), ("animation.gif", "animation (GIF)"),
                           ("animation.mp4", "animation (MP4)")):
            if (beside / name).is_file():
                extras.append(f"<a href='{name}'>{what}</a>")
    parts.append("<nav>" + " ".join(links + extras) + "</nav>")

    parts.append("<h2 id='metrics'>Metrics</h2><table>")
    for label, value in metrics_rows(m):
        parts.append(f"<tr><th>{html.escape(label)}</th><td>{html.escape(value)}</td></tr>")
    parts.append("</table>")
    groups = m.get("groups") or []
    if len(groups) > 1:
        parts.append("<h3>Groups</h3><table><tr><th>group</th><th>robots</th><th>arrived</th></tr>")
        for g in groups:
            parts.append(f"<tr><td>{html.escape(str(g.get('name')))}</td><td>{html.escape(str(g.get('robots')))}</td>"
                         f"<td>{html.escape(str(g.get('arrived')))}</td></tr>")
        parts.append("</table>")

    if sight:  # every picture of the page at once, before the first is drawn
        check_sight(result, plot.snapshot_frames(result, 4 if result.positions.shape[1] <= 50 else 2)
                    + plot.snapshot_frames(result, snapshots, include_ends=True), how_to_skip=plot.NO_SIGHT)
    parts.append("<h2>Paths</h2>")
    parts.append(_figure(plot.figure_png(plot.trajectories_figure(result, sight=sight)), "paths",
                         "Every robot's path in its own colour (numbers: robot index at its start), the robots "
                         "at a few intermediate times with the lines of sight between robots that see each other, "
                         "the target and goal circle, collisions as red crosses (the paper's Fig. 4).", "fig4"))
    parts.append(_figure(plot.figure_png(plot.snapshots(result, snapshots, sight=sight)), "snapshots",
                         f"{snapshots} consecutive moments with the path since the previous one and the lines of "
                         "sight (the paper's Figs. 5–7).", "snapshots"))

    parts.append("<h2>Inside the controller</h2>")
    if has_intro:
        plt = plot._pyplot()
        fig, ax = plt.subplots(figsize=(10, max(2.6, 0.8 + 0.22 * min(result.positions.shape[1], 60))), dpi=110,
                               layout="constrained")
        insight.event_timeline(result, ax)
        parts.append(_figure(plot.figure_png(fig), "event timeline",
                             "The priority event active for each robot over time; ticks mark arrivals.", "events"))
        fig, axes = plt.subplots(2, 1, figsize=(10, 6.0), dpi=110, sharex=True, layout="constrained",
                                 gridspec_kw={"height_ratios": [3.2, 2.4]})
        insight.force_terms(result, axes[0])
        axes[0].set_xlabel("")
        insight.weights(result, axes[1])
        parts.append(_figure(plot.figure_png(fig), "force terms",
                             "Magnitudes of the weighted terms of eq. 1 (u = α·target + β·group + γ·obstacle − "
                             "δ·damping) and the weights the priority system chose, over the robots not yet "
                             "arrived.", "forces"))
    else:
        parts.append(f"<p class='note'>{html.escape(insight.NOT_RECORDED[0].upper() + insight.NOT_RECORDED[1:])}"
                     " to see the active events, the weights α β γ δ and the force terms here.</p>")
    if sight:
        plt = plot._pyplot()
        fig, axes = plt.subplots(3, 1, figsize=(10, 6.2), dpi=110, sharex=True, layout="constrained")
        insight.plot_swarm_curves(result, axes)
        parts.append(_figure(plot.figure_png(fig), "swarm curves",
                             "Robots arrived, the smallest surface-to-surface gaps, and the number of connected "
                             "groups in the line-of-sight graph (the paper's partial fragmentation).", "swarm"))
    else:
        parts.append("<p class='note'>Swarm curves left out with the lines of sight (--no-sight).</p>")

    parts.append("<h2>Scenario</h2><details><summary>the exact scenario that ran</summary><pre>"
                 + html.escape(json.dumps(s.to_dict(), indent=2)) + "</pre></details>")
    if run_dir is not None:
        parts.append(f"<p class='note'>Run directory: <code>{html.escape(Path(run_dir).name)}</code>. "
                     "Made by <code>swarmnav report</code>.</p>")
    parts.append("</body></html>")
    return "\n".join(parts)


def write_report(result, path, *, run_dir=None, snapshots: int = 6, sight: bool = True) -> Path:
    """Writes the report page to ``path`` atomically and returns the path."""
    from ..atomic import write_bytes

    path = Path(path)
    write_bytes(path, report_html(result, run_dir=run_dir, out_dir=path.parent, snapshots=snapshots, sight=sight).encode("utf-8"))
    return path


__all__ = ["metrics_rows", "report_html", "write_report"]
