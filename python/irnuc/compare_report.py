# SPDX-License-Identifier: Apache-2.0
"""Figures and an HTML page for an `irnuc compare --report DIR` run (reads DIR/metrics.csv,
DIR/summary.json and the captured frames DIR/frames/*.npy; writes DIR/compare_*.png,
DIR/side_*.png (raw | each method at the shown frames), DIR/correction_maps.png and
DIR/index.html with the verdict of DIR/verdict.json, each under a temporary name renamed into place).

Usage: /usr/bin/python3 -m irnuc.compare_report DIR
"""
import html
import json
import os
import sys

import numpy as np

from ._atomic import replacing_file, save_figure
from .frame_figures import bin2, correction_png, strip_png
from .metrics import metric_table, of_role

#: What each figure and column rewards, shown on the page (see docs/metrics.md).
JUDGING_NOTE = (
    "Roughness and column noise fall when the fixed pattern is removed, but they also fall when "
    "a method blurs the scene or burns it into its estimate: a smoother picture is not always a "
    f"better one. The {of_role('detail')['term']} ratio (band-pass energy of the frame-to-frame differences, "
    "corrected over raw; the static fixed pattern cancels there) penalises that: about 1 means "
    "the scene detail was kept, below 1 blurred or burned in, above 1 flicker added. The scene "
    "leak applies the same band-pass to each correction's own change (corrected - raw): about 0 "
    "when a method learned only the static pattern, larger when it follows the scene. Neither "
    "can see a static ghost: look at the correction maps, where a burned-in scene shows as its "
    "outline. RMSE, Q and the convergence frame need a truth.")


def _frames_section(dir_, summary, methods, figures_out):
    """Side-by-side pictures and correction maps from DIR/frames; returns HTML."""
    fdir = os.path.join(dir_, "frames")
    shown = summary.get("shown_frames") or []
    raw_path = os.path.join(fdir, "frames_raw.npy")
    if not shown or not os.path.exists(raw_path):
        return ""
    raw = np.load(raw_path)
    cors = {m: np.load(os.path.join(fdir, f"frames_{m}.npy")) for m in methods
            if os.path.exists(os.path.join(fdir, f"frames_{m}.npy"))}
    big = raw.shape[2] > 400
    view = bin2 if big else (lambda f: f)
    parts = ["<h2>Frames side by side</h2><p>Raw | each method, one display stretch (the raw "
             "frame's 1st-99th percentile)" + (", 2&times;2 binned" if big else "") +
             ". <i>still</i> and <i>moving</i>: the frames with the least and the most raw "
             "frame-to-frame change after the first quarter of the sequence.</p>"]
    for j, item in enumerate(shown):
        k, label = item["frame"], item["label"]
        panels = [("raw", view(raw[j]))] + [(m, view(c[j])) for m, c in cors.items()]
        name = f"side_{k:05d}.png"
        title = f"frame {k} ({label}): raw | " + " | ".join(cors)
        strip_png(os.path.join(dir_, name), panels, title, stretch_from="raw")
        figures_out.append(name)
        parts.append(f'<figure><img src="{name}" alt="{html.escape(title)}"><figcaption>'
                     f"{html.escape(title)}</figcaption></figure>")
    maps = [(m, view(np.load(os.path.join(fdir, f"correction_{m}.npy"))[0])) for m in methods
            if os.path.exists(os.path.join(fdir, f"correction_{m}.npy"))]
    if maps:
        a, b = summary.get("summary_frames", [0, 0])
        title = f"correction maps: mean of corrected - raw over frames {a}..{b - 1}"
        amps = correction_png(os.path.join(dir_, "correction_maps.png"), maps, title)
        figures_out.append("correction_maps.png")
        scales = ", ".join(f"{m} ±{a:.3g}" for (m, _), a in zip(maps, amps))
        parts.append('<figure><img src="correction_maps.png" alt="correction maps"><figcaption>'
                     f"{html.escape(title)}. Each map has its own colour scale, symmetric about 0 "
                     f"at the 99.5th percentile of its |map| (DN: {html.escape(scales)}), so a "
                     "method that corrects gently is not drawn blank beside one that corrects "
                     "hard: compare the patterns, and the scales for their strength. What each "
                     "method learned: the fixed pattern (stripes, pixel noise) is what it should "
                     "remove; scene outlines here mean the scene was burned into the estimate."
                     "</figcaption></figure>")
    return "".join(parts)


def _load(dir_):
    with open(os.path.join(dir_, "summary.json"), encoding="utf-8") as f:
        summary = json.load(f)
    table = np.genfromtxt(os.path.join(dir_, "metrics.csv"), delimiter=",", names=True,
                          dtype=None, encoding="utf-8")
    verdict = None
    path = os.path.join(dir_, "verdict.json")
    if os.path.exists(path):
        with open(path, encoding="utf-8") as f:
            verdict = json.load(f)
    return summary, table, verdict


def _compared(m):
    """summary.json's key of metric `m` as compare sets the methods side by side."""
    return m["name"] + "_ratio" if m["better"] == "near_raw" else m["name"]


