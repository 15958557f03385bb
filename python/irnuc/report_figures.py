# SPDX-License-Identifier: Apache-2.0
"""The paper's figures for one correction run: PNG files and one self-contained HTML page.

The implementation of ``irnuc.report()``; its inputs are read by irnuc.report_data.

    python -m irnuc.report --raw RAW --corrected COR --stats STATS.csv \\
        [--truth TRUTH] [--meta META.json] [--frames A:B] [--show-frames 9,99,999] -o DIR

or ``irnuc.report(raw, corrected, stats, truth=None, out_dir=DIR, meta=None, frames=None,
show=None)`` with arrays or paths; the arguments are those of ``irnuc report``. DIR receives (figures as in Sobarzo & Torres, CIARP 2005):

    frame_NNNNN.png   frame N raw | corrected [| truth], one display stretch for all panels
                      (the raw frame's 1st-99th percentiles): Figs 1-2, 4-5, 7-8
    FIGURE.png        the per-frame diagnostics the method declares (irnuc.methods()), one
                      figure per declared figure, e.g. the Kalman methods' covariance.png (mean
                      diagonal of P_k: Figs 3a, 6a, 9a) and kalman_gain.png (Figs 3b, 6b, 9b)
    METRIC.png        each metric of irnuc.metric_table() with a figure, raw and corrected:
                      with a truth those against it (the paper's Figs 3c-d), without one the
                      truth-free ones
    DETAIL.png        the metric of the table's detail role (band-pass RMS of the
                      frame-to-frame differences), raw and corrected: the corrected below the
                      raw = scene blurred or burned in (irnuc.metrics)
    side_NNNNN.png    raw | corrected at the --show-frames (0-based) and at an automatically
                      picked still and moving frame (least / most raw frame-to-frame change)
    correction_map.png  mean of corrected - raw over the last 10 % of the frames: what the
                      method learned (a burned-in scene shows as its outline)
    summary.json      the summary numbers and the figure list, machine-readable
    index.html        the page: run parameters, summary table, every figure

Frame numbers are 0-based, as everywhere in irnuc, and numbered as in the raw input also when
the report covers a range (the paper's "10th frame" is frame 9). The folder is
written under a temporary name and renamed into place, so a failed report leaves nothing
half-written; an existing DIR is replaced only if it is empty or an earlier report.
"""

import argparse
import html
import json
import math
import os
import sys

import numpy as np

from ._atomic import replacing_file, replacing_folder, save_figure
from .metrics import metric_table, of_role
from .frame_figures import bin2, correction_png, pick_frames, strip_png
from .report_data import (Sequence, diagnostic_figures, diagnostic_notes, parse_frame_range,
                          check_run_meta, read_meta, read_stats, stats_in_range)

# Figure geometry. Sizes are whole quarter inches at an integer DPI, so every PNG is exactly
# size_in * DPI pixels (no rounding); tests check the PNG headers against these numbers.
DPI = 100
FRAME_PANEL_IN = 3.25     #: width of one panel of a frame figure (raw / corrected / truth)
FRAME_HEIGHT_IN = 3.5     #: height of a frame figure
SERIES_SIZE_IN = (10.0, 4.0)  #: a figure of a method's diagnostics, its panels side by side
METRIC_SIZE_IN = (7.5, 4.0)   #: the metric table's figures

#: The frames the paper shows (its 10th, 100th, ... frame, 0-based), counted from the start of
#: the range; those beyond it are dropped and the last frame is added, as the paper's Fig. 7
#: ends at the sequence's last (1500th) frame.
PAPER_FRAMES = (9, 99, 999, 1999, 2999, 3999)

__all__ = ["report", "main", "select_frames", "read_stats", "frame_figure_size_in", "DPI"]


def frame_figure_size_in(panels):
    """(width, height) in inches of a frame figure with `panels` panels."""
    return (FRAME_PANEL_IN * panels, FRAME_HEIGHT_IN)


