"""A self-contained HTML report of one or several ``eval`` runs.

:func:`write_report` reads each run directory (``summary.json`` or ``episodes.jsonl``) and
writes one ``report.html`` that needs no network when viewed: no scripts, one inline SVG plot
(matplotlib), thumbnails as ``data:`` PNG URIs. It holds

* the summary table with 95% intervals (``mean [low, high]``), per-kind and failure tables;
* a plot of success rate and SPL per episode kind across the runs;
* per run, one row per episode, failed episodes first: a thumbnail of the trajectory over the
  plan of the house (walls, targets, start, end, the object stopped at:
  :mod:`openfmnav.viz.report_plan`; a click opens a larger, labelled map in a CSS-only
  lightbox), or, outside the simulator, over a 1 m grid; instruction, proposals, frontier
  decisions, result, and a link to the episode's video when ``DIR/videos/<episode_id>.mp4``
  (or ``.gif``) exists (``eval`` writes none; put one there and the report links it);
* for a run of goal sequences, the sequence tables (per goal, goals 2 and later, seen before
  vs never seen, per position: :mod:`openfmnav.eval.sequence_summary`), and the goals grouped
  per sequence in their order, each row saying whether its target was seen before.
"""

from __future__ import annotations

import base64
import html
import io
import math
import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from openfmnav.eval.summary import (
    FAILURE_NAMES,
    KIND_NAMES,
    run_name,
    summary_cells,
    wilson_interval,
)
from openfmnav.extras import require
from openfmnav.viz.map import START, TRAJECTORY
from openfmnav.viz.report_plan import HouseCache, legend_html, plan_picture
from openfmnav.viz.video import area_phrase

CSS = """
body { font-family: system-ui, sans-serif; margin: 1.5em; color: #222; }
table { border-collapse: collapse; margin: 0.6em 0 1.4em; }
th, td { border: 1px solid #bbb; padding: 3px 7px; vertical-align: top; }
th { background: #eee; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
tr.fail td { background: #fff4f4; }
tr.ok td { background: #f4fff4; }
td.small { font-size: 0.85em; max-width: 34em; }
img.thumb { width: 140px; height: 140px; image-rendering: pixelated; border: 1px solid #ccc; }
img.thumb.plan { width: auto; height: auto; image-rendering: auto; }
a.plan { cursor: zoom-in; }
p.legend { font-size: 0.85em; line-height: 1.8; }
span.key { white-space: nowrap; margin-right: 1em; }
span.sw { display: inline-block; width: 14px; height: 11px; margin-right: 4px;
  vertical-align: middle; border: 1px solid #999; text-align: center; font-size: 11px; }
div.lightbox { display: none; position: fixed; inset: 0; z-index: 10;
  background: rgba(0, 0, 0, 0.72); align-items: center; justify-content: center; }
div.lightbox:target { display: flex; }
div.lightbox a.shut { position: absolute; inset: 0; }
div.lightbox figure { position: relative; margin: 0; padding: 10px 12px; background: #fff;
  max-width: 96vw; max-height: 96vh; overflow: auto; }
div.lightbox img { display: block; max-width: 100%; }
div.lightbox figcaption { max-width: 760px; font-size: 0.9em; }
div.lightbox figcaption p.legend { margin: 0.3em 0 0; }
"""


def _e(x: Any) -> str:
    return html.escape(str(x))


