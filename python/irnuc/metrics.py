# SPDX-License-Identifier: Apache-2.0
"""Per-frame image quality metrics (the paper's eqs 8 and 9 and companions), computed in C++.

Every function takes frames as uint8, uint16 or float32 arrays. A 2-D frame (pair) gives a
float; an (n, h, w) sequence gives a 1-D float64 array with one value per frame. A 2-D truth
paired with a 3-D test (or the reverse) is reused for every frame. Sums are in double
precision; the definitions are those of include/irnuc/metrics.hpp, and the functions, like
``METRICS`` and evaluate()'s keys, come from its metric table (``irnuc.metric_table()``):

    NAME(truth, test, peak=None, window=8)   a metric that needs a truth (psnr reads `peak`,
                                             default as ``irnuc evaluate``; uqi `window`)
    NAME(frame)                              a truth-free metric of one frame
    NAME(frames)                             a temporal one of an (n, h, w) sequence, per
                                             frame (NaN for frame 0)

sharpness_ratio(raw, corrected) and scene_leak(raw, corrected) read a correction against its
raw input; evaluate(test, truth=None, peak=None) gives every metric per frame, like
``irnuc evaluate``. The metrics (generated from the table):
"""

from . import _irnuc


def metric_table():
    """Every metric of the C++ table, in CSV column order: a list of dicts (name, unit, better
    'lower'/'higher'/'near_raw', needs 'truth'/'none'/'raw', temporal, term, role, meaning,
    computed, label, figure, caption, log_axis, in_compare, compare, over, demo)."""
    return _irnuc.metric_table()


#: name -> the metric's table entry (a dict, see metric_table()).
METRICS = {m["name"]: m for m in metric_table()}


def of_role(role):
    """The table entry holding `role` ('truth_error', 'truth_match', 'texture', 'stripes',
    'detail' or 'leak'; see MetricRole in include/irnuc/metrics.hpp). KeyError for another."""
    for m in METRICS.values():
        if role != "none" and m["role"] == role:
            return m
    raise KeyError(f"no metric has the role {role!r}")

#: The columns of evaluate() and of ``irnuc evaluate --csv``, in order.
COLUMNS = ("frame",) + tuple(n for n, m in METRICS.items() if m["needs"] != "raw")


def _describe(m):
    unit = f", {m['unit']}" if m["unit"] else ""
    return f"{m['meaning'][0].upper()}{m['meaning'][1:]}{unit}: {m['computed']}."


def _metric_function(m):
    name = m["name"]
    if m["needs"] == "truth":
        def f(truth, test, peak=None, window=8):
            return _irnuc._metric(name, truth, test, peak=peak, window=int(window))
    elif m["temporal"]:
        def f(frames):
            return _irnuc._metric(name, frames)
    else:
        def f(frame):
            return _irnuc._metric(name, frame)
    f.__name__ = f.__qualname__ = name
    f.__doc__ = _describe(m)
    return f


_GENERATED = [n for n, m in METRICS.items() if m["needs"] != "raw"]
for _n in _GENERATED:
    globals()[_n] = _metric_function(METRICS[_n])
del _n
__doc__ += "".join(f"    {n:<11} {_describe(m)}\n" for n, m in METRICS.items())

__all__ = _GENERATED + ["sharpness_ratio", "scene_leak", "COLUMNS", "METRICS", "metric_table",
                        "of_role", "evaluate", "summary"]


def sharpness_ratio(raw, corrected, frames=None):
    """How much of the raw's frame-to-frame scene detail the correction kept: the mean
    sharpness() of `corrected` over that of `raw`, over `frames` (a slice or index array;
    default every frame but the first). About 1: kept; < 1: blurred or burned in; > 1: flicker.
    raw and corrected are (n, h, w) sequences, or per-frame sharpness arrays already computed.
    """
    import numpy as np

    def values(x):
        a = np.asarray(x)
        return a.astype(np.float64) if a.ndim == 1 else sharpness(a)

    r, c = values(raw), values(corrected)
    if r.shape != c.shape:
        raise ValueError(f"raw has {r.size} frames, corrected {c.size}")
    sel = slice(1, None) if frames is None else frames
    rm, cm = float(np.mean(r[sel])), float(np.mean(c[sel]))
    if not (np.isfinite(rm) and np.isfinite(cm)) or rm == 0:
        return float("nan")
    return cm / rm


def scene_leak(raw, corrected, frames=None):
    """How much of the scene's frame-to-frame change leaks into the correction: the mean
    sharpness() of corrected - raw over the mean sharpness() of raw, over `frames` (default every
    frame but the first). 0 for the identity and for a static offset pattern (the correction
    does not change); larger when the correction blurs the scene or its estimate follows it.
    raw, corrected: (n, h, w) sequences of the same shape (as irnuc evaluate --raw computes it).
    """
    import numpy as np

    r = np.asarray(raw)
    c = np.asarray(corrected)
    if r.shape != c.shape or r.ndim != 3:
        raise ValueError(f"raw {r.shape} and corrected {c.shape} must be equal (n, h, w) shapes")
    leak = sharpness(c.astype(np.float32) - r.astype(np.float32))
    return sharpness_ratio(sharpness(r), leak, frames=frames)


def evaluate(test, truth=None, peak=None, **hints):
    """Every metric per frame of `test` against `truth` (optional), like ``irnuc evaluate``.

    test, truth: (n, h, w) or (h, w) arrays, or sequence paths (read frame by frame; raw files
    take the irnuc.read hints). Returns a dict of 1-D arrays with the COLUMNS of
    ``irnuc evaluate --csv``: frame and every metric that needs no raw input (those that
    need a truth NaN without one, the temporal ones NaN for frame 0). Raises ValueError
    (irnuc.DataError) when the shapes or lengths differ.
    """
    return _irnuc._evaluate(test, truth, peak, **hints)


def summary(values):
    """(first, mean of the last 10 %) of a per-frame series, as the CLI summarises metrics.

    The last 10 % is at least one frame; NaN entries propagate (a NaN column stays NaN).
    """
    import numpy as np

    v = np.asarray(values, dtype=np.float64)
    if v.size == 0:
        return float("nan"), float("nan")
    k = max(1, v.size // 10)
    return float(v[0]), float(np.mean(v[-k:]))
