# SPDX-License-Identifier: Apache-2.0
"""Per-frame image quality metrics (the paper's eqs 8 and 9 and companions), computed in C++.

Every function takes frames as uint8, uint16 or float32 arrays. A 2-D frame (pair) gives a
float; an (n, h, w) sequence gives a 1-D float64 array with one value per frame. A 2-D truth
paired with a 3-D test (or the reverse) is reused for every frame. Sums are in double
precision; the definitions are those of include/irnuc/metrics.hpp.

Reference metrics, (truth, test):
    rmse        sqrt(mean((t - c)^2)), DN; 0 when identical
    rmse_paper  the paper's eq. 8 as printed, rmse / sqrt(pixels)
    q           the paper's eq. 9 (Wang-Bovik Q with global statistics); 1 when identical
    uqi         Wang-Bovik universal quality index over window x window windows
    psnr        10 log10(peak^2 / MSE), dB; peak defaults as `irnuc evaluate` (255 for
                uint8, 65535 for uint16, else the smallest 2^b - 1 above the truth's maximum)
No-reference metrics, (frame):
    roughness   (|h * f|_1 + |h^T * f|_1) / |f|_1, h = [1, -1]
    colnoise    std of the column means minus their 9-column moving average, DN
    rownoise    the same over rows
Sequence measure, (frames):
    sharpness   per frame, the RMS of the spatial band-pass (3x3 minus 17x17 box mean) of the
                difference from the previous frame, DN (NaN for frame 0). The static fixed
                pattern cancels in the difference, so sharpness_ratio(raw, corrected) tells
                whether a correction kept the scene detail (about 1), blurred it or burned
                the scene in (< 1) or added flicker (> 1). Roughness and column noise reward
                blur; this penalises it. scene_leak(raw, corrected) applies the same band-pass
                to the correction's own change (corrected - raw): about 0 when the correction
                learned only the static pattern, larger when it follows the scene.
evaluate(test, truth=None, peak=None) gives all of them per frame, like ``irnuc evaluate``.
"""

from . import _irnuc

__all__ = ["rmse", "rmse_paper", "q", "uqi", "psnr", "roughness", "colnoise", "rownoise",
           "sharpness", "sharpness_ratio", "scene_leak", "COLUMNS", "evaluate", "summary"]

#: The columns of evaluate() and of ``irnuc evaluate --csv``, in order.
COLUMNS = ("frame", "rmse", "rmse_paper", "q", "uqi", "psnr", "roughness", "colnoise", "rownoise",
           "sharpness")


def rmse(truth, test):
    """Root mean squared error, DN."""
    return _irnuc._metric("rmse", truth, test)


def rmse_paper(truth, test):
    """The paper's eq. 8 exactly as printed: (1/n) sqrt(sum (t - c)^2)."""
    return _irnuc._metric("rmse_paper", truth, test)


def q(truth, test):
    """The paper's eq. 9: Q index over the whole frame, in [-1, 1], 1 iff identical."""
    return _irnuc._metric("q", truth, test)


def uqi(truth, test, window=8):
    """Wang & Bovik's universal quality index averaged over window x window windows."""
    return _irnuc._metric("uqi", truth, test, window=int(window))


def psnr(truth, test, peak=None):
    """Peak signal-to-noise ratio, dB (+inf when identical)."""
    return _irnuc._metric("psnr", truth, test, peak=peak)


def roughness(frame):
    """Roughness of a frame (dimensionless, 0 for a constant image)."""
    return _irnuc._metric("roughness", frame)


def colnoise(frame):
    """Column (vertical stripe) noise, DN."""
    return _irnuc._metric("colnoise", frame)


def rownoise(frame):
    """Row (horizontal stripe) noise, DN."""
    return _irnuc._metric("rownoise", frame)


def sharpness(frames):
    """Temporal-difference sharpness per frame of an (n, h, w) sequence, DN; NaN for frame 0."""
    return _irnuc._metric("sharpness", frames)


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
    ``irnuc evaluate --csv``: frame, rmse, rmse_paper, q, uqi, psnr (NaN without a truth),
    roughness, colnoise, rownoise, sharpness (NaN for frame 0). Raises ValueError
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