def select_frames(n, show=None, first=0):
    """The 0-based frame numbers to show for n frames numbered first .. first + n - 1.

    Default: first + 9, 99, 999, 1999, 2999, 3999 (the paper's 10th, 100th... frames) that
    exist, plus the last frame (just the first and the last for fewer than 10 frames). Given
    numbers are checked against the range.
    """
    if n < 1:
        raise ValueError("the sequence holds no frames")
    last = first + n - 1
    if show is not None:
        sel = sorted({int(f) for f in show})
        bad = [f for f in sel if f < first or f > last]
        if bad:
            raise ValueError(f"frames {bad} are outside {first}..{last} (frame numbers are "
                             "0-based)")
        return sel
    sel = [first + f for f in PAPER_FRAMES if f < n]
    if not sel:
        sel = [first]
    if sel[-1] != last:
        sel.append(last)
    return sel


def _new_figure(size_in, layout="constrained"):
    # The object-oriented API with the Agg canvas: no pyplot, so no global backend switch or
    # figure registry in a caller's session (e.g. a notebook).
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size_in, dpi=DPI, layout=layout)
    FigureCanvasAgg(fig)
    return fig


def _save(fig, out, name, title, caption, figures):
    save_figure(fig, os.path.join(out, name), dpi=DPI)
    w, h = fig.get_size_inches()
    figures.append({"file": name, "title": title, "caption": caption,
                    "width": int(round(w * DPI)), "height": int(round(h * DPI))})


def _positive(v):
    v = np.asarray(v, dtype=np.float64)
    return np.where(v > 0, v, np.nan)


def _has_values(*cols):
    return any(np.isfinite(np.asarray(c, dtype=np.float64)).any() for c in cols)


def _frame_figures(raw, cor, truth, selected, first, out, figures):
    idx = [f - first for f in selected]
    r = raw.frames_at(idx)
    c = cor.frames_at(idx)
    t = truth.frames_at(idx) if truth is not None else None
    panels = 3 if t is not None else 2
    for f, i in zip(selected, idx):
        # One stretch for every panel, taken from the raw frame: the corrected frame is shown
        # exactly as bright/contrasty as the raw one would be, so the visible change is the
        # correction, not a display rescaling.
        finite = r[i][np.isfinite(r[i])]
        lo, hi = (np.percentile(finite, [1, 99]) if finite.size else (0.0, 1.0))
        if not hi > lo:
            hi = lo + 1.0
        fig = _new_figure(frame_figure_size_in(panels))
        axes = fig.subplots(1, panels)
        items = [("raw", r[i]), ("corrected", c[i])] + ([("truth", t[i])] if t is not None else [])
        for ax, (label, img) in zip(axes, items):
            ax.imshow(img, cmap="gray", vmin=lo, vmax=hi, interpolation="nearest")
            ax.set_title(f"{label}, frame {f}", fontsize=10)
            ax.set_xticks([])
            ax.set_yticks([])
        fig.suptitle(f"display stretch {lo:.6g} .. {hi:.6g} DN (raw 1st-99th percentile)",
                     fontsize=9)
        name = f"frame_{f:05d}.png"
        _save(fig, out, name, f"Frame {f}",
              "Raw and corrected" + (" and true" if t is not None else "") +
              f" frame {f}, same display stretch (cf. the paper's Figs 1-2, 4-5, 7-8).", figures)


def axis_scale(*series):
    """("log", None) when every finite value is > 0, else ("symlog", linthresh): a log axis
    would silently drop the zero and negative values (a Kalman bias gain K_B goes negative
    when the local-mean model fights the scene), so the axis turns symmetric-log, linear within
    ±linthresh (the smallest nonzero |value|, at least 1e-12 of the largest)."""
    v = np.concatenate([np.asarray(c, dtype=np.float64).ravel() for c in series])
    v = v[np.isfinite(v)]
    if v.size == 0 or (v > 0).all():
        return "log", None
    a = np.abs(v[v != 0])
    if a.size == 0:
        return "symlog", 1.0
    return "symlog", float(max(a.min(), a.max() * 1e-12))


