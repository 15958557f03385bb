#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Column noise, wide bands and roughness of each method on the Lynred videos (no truth), the
real-footage check of issue 28. Per video: the mean column noise over the last 10 % of its
range, the wide-band amplitude (std over columns 50..W-50 of the frames' mean column profile,
every 5th frame of the range, minus its 101-column moving average and smoothed over 9 columns:
structure 9 to 101 columns wide, which includes the scene's own mean) and the roughness over
the last 10 %, raw and each method, in the 8-bit video's levels.

    PYTHONPATH=build/python /usr/bin/python3 bench/lynred_eval.py \\
        --methods structured,kalman-robust

Needs ../shared/data/lynred (or --data) and video support (irnuc.has_video); says so and exits
0 when either is missing.
"""
import argparse
import pathlib
import sys
import time

import numpy as np

import irnuc
import irnuc.metrics as M

REPO = pathlib.Path(__file__).resolve().parents[1]
#: (file, first frame of the range): the ranges of docs/methods.md.
VIDEOS = (("car_origin_1.avi", 100), ("scene1.avi", 100))
STRIPES = getattr(M, M.of_role("stripes")["name"])
TEXTURE = getattr(M, M.of_role("texture")["name"])


def moving_average(v, n):
    """Mean over n neighbours (n odd), the border clipped like the metrics' moving averages."""
    k = n // 2
    c = np.concatenate([[0.0], np.cumsum(v, dtype=np.float64)])
    i = np.arange(v.size)
    lo, hi = np.maximum(i - k, 0), np.minimum(i + k, v.size - 1)
    return (c[hi + 1] - c[lo]) / (hi - lo + 1)


def wide_bands(frames):
    m = frames[::5].astype(np.float64).mean(axis=(0, 1))
    band = moving_average(m - moving_average(m, 101), 9)
    return float(band[50:-50].std())


def measures(frames):
    last = frames[int(len(frames) * 0.9):]
    return (float(np.mean([STRIPES(f) for f in last])), wide_bands(frames),
            float(np.mean([TEXTURE(f) for f in last])))


def main():
    data = REPO.parent / "shared" / "data"
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", default=str(data if data.is_dir() else "/work/shared/data"))
    ap.add_argument("--methods", default="structured,kalman-robust",
                    help="comma-separated; name:k=v:... sets a method's parameters")
    a = ap.parse_args()
    folder = pathlib.Path(a.data) / "lynred"
    if not folder.is_dir() or not irnuc.has_video:
        print(f"lynred_eval: skipped: {folder} is absent or irnuc has no video support")
        return 0
    print(f"{'video':14} {'method':14} {'colnoise':>9} {'wide bands':>10} {'roughness':>10} time")
    for name, first in VIDEOS:
        raw = irnuc.read(str(folder / name))
        rows = [("raw", raw[first:], 0.0)]
        for method in a.methods.split(","):
            t = time.time()
            # "name:k=v:k=v" sets parameters (snake_case), as compare's method lists do.
            name_, *kvs = method.split(":")
            out, _ = irnuc.correct(raw, name_, **{k: float(v) for k, v in
                                                  (kv.split("=") for kv in kvs)})
            rows.append((method, out[first:], time.time() - t))
        for method, frames, secs in rows:
            c, b, r = measures(frames)
            print(f"{name[:-4]:14} {method:14} {c:9.3f} {b:10.3f} {r:10.5f} {secs:.1f}s",
                  flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