#: summary.json's column of each column `irnuc compare` names a winner for (verdict.json).
WINNER_COLUMNS = {**{m["compare"]: _compared(m) for m in metric_table() if m["compare"]},
                  "converge": "frames_to_converge", "ghost": "ghost_excess",
                  "mpix_per_s": "mpix_per_s"}


def _verdict_html(verdict):
    """The recommendation of `irnuc compare` (verdict.json) as HTML, or ""."""
    if not verdict:
        return ""
    esc = html.escape
    if verdict.get("method"):
        head = (f"<p><b>Verdict: use {esc(verdict['method'])}</b>: "
                f"{esc(verdict.get('reason', ''))}.</p>")
    else:
        head = f"<p><b>Verdict: none of these methods</b>: {esc(verdict.get('reason', ''))}.</p>"
    others = "".join(f"<li>not {esc(o['method'])}: {esc(o['why'])}</li>"
                     for o in verdict.get("others", []))
    return head + (f"<ul>{others}</ul>" if others else "")


def compare_report(dir_):
    """Writes the comparison figures and index.html into `dir_`; returns the page's path."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    summary, table, verdict = _load(dir_)
    methods = list(dict.fromkeys(table["method"].tolist()))
    # The metric table's figures (by its axis label; the temporal ones by their title), then
    # the ghost object's error.
    panels = [(m["name"], m["figure"] if m["temporal"] else m["label"], m["log_axis"])
              for m in metric_table() if m["figure"] and m["in_compare"]]
    panels.append(("ghost_region_error", "mean |error| in the ghost object's region (DN)", True))
    figures = []
    for col, title, log in panels:
        if col not in table.dtype.names or not np.isfinite(table[col].astype(float)).any():
            continue
        fig, ax = plt.subplots(figsize=(7.5, 4.0))
        for m in methods:
            rows = table[table["method"] == m]
            ax.plot(rows["frame"], rows[col].astype(float), lw=1.0 if m != "raw" else 0.8,
                    ls="--" if m == "raw" else "-", label=m)
        if log:
            ax.set_yscale("log")
        ax.set_xlabel("frame")
        ax.set_title(title)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        name = f"compare_{col}.png"
        save_figure(fig, os.path.join(dir_, name), dpi=100)
        plt.close(fig)
        figures.append((name, title))

    # The metrics compare tabulates (a compare column, or a figure), as summary.json has them.
    cols = ["method"] + [_compared(m) for m in metric_table()
                         if m["in_compare"] and (m["compare"] or m["figure"])] + \
        ["static_kept", "map_scene", "scene_loss", "frames_to_converge", "ghost_excess",
         "mpix_per_s"]

    def cell(v):
        if v is None:
            return "–"
        if isinstance(v, float):
            return f"{v:.4g}"
        return html.escape(str(v))

    won = {WINNER_COLUMNS[k]: m for k, m in ((verdict or {}).get("winners") or {}).items()
           if k in WINNER_COLUMNS}

    def td(r, c):
        text = cell(r.get(c))
        return f"<td><b>{text}</b></td>" if won.get(c) == r.get("method") else f"<td>{text}</td>"

    rows_html = "".join("<tr>" + "".join(td(r, c) for c in cols) + "</tr>"
                        for r in summary.get("rows", []))
    side_files = []
    frames_html = _frames_section(dir_, summary, [m for m in methods if m != "raw"], side_files)
    figs_html = "".join(f'<figure><img src="{n}" alt="{html.escape(t)}"><figcaption>{html.escape(t)}'
                        "</figcaption></figure>" for n, t in figures)
    page = f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>irnuc compare: {html.escape(str(summary.get('input', '')))}</title>
<style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse}}
td,th{{border:1px solid #bbb;padding:3px 8px;text-align:right}}figure{{display:inline-block;margin:1em}}
figure img{{max-width:100%}}.note{{color:#555;max-width:60em}}</style>
</head><body>
<h1>irnuc compare</h1>
<p>Input {html.escape(str(summary.get('input', '')))}: {summary.get('frames')} frames
{summary.get('width')}×{summary.get('height')}. Final values are means over the summary frames;
"converge" is the first frame after which Q stays ≥ {summary.get('q_converged', 0.95)}.</p>
{_verdict_html(verdict)}
<table><tr>{''.join(f'<th>{c}</th>' for c in cols)}</tr>{rows_html}</table>
<p class="note">Bold: the best of each column. Roughness and column noise count only the
methods that keep the scene (they also fall when a method burns the scene in), the scene leak
only those that correct (a method that hardly corrects leaks nothing).</p>
<p class="note">{html.escape(JUDGING_NOTE)}</p>
{frames_html}
{figs_html}
</body></html>
"""
    out = os.path.join(dir_, "index.html")
    with replacing_file(out, "w", encoding="utf-8") as f:
        f.write(page)
    return out


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1 or argv[0] in ("-h", "--help"):
        print(__doc__.strip(), file=sys.stderr)
        return 1
    try:
        print(compare_report(argv[0]))
    except (OSError, ValueError, KeyError) as e:
        print(f"irnuc.compare_report: error: {argv[0]}: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