def _png_data_uri(img: np.ndarray) -> str:
    """``data:`` URI of an RGB picture as a 256-colour PNG.

    The plans are flat colours plus anti-aliased edges: a median-cut palette without dithering
    keeps them (mean error < 0.1 of 255) at a seventh of the size of a true-colour PNG (15 kB
    instead of 105 kB for a 760 px map), which matters in a report of hundreds of episodes.
    """
    from PIL import Image

    pal = Image.fromarray(np.ascontiguousarray(img, np.uint8), "RGB").quantize(
        256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
    )
    buf = io.BytesIO()
    pal.save(buf, "PNG", optimize=True)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def trajectory_thumbnail(record: Mapping[str, Any], size_px: int = 140) -> np.ndarray:
    """(size, size, 3) uint8 picture of the record's trajectory, north up, 1 m grid lines."""
    img = np.full((size_px, size_px, 3), 255, np.uint8)
    traj = np.asarray([p[:2] for p in record.get("trajectory") or []], float).reshape(-1, 2)
    if len(traj) == 0:
        cv2.putText(img, "no steps", (30, 75), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1)
        return img
    lo, hi = traj.min(0), traj.max(0)
    span = max(2.0, float((hi - lo).max())) * 1.15
    mid = (lo + hi) / 2
    s = size_px / span

    def px(x: float, y: float) -> tuple[int, int]:
        return int(round((x - mid[0]) * s + size_px / 2)), int(
            round(size_px / 2 - (y - mid[1]) * s)
        )

    for g in range(math.floor(mid[0] - span / 2), math.ceil(mid[0] + span / 2) + 1):
        x = px(g, 0)[0]
        cv2.line(img, (x, 0), (x, size_px), (235, 235, 235), 1)
    for g in range(math.floor(mid[1] - span / 2), math.ceil(mid[1] + span / 2) + 1):
        y = px(0, g)[1]
        cv2.line(img, (0, y), (size_px, y), (235, 235, 235), 1)
    pts = np.array([px(*p) for p in traj], np.int32)
    cv2.polylines(img, [pts], False, TRAJECTORY, 2, cv2.LINE_AA)
    for t in record.get("collision_steps") or []:
        if 0 <= t < len(pts):
            cv2.drawMarker(img, tuple(int(v) for v in pts[t]), (220, 0, 0), cv2.MARKER_CROSS, 7, 1)
    x0, y0 = (int(v) for v in pts[0])
    cv2.rectangle(img, (x0 - 4, y0 - 4), (x0 + 4, y0 + 4), START, -1)
    cv2.rectangle(img, (x0 - 4, y0 - 4), (x0 + 4, y0 + 4), (0, 0, 0), 1)
    cv2.circle(img, tuple(int(v) for v in pts[-1]), 4, TRAJECTORY, -1, cv2.LINE_AA)
    return img


def kind_plot_svg(runs: Sequence[tuple[str, Mapping[str, Any]]]) -> str:
    """Inline SVG: success rate (%) and SPL per episode kind, one bar per run."""
    matplotlib = require("matplotlib", "viz")
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    kinds = [k for k in KIND_NAMES if any(k in (s.get("by_kind") or {}) for _, s in runs)]
    kinds += sorted({k for _, s in runs for k in (s.get("by_kind") or {})} - set(kinds))
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.2))
    width = 0.8 / max(1, len(runs))
    x = np.arange(len(kinds))
    for j, (name, s) in enumerate(runs):
        bk = s.get("by_kind") or {}
        sr = [100 * bk[k]["success"] if k in bk else 0.0 for k in kinds]
        spl = [bk[k]["spl"] if k in bk else 0.0 for k in kinds]
        axes[0].bar(x + j * width, sr, width, label=name)
        axes[1].bar(x + j * width, spl, width, label=name)
    for ax, title, top in ((axes[0], "success rate (%)", 100), (axes[1], "SPL", 1)):
        ax.set_xticks(x + width * (len(runs) - 1) / 2, [KIND_NAMES.get(k, k) for k in kinds])
        ax.set_title(title)
        ax.set_ylim(0, top)
    axes[1].legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    buf = io.StringIO()
    fig.savefig(buf, format="svg")
    plt.close(fig)
    svg = buf.getvalue()
    return svg[svg.index("<svg") :]