def _series_figure(x, stats, specs, title, name, out, figures):
    """One figure of the diagnostics `specs` (their declarations), a panel each, with the probe
    pixel's series dashed in the panel of the diagnostic naming it."""
    fig = _new_figure(SERIES_SIZE_IN)
    axes = np.atleast_1d(fig.subplots(1, len(specs)))
    scales, nonpositive = [], {}
    for ax, d in zip(axes, specs):
        col, probe = d["name"], d.get("probe")
        has_probe = probe in stats and _has_values(stats[probe])
        scale, lin = axis_scale(stats[col], *([stats[probe]] if has_probe else []))
        pick = _positive if scale == "log" else (lambda v: np.asarray(v, dtype=np.float64))
        ax.plot(x, pick(stats[col]), color="C0", lw=1.2, label="frame value")
        if has_probe:
            ax.plot(x, pick(stats[probe]), color="C1", lw=1.0, ls="--", label="probe pixel")
            ax.legend(fontsize=8)
        if scale == "log":
            ax.set_yscale("log")
        else:
            ax.set_yscale("symlog", linthresh=lin)
            ax.axhline(0, color="0.5", lw=0.6)
            v = np.asarray(stats[col], dtype=np.float64)
            nonpositive[col] = int(np.sum(v <= 0))
        scales.append(scale)
        ax.set_xlabel("frame")
        ax.set_ylabel(f"{col} ({d['unit']})" if d["unit"] else col)
        ax.set_title(col, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    fig.suptitle(title, fontsize=11)
    caption = "Per frame, as the method declares them: " + "; ".join(
        f"{d['name']}: {d['meaning']}" + (f" ({d['unit']})" if d["unit"] else "")
        for d in specs) + (". Log scale where every value is positive." if "log" in scales
                           else ".")
    for what, count in nonpositive.items():
        caption += (f" {what} is zero or negative at {count} frames: that panel's axis is "
                    "symmetric-log (linear near 0) so those frames stay visible.")
    _save(fig, out, name, title, caption, figures)
    figures[-1]["yscale"] = scales


def _metric_figure(x, raw_v, cor_v, ylabel, title, name, caption, out, figures, log=False):
    fig = _new_figure(METRIC_SIZE_IN)
    ax = fig.subplots()
    ax.plot(x, _positive(raw_v) if log else raw_v, color="C3", lw=1.0, label="raw")
    ax.plot(x, _positive(cor_v) if log else cor_v, color="C0", lw=1.2, label="corrected")
    if log:
        ax.set_yscale("log")
    ax.set_xlabel("frame")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=11)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=9)
    _save(fig, out, name, title, caption, figures)


def _fmt(v):
    if v is None:
        return ""
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, float) or isinstance(v, np.floating):
        return "nan" if math.isnan(v) else f"{v:.6g}"
    return str(v)


def _summaries(ev_raw, ev_cor, stats, with_truth):
    from .metrics import summary

    cols = [m["name"] for m in metric_table()
            if m["needs"] == "none" or (with_truth and m["needs"] == "truth")]
    rows = []
    for col in cols:
        rf, rl = summary(ev_raw[col])
        cf, cl = summary(ev_cor[col])
        rows.append({"metric": col, "raw_first": rf, "raw_last10": rl,
                     "corrected_first": cf, "corrected_last10": cl})
    diag = []
    for col in stats:
        if col != "frame" and _has_values(stats[col]):
            first, last = summary(stats[col])
            diag.append({"stat": col, "first": first, "last10": last})
    return rows, diag


def _table(header, rows, left=()):
    """An HTML table; columns whose index is in `left` (text) are left-aligned."""
    def cls(j):
        return " class='l'" if j in left else ""

    h = "".join(f"<th{cls(j)}>{html.escape(c)}</th>" for j, c in enumerate(header))
    b = "".join("<tr>" + "".join(f"<td{cls(j)}>{html.escape(_fmt(v))}</td>"
                                 for j, v in enumerate(r)) + "</tr>"
                for r in rows)
    return f"<table><thead><tr>{h}</tr></thead><tbody>{b}</tbody></table>"


