# SPDX-License-Identifier: Apache-2.0
"""Figures and an HTML page for an `irnuc compare --report DIR` run (reads DIR/metrics.csv and
DIR/summary.json, writes DIR/compare_*.png and DIR/index.html, each under a temporary name
renamed into place).

Usage: /usr/bin/python3 -m irnuc.compare_report DIR
"""
import html
import json
import os
import sys

import numpy as np

from ._atomic import replacing_file, save_figure


def _load(dir_):
    with open(os.path.join(dir_, "summary.json"), encoding="utf-8") as f:
        summary = json.load(f)
    table = np.genfromtxt(os.path.join(dir_, "metrics.csv"), delimiter=",", names=True,
                          dtype=None, encoding="utf-8")
    return summary, table


def compare_report(dir_):
    """Writes the comparison figures and index.html into `dir_`; returns the page's path."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    summary, table = _load(dir_)
    methods = list(dict.fromkeys(table["method"].tolist()))
    panels = [("rmse", "RMSE against the truth (DN)"), ("q", "Q (eq. 9)"),
              ("roughness", "roughness"), ("colnoise", "column noise (DN)"),
              ("ghost_region_error", "mean |error| in the ghost object's region (DN)")]
    figures = []
    for col, title in panels:
        if col not in table.dtype.names or not np.isfinite(table[col].astype(float)).any():
            continue
        fig, ax = plt.subplots(figsize=(7.5, 4.0))
        for m in methods:
            rows = table[table["method"] == m]
            ax.plot(rows["frame"], rows[col].astype(float), lw=1.0 if m != "raw" else 0.8,
                    ls="--" if m == "raw" else "-", label=m)
        if col in ("rmse", "colnoise", "ghost_region_error"):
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

    cols = ["method", "rmse", "q", "roughness", "colnoise", "frames_to_converge", "ghost_excess",
            "mpix_per_s"]

    def cell(v):
        if v is None:
            return "–"
        if isinstance(v, float):
            return f"{v:.4g}"
        return html.escape(str(v))

    rows_html = "".join("<tr>" + "".join(f"<td>{cell(r.get(c))}</td>" for c in cols) + "</tr>"
                        for r in summary.get("rows", []))
    figs_html = "".join(f'<figure><img src="{n}" alt="{html.escape(t)}"><figcaption>{html.escape(t)}'
                        "</figcaption></figure>" for n, t in figures)
    page = f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>irnuc compare: {html.escape(str(summary.get('input', '')))}</title>
<style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse}}
td,th{{border:1px solid #bbb;padding:3px 8px;text-align:right}}figure{{display:inline-block;margin:1em}}</style>
</head><body>
<h1>irnuc compare</h1>
<p>Input {html.escape(str(summary.get('input', '')))}: {summary.get('frames')} frames
{summary.get('width')}×{summary.get('height')}. Final values are means over the summary frames;
"converge" is the first frame after which Q stays ≥ {summary.get('q_converged', 0.95)}.</p>
<table><tr>{''.join(f'<th>{c}</th>' for c in cols)}</tr>{rows_html}</table>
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