def _summary_tables(runs: Sequence[tuple[str, Mapping[str, Any]]]) -> str:
    head = (
        "<tr><th>run</th><th>episodes</th><th>SR % [95% CI]</th><th>SR within 1 m %</th>"
        "<th>SPL [95% CI]</th><th>SoftSPL [95% CI]</th><th>distance to target m [95% CI]</th>"
        "<th>LLM calls / episode</th><th>Reasoner calls / paper schedule</th></tr>"
    )
    rows = []
    for name, s in runs:
        cells = summary_cells(s)
        rows.append(
            f"<tr><td>{_e(name)}</td>" + "".join(f'<td class="num">{_e(c)}</td>' for c in cells)
        )
    main = f'<table id="summary">{head}{"".join(r + "</tr>" for r in rows)}</table>'

    kinds = [k for k in KIND_NAMES if any(k in (s.get("by_kind") or {}) for _, s in runs)]
    kinds += sorted({k for _, s in runs for k in (s.get("by_kind") or {})} - set(kinds))
    kh = "".join(
        f"<th>{_e(KIND_NAMES.get(k, k))} n</th><th>{_e(KIND_NAMES.get(k, k))} SR % [95% CI]</th>"
        f"<th>{_e(KIND_NAMES.get(k, k))} SPL</th>"
        for k in kinds
    )
    krows = []
    for name, s in runs:
        bk = s.get("by_kind") or {}
        cells = []
        for k in kinds:
            e = bk.get(k)
            if not e:
                cells += ["0", "-", "-"]
                continue
            n = int(e["n"])
            lo, hi = wilson_interval(round(e["success"] * n), n)
            cells += [
                str(n),
                f"{100 * e['success']:.1f} [{100 * lo:.1f}, {100 * hi:.1f}]",
                f"{e['spl']:.3f}",
            ]
        krows.append(
            f"<tr><td>{_e(name)}</td>"
            + "".join(f'<td class="num">{_e(c)}</td>' for c in cells)
            + "</tr>"
        )
    per_kind = f'<table id="by-kind"><tr><th>run</th>{kh}</tr>{"".join(krows)}</table>'

    fh = "".join(f"<th>{_e(v)}</th>" for v in FAILURE_NAMES.values())
    frows = []
    for name, s in runs:
        f = s.get("failures") or {}
        frows.append(
            f"<tr><td>{_e(name)}</td>"
            + "".join(f'<td class="num">{int(f.get(k, 0))}</td>' for k in FAILURE_NAMES)
            + "</tr>"
        )
    failures = f'<table id="failures"><tr><th>run</th>{fh}</tr>{"".join(frows)}</table>'
    return (
        "<h2>Summary</h2>" + main + "<h2>Per episode kind</h2>" + per_kind
        + "<h2>Failure categories (episodes)</h2>" + failures + _sequence_tables(runs)
    )  # fmt: skip


def _html_table(table_id: str, lines: Sequence[Sequence[str]]) -> str:
    head = "".join(f"<th>{_e(c)}</th>" for c in lines[0])
    body = "".join(
        f"<tr><td>{_e(row[0])}</td>" + "".join(f'<td class="num">{_e(c)}</td>' for c in row[1:])
        + "</tr>"
        for row in lines[1:]
    )  # fmt: skip
    return f'<table id="{table_id}"><tr>{head}</tr>{body}</table>'


def _sequence_tables(runs: Sequence[tuple[str, Mapping[str, Any]]]) -> str:
    """The sequence tables (none unless a run is of goal sequences)."""
    from openfmnav.eval.sequence_summary import (
        SEQUENCE_HEADER,
        position_cells,
        position_header,
        sequence_rows,
    )

    if not any(isinstance(s.get("sequence"), Mapping) for _, s in runs):
        return ""
    main = [list(SEQUENCE_HEADER)] + [[n, *sequence_rows(s)] for n, s in runs]
    head = position_header(runs)
    pos = [head] + [[n, *position_cells(s, len(head) - 1)] for n, s in runs]
    return (
        "<h2>Goal sequences (per goal)</h2><p>SPL from where the goal before ended; seen "
        "before: a target of the goal was in view within 3 m during an earlier goal of its "
        "sequence (simulator truth); path / shortest over the successful goals.</p>"
        + _html_table("sequences", main)
        + "<h2>Per position in the sequence (SR % / SPL (goals))</h2>"
        + _html_table("by-position", pos)
    )


def _decisions_text(agent: Mapping[str, Any], limit: int = 4) -> str:
    decs = agent.get("decisions") or []
    if not decs:
        return "-"
    parts = []
    for d in decs[:limit]:
        fr = d.get("frontiers") or []
        c = d.get("chosen")
        if isinstance(c, int) and 0 <= c < len(fr):
            parts.append(
                f"step {d.get('step')}: {area_phrase(fr[c])} ({fr[c]['score']:.2f}, of {len(fr)})"
            )
    more = f" (+{len(decs) - limit} more)" if len(decs) > limit else ""
    return "; ".join(parts) + more


def _video_href(run_dir: Path, eid: str, out_dir: Path) -> str | None:
    """Link to ``run_dir/videos/<eid>.mp4`` (or ``.gif``) relative to the report, if it exists."""
    for ext in (".mp4", ".gif"):
        path = run_dir / "videos" / f"{eid}{ext}"
        if path.is_file():
            rel = os.path.relpath(path.resolve(), out_dir.resolve())
            return Path(rel).as_posix()
    return None


