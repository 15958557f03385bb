# SPDX-License-Identifier: Apache-2.0
"""Side-by-side frame pictures and correction maps for judging a correction by eye, shared by
``irnuc report``, ``irnuc compare --report`` and bench/suite.py.

    strip_png(path, panels, title)       one row (or rows) of frames, one display stretch
    correction_png(path, maps, title)    corrected - raw maps, each on its own symmetric scale
    pick_frames(change, given)           the frames to show: given ones, a still and a moving one
    bin2(frame)                          2x2 binning for large frames

Figures use matplotlib's object-oriented API on the Agg canvas (no pyplot state) and are
written under a temporary name and renamed into place.
"""

import numpy as np

from ._atomic import save_figure

__all__ = ["strip_png", "correction_png", "pick_frames", "bin2", "PANEL_IN", "MAX_COLUMNS"]

PANEL_IN = 3.2      #: width of one panel, inches (100 dpi)
MAX_COLUMNS = 4     #: panels per row; more panels wrap onto further rows


def _figure(size_in):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size_in, dpi=100)
    FigureCanvasAgg(fig)
    return fig


def bin2(f):
    """The 2x2 binned mean of a 2-D frame (an odd last row or column is dropped)."""
    h, w = f.shape[0] // 2 * 2, f.shape[1] // 2 * 2
    f = np.asarray(f[:h, :w], dtype=np.float32)
    return 0.25 * (f[0::2, 0::2] + f[1::2, 0::2] + f[0::2, 1::2] + f[1::2, 1::2])


def pick_frames(change, given=()):
    """[(frame, label)]: the `given` 0-based frames ("chosen"), then the "still" and the "moving"
    frame: the least and the most raw frame-to-frame `change` (per frame: the raw's metric of
    the table's detail role, irnuc.metrics.of_role("detail")), searched over frames max(1, n // 4) .. n - 1 so that a correction has had time to
    settle. Duplicates are dropped. The same rule as ``irnuc compare --report``.
    Raises ValueError for a given frame outside 0..n-1.
    """
    s = np.asarray(change, dtype=np.float64)
    n = s.size
    out = []

    def add(k, label):
        if all(k != o[0] for o in out):
            out.append((int(k), label))

    for k in given:
        if not 0 <= int(k) < n:
            raise ValueError(f"frame {k} is outside 0..{n - 1} (frame numbers are 0-based)")
        add(int(k), "chosen")
    lo = max(1, n // 4)
    window = s[lo:]
    ok = np.isfinite(window)
    if ok.any():
        idx = np.nonzero(ok)[0]
        add(lo + idx[np.argmin(window[idx])], "still")
        add(lo + idx[np.argmax(window[idx])], "moving")
    if not out:
        add(n - 1, "last")
    return out


def _grid(count):
    cols = min(count, MAX_COLUMNS)
    rows = (count + cols - 1) // cols
    return rows, cols


def strip_png(path, panels, title, stretch_from=None):
    """Writes panels [(label, 2-D array)] side by side with one display stretch: the 1st-99th
    percentile of the panel labelled `stretch_from` (default: "truth" if present, else the
    first panel), so every panel is shown exactly as bright as the reference and the visible
    differences are the corrections. More than MAX_COLUMNS panels wrap onto further rows.
    Returns (lo, hi), the stretch in DN."""
    labels = dict(panels)
    key = stretch_from if stretch_from in labels else ("truth" if "truth" in labels else None)
    ref = np.asarray(labels[key] if key is not None else panels[0][1], dtype=np.float64)
    finite = ref[np.isfinite(ref)]
    lo, hi = np.percentile(finite, [1, 99]) if finite.size else (0.0, 1.0)
    if not hi > lo:
        hi = lo + 1.0
    h, w = panels[0][1].shape
    rows, cols = _grid(len(panels))
    ph = PANEL_IN * h / w
    head = 0.45
    fig = _figure((PANEL_IN * cols, rows * (ph + 0.3) + head))
    for i, (label, img) in enumerate(panels):
        ax = fig.add_subplot(rows, cols, i + 1)
        ax.imshow(img, cmap="gray", vmin=lo, vmax=hi, interpolation="nearest")
        ax.set_title(label, fontsize=10)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle(title, fontsize=10, x=0.005, ha="left")
    total = rows * (ph + 0.3) + head
    fig.subplots_adjust(left=0.002, right=0.998, bottom=0.01, top=1 - head / total,
                        wspace=0.02, hspace=0.3 / (ph + 0.3))
    save_figure(fig, path)
    return float(lo), float(hi)


def correction_amplitude(m):
    """The half-range of a correction map's colour scale: the 99.5th percentile of |map| (DN),
    1 for a map that is 0 or not finite everywhere."""
    v = np.abs(np.asarray(m, dtype=np.float64))
    v = v[np.isfinite(v)]
    amp = float(np.percentile(v, 99.5)) if v.size else 1.0
    return amp if amp > 0 else 1.0


def correction_png(path, maps, title):
    """Writes maps [(label, 2-D corrected - raw)] side by side, each on its own diverging colour
    scale symmetric about 0 (±correction_amplitude() of that map, in its title and on its own
    colour bar): one scale for all would be set by the method that corrects the most, and the
    pattern a gentler method learned would look blank. A method that learned the fixed pattern
    shows stripes and pixel noise; one that burned the scene in shows the scene's outlines
    (negated). Returns the half-ranges in DN, one per map."""
    amps = [correction_amplitude(m) for _, m in maps]
    h, w = maps[0][1].shape
    rows, cols = _grid(len(maps))
    ph = PANEL_IN * h / w
    head = 0.45
    bar = 0.45  # each panel's colour bar, inches
    total = rows * (ph + 0.3) + head
    width = (PANEL_IN + bar) * cols
    fig = _figure((width, total))
    for i, ((label, m), amp) in enumerate(zip(maps, amps)):
        ax = fig.add_subplot(rows, cols, i + 1)
        im = ax.imshow(m, cmap="RdBu_r", vmin=-amp, vmax=amp, interpolation="nearest")
        ax.set_title(f"{label}  (±{amp:.3g} DN)", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
        fig.colorbar(im, ax=ax, fraction=0.05, pad=0.01).ax.tick_params(labelsize=7)
    fig.suptitle(title, fontsize=10, x=0.005, ha="left")
    fig.subplots_adjust(left=0.002, right=0.97, bottom=0.01, top=1 - head / total,
                        wspace=0.3, hspace=0.3 / (ph + 0.3))
    save_figure(fig, path)
    return amps