_CSS = """
body{font-family:sans-serif;max-width:1100px;margin:1.5em auto;padding:0 1em;color:#222}
h1{font-size:1.5em}h2{font-size:1.15em;margin-top:1.6em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:.5em 0;font-size:.9em}
th,td{border:1px solid #ccc;padding:.25em .6em;text-align:right}
th:first-child,td:first-child{text-align:left}
th.l,td.l{text-align:left}
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #eee}
figcaption{font-size:.85em;color:#555}.note{color:#666;font-size:.9em}
"""


#: The metrics the no-truth judgement reads, by their role in the table.
DETAIL, LEAK = of_role("detail"), of_role("leak")

#: What each figure rewards (see docs/metrics.md), printed under the summary table.
JUDGING_NOTE = (
    "Roughness, column and row noise fall when the fixed pattern is removed, but also when the "
    f"scene is blurred or burned into the estimate: they reward blur. The {DETAIL['term']} ratio "
    "(band-pass energy of the frame-to-frame differences, where the static fixed pattern "
    "cancels) penalises it: about 1 = scene detail kept, below 1 = blurred or burned in, above "
    "1 = flicker added. The scene leak applies the same band-pass to the correction's own "
    "change (corrected - raw): about 0 when it learned only the static pattern, larger when it "
    "follows the scene. A static ghost is invisible to both: the correction map shows it. RMSE "
    "and Q need a truth.")


def _html_page(meta, sim, n, shape, rows, diag, figures, with_truth, notes, inputs,
               judge=None):
    esc = html.escape
    # Without run metadata the page is named after the corrected sequence, not a placeholder.
    method = (meta or {}).get("method") or os.path.basename(str(dict(inputs)["corrected"]))
    parts = [f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
             f"<title>irnuc report: {esc(str(method))}</title><style>{_CSS}</style></head><body>",
             f"<h1>irnuc report: {esc(str(method))}</h1>",
             f"<p>{n} frames of {shape[1]}&times;{shape[0]} pixels. Scene-based nonuniformity "
             "correction after S. K. Sobarzo and S. N. Torres, <i>Real-Time Kalman Filtering for "
             "Nonuniformity Correction on Infrared Image Sequences</i>, CIARP 2005.</p>"]
    parts.append("<h2>Inputs</h2>" + _table(["input", "source"], [[k, v] for k, v in inputs]))
    parts.append("<h2>Run parameters</h2>")
    if meta:
        info = [["method", meta.get("method")], ["citation", meta.get("citation")]]
        for k in ("seconds", "correct_seconds", "mpix_per_s"):
            if k in meta:
                info.append([k, meta[k]])
        if "probe" in meta:
            info.append(["probe (x, y)", ", ".join(str(v) for v in meta["probe"])])
        parts.append(_table(["", "value"], info))
        params = meta.get("params") or {}
        table = meta.get("param_table") or {}
        prow = []
        for k in sorted(set(params) | set(table)):
            t = table.get(k, {})
            given, default = t.get("given"), t.get("default")
            if given:
                source = "given"
            elif isinstance(default, str) and default.startswith("auto"):
                source = "derived from the data"
            else:
                source = "default" if given is False else ""
            prow.append([k, params.get(k), source, default, t.get("help", "")])
        if prow:
            parts.append(_table(["parameter", "value", "source", "default", "meaning"], prow,
                                left=(2, 4)))
    else:
        parts.append("<p class='note'>No run metadata (pass --meta META.json from "
                     "<code>irnuc correct --meta</code>).</p>")
    if sim:
        keep = [k for k in sim if not isinstance(sim[k], (dict, list))]
        # The fixed pattern's provenance: a measured template file, or null for the Gaussian
        # gain and bias of the simulation parameters.
        def shown(k):
            if k == "fpn_template" and sim[k] is None:
                return "none (Gaussian gain and bias)"
            return sim[k]
        parts.append("<h2>Simulation</h2>" +
                     _table(["parameter", "value"], [[k, shown(k)] for k in keep]))
    parts.append("<h2>Summary</h2>")
    ref = "against the truth" if with_truth else "no truth given: no-reference measures only"
    parts.append(f"<p>First frame and mean of the last 10 % of the frames "
                 f"({max(1, n // 10)}), {ref}.</p>")
    parts.append(_table(["metric", "raw first", "raw last 10 %", "corrected first",
                         "corrected last 10 %"],
                        [[r["metric"], r["raw_first"], r["raw_last10"], r["corrected_first"],
                          r["corrected_last10"]] for r in rows]))
    if diag:
        parts.append(_table(["diagnostic", "first", "last 10 %"],
                            [[d["stat"], d["first"], d["last10"]] for d in diag]))
    if judge:
        parts.append(f"<p>{esc(DETAIL['term'].capitalize())} ratio (corrected / raw, last 10 % "
                     f"of the frames): <b>{esc(_fmt(judge['sharpness_ratio']))}</b>; "
                     f"{esc(LEAK['term'])} (the correction's own frame-to-frame change over the "
                     f"raw's, same frames): <b>{esc(_fmt(judge[LEAK['name']]))}</b>. "
                     f"{esc(JUDGING_NOTE)}</p>")
    for note in notes:
        parts.append(f"<p class='note'>{esc(note)}</p>")
    parts.append("<h2>Figures</h2>")
    for f in figures:
        parts.append(f"<figure><img src='{esc(f['file'])}' width='{f['width']}' "
                     f"height='{f['height']}' alt='{esc(f['title'])}'>"
                     f"<figcaption><b>{esc(f['title'])}.</b> {esc(f['caption'])}"
                     "</figcaption></figure>")
    parts.append("</body></html>\n")
    return "\n".join(parts)