def _thumbnail_cell(
    r: Mapping[str, Any], houses: HouseCache, anchor: str, row_id: str
) -> tuple[str, str]:
    """The trajectory cell (plan thumbnail and its lightbox, or the grid drawing) and the
    phrase naming the object stopped at ("" when none)."""
    eid = _e(r.get("episode_id"))
    plan = houses.get(r)
    if plan is None:
        src = _png_data_uri(trajectory_thumbnail(r))
        return f'<td><img class="thumb" alt="trajectory of {eid}" src="{src}"></td>', ""
    house, nav = plan
    thumb, _, stop_text = plan_picture(r, house, nav, longest_px=240)
    large, _, _ = plan_picture(r, house, nav, longest_px=760, labels=True)
    caption = (
        f"<b>{eid}</b> in {_e(house.scene_id)}: {_e(r.get('instruction', ''))}<br>"
        f"{_e(_result_text(r))}" + (f"; {_e(stop_text)}" if stop_text else "") + legend_html()
    )
    return (
        f'<td><a class="plan" href="#{anchor}" title="click for the larger map">'
        f'<img class="thumb plan" alt="trajectory of {eid} over the plan of '
        f'{_e(house.scene_id)}" src="{_png_data_uri(thumb)}"></a>'
        f'<div class="lightbox" id="{anchor}"><a class="shut" href="#{row_id}" '
        f'aria-label="close"></a><figure><a href="#{row_id}">close</a>'
        f'<img class="map" alt="map of {eid}" src="{_png_data_uri(large)}">'
        f"<figcaption>{caption}</figcaption></figure></div></td>",
        stop_text,
    )


def _failed(r: Mapping[str, Any]) -> bool:
    return not ((r.get("metrics") or {}).get("success") or 0) > 0.5


def _result_text(r: Mapping[str, Any]) -> str:
    if not _failed(r):
        text = "success"
    else:
        text = f"failed: {FAILURE_NAMES.get(str(r.get('failure')), r.get('failure'))}"
    if r.get("status") != "ok":
        text += f" ({r.get('error')})"
    return text


def _episode_rows(
    run_dir: Path,
    records: Sequence[Mapping[str, Any]],
    *,
    out_dir: Path,
    houses: HouseCache,
    run_no: int,
) -> str:
    order = sorted(records, key=lambda r: (not _failed(r), str(r.get("episode_id"))))
    rows = [_episode_row(run_dir, r, out_dir=out_dir, houses=houses, run_no=run_no) for r in order]
    return f'<table class="episodes">{EPISODE_HEAD}{"".join(rows)}</table>'


def _sequence_text(r: Mapping[str, Any]) -> str:
    """``goal 2 of 7; target seen before; map kept`` for a sequence goal, else ""."""
    if r.get("sequence_id") is None:
        return ""
    seen_before = r.get("seen_before")
    seen = "not run" if seen_before is None else "target seen before"
    if seen_before is False:
        seen = "target never seen before"
    kept = "map kept" if r.get("memory") else "empty map"
    return f"goal {int(r.get('goal_index') or 0) + 1} of {r.get('n_goals')}; {seen}; {kept}"


def _sequence_rows(
    run_dir: Path,
    records: Sequence[Mapping[str, Any]],
    *,
    out_dir: Path,
    houses: HouseCache,
    run_no: int,
) -> str:
    """The goals of a sequence run, grouped per sequence (in id order), goals in their order."""
    groups: dict[str, list[Mapping[str, Any]]] = {}
    for r in records:
        groups.setdefault(str(r.get("sequence_id")), []).append(r)
    rows = []
    for sid in sorted(groups):
        goals = sorted(groups[sid], key=lambda r: int(r.get("goal_index") or 0))
        ok = sum(1 for r in goals if not _failed(r))
        spl = sum(float((r.get("metrics") or {}).get("spl") or 0) for r in goals) / len(goals)
        rows.append(
            f'<tr class="seq"><th colspan="7">sequence {_e(sid)} in '
            f"{_e(goals[0].get('scene_id'))}: {ok} of {len(goals)} goals succeeded, mean SPL "
            f"{spl:.3f}</th></tr>"
        )
        rows += [
            _episode_row(run_dir, r, out_dir=out_dir, houses=houses, run_no=run_no) for r in goals
        ]
    return f'<table class="episodes">{EPISODE_HEAD}{"".join(rows)}</table>'


EPISODE_HEAD = (
    "<tr><th>trajectory (click: larger map)</th><th>episode</th><th>instruction</th>"
    "<th>proposals</th><th>frontier decisions (chosen area, score, of how many)</th>"
    "<th>result</th><th>video</th></tr>"
)


