"""The paper's figures for one correction run: PNG files and one self-contained HTML page.

The implementation of ``irnuc.report()``; its inputs are read by irnuc.report_data.

    python -m irnuc.report --raw RAW --corrected COR --stats STATS.csv \\
        [--truth TRUTH] [--meta META.json] [--frames 10,100,1000] -o DIR

or ``irnuc.report(raw, corrected, stats, truth=None, out_dir=DIR, meta=None, frames=None)``
with arrays or paths. DIR receives (figures as in Sobarzo & Torres, CIARP 2005):

    frame_NNNNN.png   frame N raw | corrected [| truth], one display stretch for all panels
                      (the raw frame's 1st-99th percentiles): Figs 1-2, 4-5, 7-8
    covariance.png    mean diagonal of P_k (P_AA gain, P_BB bias) vs frame, log y: Figs 3a, 6a, 9a
    kalman_gain.png   mean Kalman gain (K_A, K_B) vs frame, log y: Figs 3b, 6b, 9b
    rmse.png, q.png   RMSE and Q of raw and corrected against the truth (with a truth): Figs 3c-d
    roughness.png, colnoise.png   roughness and column noise of raw and corrected (no truth)
    summary.json      the summary numbers and the figure list, machine-readable
    index.html        the page: run parameters, summary table, every figure

Frame numbers are 1-based as in the paper ("the 10th frame" is index 9). The folder is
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
from .report_data import PROBE_COLUMNS, STATS_COLUMNS, Sequence, read_meta, read_stats

# Figure geometry. Sizes are whole quarter inches at an integer DPI, so every PNG is exactly
# size_in * DPI pixels (no rounding); tests check the PNG headers against these numbers.
DPI = 100
FRAME_PANEL_IN = 3.25     #: width of one panel of a frame figure (raw / corrected / truth)
FRAME_HEIGHT_IN = 3.5     #: height of a frame figure
SERIES_SIZE_IN = (10.0, 4.0)  #: P and K figures: two panels (gain, bias) side by side
METRIC_SIZE_IN = (7.5, 4.0)   #: RMSE, Q, roughness, column noise figures

#: The frames the paper shows (1-based); those beyond the sequence are dropped and the last
#: frame is added, as the paper's Fig. 7 ends at the sequence's 1500th frame.
PAPER_FRAMES = (10, 100, 1000, 2000, 3000, 4000)

__all__ = ["report", "main", "select_frames", "read_stats", "frame_figure_size_in", "DPI"]


def frame_figure_size_in(panels):
    """(width, height) in inches of a frame figure with `panels` panels."""
    return (FRAME_PANEL_IN * panels, FRAME_HEIGHT_IN)


def select_frames(n, frames=None):
    """The 1-based frame numbers to show for an n-frame sequence.

    Default: the paper's 10, 100, 1000, 2000, 3000, 4000 that exist, plus the last frame
    (just [1, n] for sequences shorter than 10). Given numbers are checked against n.
    """
    if n < 1:
        raise ValueError("the sequence holds no frames")
    if frames is not None:
        sel = sorted({int(f) for f in frames})
        bad = [f for f in sel if f < 1 or f > n]
        if bad:
            raise ValueError(f"frames {bad} are outside 1..{n} (frame numbers are 1-based)")
        return sel
    sel = [f for f in PAPER_FRAMES if f <= n]
    if not sel:
        sel = [1]
    if sel[-1] != n:
        sel.append(n)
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


def _frame_figures(raw, cor, truth, selected, out, figures):
    idx = [f - 1 for f in selected]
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


def _series_figure(x, stats, cols, labels, ylabels, title, name, caption, out, figures):
    fig = _new_figure(SERIES_SIZE_IN)
    axes = fig.subplots(1, 2)
    for ax, col, label, ylabel in zip(axes, cols, labels, ylabels):
        ax.plot(x, _positive(stats[col]), color="C0", lw=1.2, label="mean over pixels")
        probe = col.replace("mean_", "probe_")
        if probe in stats and _has_values(stats[probe]):
            ax.plot(x, _positive(stats[probe]), color="C1", lw=1.0, ls="--", label="probe pixel")
            ax.legend(fontsize=8)
        ax.set_yscale("log")
        ax.set_xlabel("frame")
        ax.set_ylabel(ylabel)
        ax.set_title(label, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    fig.suptitle(title, fontsize=11)
    _save(fig, out, name, title, caption, figures)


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

    cols = (["rmse", "rmse_paper", "q", "uqi", "psnr"] if with_truth else []) + \
        ["roughness", "colnoise", "rownoise"]
    rows = []
    for col in cols:
        rf, rl = summary(ev_raw[col])
        cf, cl = summary(ev_cor[col])
        rows.append({"metric": col, "raw_first": rf, "raw_last10": rl,
                     "corrected_first": cf, "corrected_last10": cl})
    diag = []
    for col in STATS_COLUMNS[1:] + PROBE_COLUMNS:
        if col in stats and _has_values(stats[col]):
            first, last = summary(stats[col])
            diag.append({"stat": col, "first": first, "last10": last})
    return rows, diag


def _table(header, rows):
    h = "".join(f"<th>{html.escape(c)}</th>" for c in header)
    b = "".join("<tr>" + "".join(f"<td>{html.escape(_fmt(v))}</td>" for v in r) + "</tr>"
                for r in rows)
    return f"<table><thead><tr>{h}</tr></thead><tbody>{b}</tbody></table>"


_CSS = """
body{font-family:sans-serif;max-width:1100px;margin:1.5em auto;padding:0 1em;color:#222}
h1{font-size:1.5em}h2{font-size:1.15em;margin-top:1.6em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:.5em 0;font-size:.9em}
th,td{border:1px solid #ccc;padding:.25em .6em;text-align:right}
th:first-child,td:first-child{text-align:left}
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #eee}
figcaption{font-size:.85em;color:#555}.note{color:#666;font-size:.9em}
"""


def _html_page(meta, sim, n, shape, rows, diag, figures, with_truth, notes, inputs):
    esc = html.escape
    method = (meta or {}).get("method", "unknown method")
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
            parts.append(_table(["parameter", "value", "source", "default", "meaning"], prow))
    else:
        parts.append("<p class='note'>No run metadata (pass --meta META.json from "
                     "<code>irnuc correct --meta</code>).</p>")
    if sim:
        keep = [k for k in sim if not isinstance(sim[k], (dict, list))]
        parts.append("<h2>Simulation</h2>" +
                     _table(["parameter", "value"], [[k, sim[k]] for k in keep]))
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


def report(raw, corrected, stats, truth=None, out_dir="irnuc-report", meta=None, frames=None,
           state=None):
    """Writes the figures and out_dir/index.html for one run; returns the page's path.

    raw, corrected, truth: (n, h, w) arrays or sequence paths (npy memory-mapped, other
    formats read frame by frame). stats: dict from irnuc.correct() or the CSV path of
    ``irnuc correct --stats``. meta: dict or path of ``irnuc correct --meta`` JSON (method,
    params, citation shown on the page). frames: 1-based frame numbers to show (default:
    the paper's 10, 100, 1000, ... within the sequence, and the last one). state: path of a
    saved filter state (.irnuc) whose gain and offset maps are added.
    Raises ValueError for inconsistent inputs and OSError for unreadable files; nothing is
    left in out_dir then.
    """
    from . import metrics

    out_dir = os.path.abspath(os.fsdecode(out_dir))
    rs = Sequence(raw, "raw")
    cs = Sequence(corrected, "corrected")
    ts = Sequence(truth, "truth") if truth is not None else None
    n = len(rs)
    if len(cs) != n:
        raise ValueError(f"raw has {n} frames but corrected has {len(cs)}")
    if ts is not None and len(ts) != n:
        raise ValueError(f"raw has {n} frames but truth has {len(ts)}")
    st = read_stats(stats)
    md = read_meta(meta)
    sim = None
    if ts is not None and ts.path and os.path.exists(ts.path + ".json"):
        sim = read_meta(ts.path + ".json")  # the sidecar `irnuc simulate` writes
    selected = select_frames(n, frames)

    # Metrics per frame, computed in C++ while streaming (bounded memory for long sequences).
    t_src = ts.source if ts is not None else None
    ev_raw = metrics.evaluate(rs.source, t_src)
    ev_cor = metrics.evaluate(cs.source, t_src)
    shape = rs.frame_shape

    with replacing_folder(out_dir, marker="index.html") as tmp:
        figures, notes = [], []
        _frame_figures(rs, cs, ts, selected, tmp, figures)
        x = np.asarray(st["frame"], dtype=np.float64) + 1  # 1-based, like the frame panels
        if _has_values(st["mean_p_gain"], st["mean_p_bias"]):
            _series_figure(x, st, ["mean_p_gain", "mean_p_bias"],
                           ["P_AA (gain variance)", "P_BB (bias variance)"],
                           ["mean P_AA (gain²)", "mean P_BB (DN²)"],
                           "Diagonal of the error covariance P_k", "covariance.png",
                           "Mean over pixels of the diagonal elements of P_k versus frame, log "
                           "scale (cf. the paper's Figs 3a, 6a, 9a).", tmp, figures)
        else:
            notes.append("The method keeps no error covariance: no P_k figure.")
        if _has_values(st["mean_k_gain"], st["mean_k_bias"]):
            _series_figure(x, st, ["mean_k_gain", "mean_k_bias"],
                           ["K_A (gain update per DN)", "K_B (bias update)"],
                           ["mean K_A (1/DN)", "mean K_B"],
                           "Kalman gain K_k", "kalman_gain.png",
                           "Mean over pixels of the Kalman gain versus frame, log scale (cf. the "
                           "paper's Figs 3b, 6b, 9b).", tmp, figures)
        else:
            notes.append("The method has no Kalman gain: no K_k figure.")
        xm = np.asarray(ev_raw["frame"], dtype=np.float64) + 1
        if ts is not None:
            _metric_figure(xm, ev_raw["rmse"], ev_cor["rmse"], "RMSE (DN)",
                           "RMSE against the truth", "rmse.png",
                           "Root mean squared error of the raw and corrected frames against the "
                           "truth, log scale (cf. the paper's Figs 3c, 6c).", tmp, figures,
                           log=True)
            _metric_figure(xm, ev_raw["q"], ev_cor["q"], "Q (eq. 9)", "Q index against the truth",
                           "q.png", "The paper's Q factor (eq. 9) of the raw and corrected frames "
                           "against the truth; 1 is a perfect match (cf. Figs 3d, 6d).", tmp,
                           figures)
        else:
            _metric_figure(xm, ev_raw["roughness"], ev_cor["roughness"], "roughness",
                           "Roughness (no truth)", "roughness.png",
                           "Roughness |h*f|_1 + |h^T*f|_1 over |f|_1 of the raw and corrected "
                           "frames: lower is smoother (a truth-free measure).", tmp, figures)
            _metric_figure(xm, ev_raw["colnoise"], ev_cor["colnoise"], "column noise (DN)",
                           "Column noise (no truth)", "colnoise.png",
                           "Standard deviation of the column means about their 9-column moving "
                           "average: residual vertical stripes.", tmp, figures)
        if state is not None:
            _state_figure(state, tmp, figures)
        rows, diag = _summaries(ev_raw, ev_cor, st, ts is not None)
        inputs = [("raw", rs.path or "array"), ("corrected", cs.path or "array"),
                  ("stats", "dict" if isinstance(stats, dict) else os.fsdecode(stats))]
        if ts is not None:
            inputs.append(("truth", ts.path or "array"))
        page = _html_page(md, sim, n, shape, rows, diag, figures, ts is not None, notes, inputs)
        with replacing_file(os.path.join(tmp, "index.html"), "w", encoding="utf-8") as f:
            f.write(page)
        summary = {"frames": n, "width": int(shape[1]), "height": int(shape[0]),
                   "selected_frames": selected, "with_truth": ts is not None,
                   "metrics": rows, "diagnostics": diag, "figures": figures,
                   "method": (md or {}).get("method")}
        with replacing_file(os.path.join(tmp, "summary.json"), "w", encoding="utf-8") as f:
            json.dump(summary, f, indent=2, allow_nan=True)
            f.write("\n")
    return os.path.join(out_dir, "index.html")


def main(argv=None):
    """The command line (what ``irnuc report`` and ``irnuc demo`` run). Exit status 0 on
    success, 1 for usage errors, 2 when the inputs cannot be read or are inconsistent."""
    p = argparse.ArgumentParser(prog="python -m irnuc.report",
                                description="PNG figures like the paper's and an HTML page for a "
                                            "correction run")
    p.add_argument("--raw", required=True, help="raw sequence")
    p.add_argument("--corrected", required=True, help="corrected sequence")
    p.add_argument("--stats", required=True, help="per-frame CSV from `irnuc correct --stats`")
    p.add_argument("--truth", help="truth sequence (adds the RMSE and Q figures)")
    p.add_argument("--meta", help="run metadata JSON from `irnuc correct --meta`")
    p.add_argument("--frames", help="comma-separated 1-based frame numbers to show")
    p.add_argument("--state", help="saved filter state (.irnuc): adds its gain and offset maps")
    p.add_argument("-o", "--output", default="irnuc-report", help="output folder")
    try:
        a = p.parse_args(argv)
    except SystemExit as e:
        return 1 if e.code else 0
    try:
        frames = [int(s) for s in a.frames.split(",") if s.strip()] if a.frames else None
    except ValueError:
        print(f"irnuc report: error: --frames expects numbers like 10,100,1000, got {a.frames!r}",
              file=sys.stderr)
        return 1
    try:
        report(a.raw, a.corrected, a.stats, truth=a.truth, out_dir=a.output, meta=a.meta,
               frames=frames, state=a.state)
    except (OSError, ValueError) as e:
        print(f"irnuc report: error: {e}", file=sys.stderr)
        return 2
    return 0
