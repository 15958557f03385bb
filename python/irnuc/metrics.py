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
evaluate(test, truth=None, peak=None) gives all of them per frame, like ``irnuc evaluate``.
"""

from . import _irnuc

__all__ = ["rmse", "rmse_paper", "q", "uqi", "psnr", "roughness", "colnoise", "rownoise",
           "COLUMNS", "evaluate", "summary"]

#: The columns of evaluate() and of ``irnuc evaluate --csv``, in order.
COLUMNS = ("frame", "rmse", "rmse_paper", "q", "uqi", "psnr", "roughness", "colnoise", "rownoise")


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


def evaluate(test, truth=None, peak=None, **hints):
    """Every metric per frame of `test` against `truth` (optional), like ``irnuc evaluate``.

    test, truth: (n, h, w) or (h, w) arrays, or sequence paths (read frame by frame; raw files
    take the irnuc.read hints). Returns a dict of 1-D arrays with the COLUMNS of
    ``irnuc evaluate --csv``: frame, rmse, rmse_paper, q, uqi, psnr (NaN without a truth),
    roughness, colnoise, rownoise. Raises ValueError (irnuc.DataError) when the shapes or
    lengths differ.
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