def _episode_row(
    run_dir: Path, r: Mapping[str, Any], *, out_dir: Path, houses: HouseCache, run_no: int
) -> str:
    """One episode's (or sequence goal's) row of the episode table."""
    eid = str(r.get("episode_id"))
    slug = re.sub(r"[^A-Za-z0-9_-]", "_", eid)
    row_id, anchor = f"ep-{run_no}-{slug}", f"map-{run_no}-{slug}"
    agent = r.get("agent") or {}
    props = ", ".join(str(p.get("text", p)) for p in agent.get("proposals") or []) or "-"
    m = r.get("metrics") or {}
    video = _video_href(run_dir, eid, out_dir)
    link = f'<a href="{_e(video)}">video</a>' if video else "no video"
    cell, stop_text = _thumbnail_cell(r, houses, anchor, row_id)
    dist = m.get("distance_to_goal_m")
    seq = _sequence_text(r)
    return (
        f'<tr class="{"fail" if _failed(r) else "ok"}" id="{row_id}">{cell}'
        f"<td>{_e(eid)}<br>{_e(r.get('kind', ''))}" + (f"<br>{_e(seq)}" if seq else "") + "</td>"
        f"<td class=small>{_e(r.get('instruction', ''))}</td>"
        f"<td class=small>{_e(props)}</td>"
        f"<td class=small>{_e(_decisions_text(agent))}</td>"
        f"<td class=small>{_e(_result_text(r))}<br>{int(r.get('steps') or 0)} steps, SPL "
        f"{float(m.get('spl') or 0):.3f}"
        + (f", distance to target {float(dist):.2f} m" if dist is not None else "")
        + (f"<br>{_e(stop_text)}" if stop_text else "")
        + f"</td><td>{link}</td></tr>"
    )


def write_report(dirs: Sequence[str | Path], out: str | Path | None = None) -> Path:
    """Write the HTML report of the eval runs in ``dirs``; returns its path.

    Parameters
    ----------
    dirs : sequence of path
        ``eval`` output directories (with ``episodes.jsonl``).
    out : path, optional
        Default ``dirs[0]/report.html``. Video links are relative to each run directory, so
        they work when the report sits in (or beside) it.

    Raises
    ------
    FileNotFoundError
        If a directory is not an eval run.
    """
    from openfmnav.eval.records import read_records
    from openfmnav.eval.runner import load_summary

    if not dirs:
        raise ValueError("no run directories given")
    paths = [Path(d) for d in dirs]
    out_path = Path(out) if out is not None else paths[0] / "report.html"
    runs: list[tuple[str, Mapping[str, Any]]] = []
    sections = []
    houses = HouseCache()  # one generation per house, shared by all runs of the report
    for run_no, d in enumerate(paths):
        s = load_summary(d)
        name = f"{run_name(s)} ({d.name})"
        runs.append((name, s))
        recs_file = d / "episodes.jsonl"
        recs = read_records(recs_file) if recs_file.exists() else []
        latest: dict[str, Mapping[str, Any]] = {str(r["episode_id"]): r for r in recs}
        grouped = "sequence" in s
        rows = _sequence_rows if grouped else _episode_rows
        how = "goals grouped per sequence, in order" if grouped else "failed first"
        sections.append(
            f"<h2>Episodes of {_e(name)}: {len(latest)} ({how})</h2>"
            + legend_html()
            + rows(d, list(latest.values()), out_dir=out_path.parent, houses=houses, run_no=run_no)
        )
    body = (
        "<h1>openfmnav evaluation report</h1>"
        f"<p>Runs: {_e(', '.join(n for n, _ in runs))}. Intervals are 95% (Wilson for rates, "
        "Student-t for means), written <i>mean [low, high]</i>.</p>"
        + _summary_tables(runs)
        + "<h2>Success and SPL per episode kind</h2>"
        + f'<div id="kind-plot">{kind_plot_svg(runs)}</div>'
        + "<h2>Episodes</h2><p>Each thumbnail is the agent's path (from the record, not its "
        "map) over the plan of the house, regenerated from its seed; click it for a larger, "
        "labelled map. The object stopped at is the one nearest the agent's last object goal, "
        "else nearest the stop point. Episodes outside the simulator are drawn over a grid "
        "with lines 1 m apart.</p>" + "".join(sections)
    )
    page = (
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
        "<title>openfmnav report</title>"
        f"<style>{CSS}</style></head><body>{body}</body></html>"
    )
    out_path.parent.mkdir(parents=True, exist_ok=True)
    out_path.write_text(page, encoding="utf-8")
    return out_path