def _judging_figures(rs, cs, ev_raw, ev_cor, show_frames, xm, out, figures, first=0):
    """The no-truth judgement: the detail role's figure, raw | corrected at the chosen and the
    automatically picked frames, and the correction map. Returns the summary entries.
    show_frames index the range (0 = its first frame); names and captions number frames as in
    the raw input (first + index)."""
    from .metrics import sharpness_ratio

    n = len(rs)
    k = max(1, n // 10)
    last = np.arange(max(1, n - k), n) if n > 1 else np.arange(0)
    detail = DETAIL["name"]
    ratio = sharpness_ratio(ev_raw[detail], ev_cor[detail], frames=last)
    if n > 1:
        _metric_figure(xm, ev_raw[detail], ev_cor[detail], DETAIL["label"],
                       f"{DETAIL['term'].capitalize()}: frame-to-frame detail (ratio {ratio:.3g})",
                       f"{detail}.png",
                       "RMS of the spatial band-pass (3x3 minus 17x17 box mean) of each frame's "
                       "difference from the previous one. The static fixed pattern cancels "
                       "there, so the corrected curve should lie on the raw one: below it, the "
                       "scene was blurred or burned in; above it, flicker was added.",
                       out, figures)
    picks = pick_frames(ev_raw[detail], show_frames or ())
    idx = [p[0] for p in picks]
    r, c = rs.frames_at(idx), cs.frames_at(idx)
    big = rs.frame_shape[1] > 400
    view = bin2 if big else (lambda f: f)
    for f, label in picks:
        g = first + f  # numbered as in the raw input
        name = f"side_{g:05d}.png"
        title = f"frame {g} ({label}): raw | corrected" + (", 2x2 binned" if big else "")
        strip_png(os.path.join(out, name), [("raw", view(r[f])), ("corrected", view(c[f]))],
                  title, stretch_from="raw")
        w, h = _png_size(os.path.join(out, name))
        figures.append({"file": name, "title": f"Frame {g}, {label}",
                        "caption": f"Raw and corrected frame {g} (0-based), the raw's display "
                                   "stretch; " + {"still": "the least raw frame-to-frame change "
                                                  "after the first quarter",
                                                  "moving": "the most raw frame-to-frame change "
                                                  "after the first quarter",
                                                  "chosen": "chosen with --show-frames",
                                                  "last": "the last frame"}[label] + ".",
                        "width": w, "height": h, "frame": g, "label": label})
    i0 = max(0, n - k)
    acc, prev, leaks = None, None, []
    # From the frame before i0 on, for the scene leak of frame i0 (the change of its correction).
    for j, (a, b) in enumerate(zip(rs.iter_frames(max(0, i0 - 1), n),
                                   cs.iter_frames(max(0, i0 - 1), n))):
        d = (b - a).astype(np.float32)
        if prev is not None:
            leaks.append(float(_detail(np.stack([prev, d]))[1]))
        prev = d
        if i0 == 0 or j > 0:
            acc = d.astype(np.float64) if acc is None else acc + d
    cmap = acc / (n - i0)
    raw_sharp = np.asarray(ev_raw[detail], dtype=np.float64)[n - len(leaks):]
    leak = (float(np.mean(leaks) / np.mean(raw_sharp))
            if leaks and np.isfinite(raw_sharp).all() and np.mean(raw_sharp) > 0 else float("nan"))
    amp, = correction_png(os.path.join(out, "correction_map.png"), [("corrected - raw", view(cmap))],
                         f"mean of corrected - raw over frames {first + i0}..{first + n - 1}")
    w, h = _png_size(os.path.join(out, "correction_map.png"))
    figures.append({"file": "correction_map.png", "title": "Correction map",
                    "caption": f"Mean of corrected - raw over frames {first + i0}..{first + n - 1} "
                               "(0-based), "
                               f"symmetric colour scale ±{amp:.4g} DN (the 99.5th percentile of "
                               "|map|): what the method learned. The fixed "
                               "pattern (stripes, pixel offsets) belongs here; scene outlines "
                               "mean the scene was burned into the estimate.",
                    "width": w, "height": h})
    return {"sharpness_ratio": ratio, LEAK["name"]: leak,
            "shown_frames": [{"frame": first + f, "label": lab} for f, lab in picks]}


def _detail(stack):
    from . import metrics

    return getattr(metrics, DETAIL["name"])(stack)


def _png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def _state_figure(path, out, figures):
    # The gain and offset maps of a saved filter state (.irnuc).
    from . import Corrector

    c = Corrector.load(path)
    gain, bias = c.gain, c.bias
    if gain is None or bias is None:
        raise ValueError(f"{os.fsdecode(path)}: the state holds no gain and offset maps")
    h, w = gain.shape
    fig = _new_figure((2 * min(6.0, 3.0 * w / max(h, 1)) + 1.5, 3.4))
    axes = fig.subplots(1, 2)
    for ax, img, title in ((axes[0], gain, "gain A"), (axes[1], bias, "offset B (DN)")):
        lo, hi = np.percentile(img, [1, 99])
        im = ax.imshow(img, cmap="gray", vmin=lo, vmax=hi if hi > lo else lo + 1)
        ax.set_title(title)
        ax.set_axis_off()
        fig.colorbar(im, ax=ax, shrink=0.8)
    _save(fig, out, "state.png", f"Saved state: {c.method} after {c.frames} frames",
          "Per-pixel gain and offset maps of the saved filter state "
          f"({os.path.basename(os.fsdecode(path))}), 1-99 % range.", figures)


class _Stages:
    """"irnuc report: [k/N] STAGE (T s)" on stderr, overwriting itself, when `enabled` (the CLI
    enables it when stderr is a terminal and -q is not given)."""

    def __init__(self, enabled, total):
        import time

        self.enabled, self.total, self.k = enabled, total, 0
        self._time = time.monotonic
        self.t0 = self._time()

    def __call__(self, what):
        self.k += 1
        if self.enabled:
            sys.stderr.write(f"\rirnuc report: [{self.k}/{self.total}] {what} "
                             f"({self._time() - self.t0:.0f} s)\033[K")
            sys.stderr.flush()

    def done(self):
        if self.enabled and self.k:
            sys.stderr.write("\n")
            sys.stderr.flush()


def report(raw, corrected, stats=None, truth=None, out_dir="irnuc-report", meta=None,
           frames=None, show=None, state=None, progress=False):
    """Writes the figures and out_dir/index.html for one run; returns the page's path.

    raw, corrected, truth: (n, h, w) arrays or sequence paths (npy memory-mapped, other
    formats read frame by frame). stats: dict from irnuc.correct() or the CSV path of
    ``irnuc correct --stats``. meta: dict or path of ``irnuc correct --meta`` JSON (method,
    params, citation shown on the page). frames: the frame range the report covers, "A:B"
    (0-based, B excluded, as ``--frames``), (A, B) or a slice; raw and truth are cut to it, and
    corrected and stats either cover the whole sequence (then they are cut too) or exactly the
    range (``irnuc correct --frames A:B``). show: 0-based frame numbers to draw, numbered as in
    the raw input (default: the range's 10th, 100th, 1000th... frame, 0-based 9, 99, 999, and
    its last one); the same frames are also drawn raw | corrected side by side, besides
    an automatically picked still and moving frame.
    state: path of a saved filter state (.irnuc) whose gain and offset maps are added.
    stats may be None: the page then has no diagnostic figures. progress: print the stage
    being worked on to stderr.
    Raises ValueError for inconsistent inputs and OSError for unreadable files; nothing is
    left in out_dir then.
    """
    from . import metrics

    out_dir = os.path.abspath(os.fsdecode(out_dir))
    first, last = parse_frame_range(frames)
    rs = Sequence(raw, "raw")
    cs = Sequence(corrected, "corrected")
    ts = Sequence(truth, "truth") if truth is not None else None
    n_all = len(rs)
    if ts is not None and len(ts) != n_all:
        raise ValueError(f"raw has {n_all} frames but truth has {len(ts)}")
    rs = rs.restrict(first, last)
    ts = ts.restrict(first, last) if ts is not None else None
    n = len(rs)
    if len(cs) == n_all:
        cs = cs.restrict(first, last)
    elif len(cs) != n:
        raise ValueError(f"raw has {n_all} frames ({n} in the range {first}:"
                         f"{'' if last is None else last}) but corrected has {len(cs)}")
    if stats is None:  # no diagnostics: every column NaN, numbered as the range
        st = read_stats({"frame": np.arange(first, first + n, dtype=np.int64)})
    else:
        st = stats_in_range(read_stats(stats), first, last, n)
    stage = _Stages(progress, 6)
    md = check_run_meta(read_meta(meta),
                        os.fspath(meta) if isinstance(meta, (str, os.PathLike)) else "meta")
    sim = None
    if ts is not None and ts.path and os.path.exists(ts.path + ".json"):
        sim = read_meta(ts.path + ".json")  # the sidecar `irnuc simulate` writes
    selected = select_frames(n, show, first)

    # Metrics per frame, computed in C++ while streaming (bounded memory for long sequences).
    t_src = ts.source if ts is not None else None
    stage("measuring the raw frames")
    ev_raw = metrics.evaluate(rs.source, t_src)
    stage("measuring the corrected frames")
    ev_cor = metrics.evaluate(cs.source, t_src)
    shape = rs.frame_shape

    with replacing_folder(out_dir, marker="index.html") as tmp:
        figures, notes = [], []
        stage("drawing the frames")
        _frame_figures(rs, cs, ts, selected, first, tmp, figures)
        stage("drawing the curves")
        x = np.asarray(st["frame"], dtype=np.float64)  # 0-based input numbers, as the panels
        # The figures of the diagnostics the method declares (the Kalman methods' P_k and K_k
        # are the paper's Figs 3, 6, 9 a and b).
        series = diagnostic_figures(st, (md or {}).get("method"))
        for stem, title, specs in series:
            _series_figure(x, st, specs, title, stem + ".png", tmp, figures)
        if not series:
            notes.append("The method declares no per-frame diagnostics: no diagnostic figure.")
        notes.extend(n[0].upper() + n[1:] + "." for n in
                     diagnostic_notes(st, (md or {}).get("method")))
        xm = np.asarray(ev_raw["frame"], dtype=np.float64) + first
        # The metric table's figures: against the truth with one, else the truth-free ones
        # (the temporal detail metric is drawn with the judgement below).
        for m in metric_table():
            if m["figure"] and not m["temporal"] and \
                    m["needs"] == ("truth" if ts is not None else "none"):
                _metric_figure(xm, ev_raw[m["name"]], ev_cor[m["name"]], m["label"], m["figure"],
                               m["name"] + ".png", m["caption"], tmp, figures,
                               log=m["log_axis"])
        stage("side-by-side frames and the correction map")
        judge = _judging_figures(rs, cs, ev_raw, ev_cor,
                                 [f - first for f in show] if show else (), xm, tmp,
                                 figures, first)
        if state is not None:
            _state_figure(state, tmp, figures)
        stage("writing the page")
        rows, diag = _summaries(ev_raw, ev_cor, st, ts is not None)
        inputs = [("raw", rs.path or "array"), ("corrected", cs.path or "array"),
                  ("stats", "none" if stats is None else
                   "dict" if isinstance(stats, dict) else os.fsdecode(stats))]
        if ts is not None:
            inputs.append(("truth", ts.path or "array"))
        if first > 0 or last is not None:
            inputs.append(("frames", f"{first}..{first + n - 1} of the raw input's {n_all}"))
        page = _html_page(md, sim, n, shape, rows, diag, figures, ts is not None, notes, inputs,
                          judge)
        with replacing_file(os.path.join(tmp, "index.html"), "w", encoding="utf-8") as f:
            f.write(page)
        summary = {"frames": n, "first_frame": first, "width": int(shape[1]),
                   "height": int(shape[0]),
                   "selected_frames": selected, "with_truth": ts is not None,
                   "metrics": rows, "diagnostics": diag, "figures": figures,
                   "method": (md or {}).get("method"), **judge}
        with replacing_file(os.path.join(tmp, "summary.json"), "w", encoding="utf-8") as f:
            json.dump(summary, f, indent=2, allow_nan=True)
            f.write("\n")
    stage.done()
    return os.path.join(out_dir, "index.html")


def main(argv=None):
    """The command line (what ``irnuc report`` and ``irnuc demo`` run). Exit status 0 on
    success, 1 for usage errors, 2 when the inputs cannot be read or are inconsistent."""
    p = argparse.ArgumentParser(prog="python -m irnuc.report",
                                description="PNG figures like the paper's and an HTML page for a "
                                            "correction run")
    p.add_argument("--raw", required=True, help="raw sequence")
    p.add_argument("--corrected", required=True, help="corrected sequence")
    p.add_argument("--stats", help="per-frame CSV from `irnuc correct --stats` (without it: no "
                                   "diagnostic figures)")
    p.add_argument("--truth", help="truth sequence (adds the RMSE and Q figures)")
    p.add_argument("--meta", help="run metadata JSON from `irnuc correct --meta`")
    p.add_argument("--frames", metavar="A:B",
                   help="frame range A:B of the raw input the report covers (0-based, B "
                        "excluded; A: or :B)")
    p.add_argument("--show-frames", metavar="LIST",
                   help="comma-separated 0-based frame numbers to draw (default: the range's "
                        "frames 9, 99, 999... and its last); they are also drawn raw | corrected side by side")
    p.add_argument("--state", help="saved filter state (.irnuc): adds its gain and offset maps")
    p.add_argument("-o", "--output", default="irnuc-report", help="output folder")
    p.add_argument("--progress", action="store_true",
                   help="print the stage being worked on to stderr (when it is a terminal)")
    try:
        a = p.parse_args(argv)
    except SystemExit as e:
        return 1 if e.code else 0
    try:
        show = ([int(s) for s in a.show_frames.split(",") if s.strip()] if a.show_frames
                else None)
    except ValueError:
        print(f"irnuc report: error: --show-frames expects numbers like 9,99,999, got "
              f"{a.show_frames!r}", file=sys.stderr)
        return 1
    try:
        parse_frame_range(a.frames)
    except ValueError as e:
        print(f"irnuc report: error: --frames: {e}", file=sys.stderr)
        return 1
    try:
        report(a.raw, a.corrected, a.stats, truth=a.truth, out_dir=a.output, meta=a.meta,
               frames=a.frames, show=show, state=a.state,
               progress=a.progress and sys.stderr.isatty())
    except (OSError, ValueError) as e:
        print(f"irnuc report: error: {e}", file=sys.stderr)
        return 2
    return 0
