#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Registration accuracy of `structured` against the simulator's true camera path, on the
sequences of bench/parts_eval.py (320x240 windows of infrared100 images, 400 frames, 14-bit,
sigma_A 0.08, sigma_B 250 DN, sigma_V 8 DN, seed 7; "main" with the pattern, "null" without).
Prints one line per sequence:

  * pos: RMS error (px, x and y errors pooled) of the registered position (diagnostics
    position-x/position-y) against the true displacement since frame 0 (the trajectory's
    corner minus frame 0's), over the tracked frames; its mean error (bias) per axis; the
    share of frames tracked;
  * pair: RMS error (px, pooled) of each learnt pair's registered shift (pair-dx/pair-dy)
    against the true displacement between the frame and frame - pair-lag; the number of pairs;
    the same RMS over the pairs of the second half of the sequence (the pattern learnt).

    PYTHONPATH=build/python /usr/bin/python3 bench/registration_eval.py \\
        --motions pan,slow,stopgo,jitter --images 101,104,108 --kinds main,null

--params k=v,... sets structured's parameters (snake_case). Sequences are cached as .npz in
--cache (default /dev/shm/irnuc-registration-eval).
"""
import argparse
import os
import pathlib
import sys

import numpy as np

import irnuc

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "bench"))
from parts_eval import add_suite_options, suite_kwargs, suite_setup  # noqa: E402


def sequence(cache, img_dir, kind, im, mo, frames, size="320x240", noise=8.0):
    """raw (n, h, w) u16 and the true corner x, y (n,) of one suite sequence, cached."""
    wh = tuple(int(v) for v in size.split("x"))
    tag = "" if (wh, noise) == ((320, 240), 8.0) else f"-{size}-n{noise:g}"
    f = pathlib.Path(cache) / f"{kind}-{im}-{mo}-{frames}{tag}.npz"
    if not f.exists():
        r = irnuc.simulate(**suite_kwargs(img_dir, kind, im, mo, frames, wh, noise),
                           trajectory=True)
        t = r[-1]
        tmp = f.with_suffix(".tmp.npz")
        np.savez(tmp, raw=r[0], x=t["x"], y=t["y"])
        os.replace(tmp, f)
    z = np.load(f)
    return z["raw"], z["x"], z["y"]


def rms(e):
    return float(np.sqrt(np.mean(np.square(e)))) if e.size else float("nan")


def measure(raw, tx, ty, params):
    """The table's numbers for one sequence (see the module docstring)."""
    _, s = irnuc.correct(raw, "structured", **params)
    px, py = s["position_x"], s["position_y"]
    ok = np.isfinite(px) & np.isfinite(py)
    ex, ey = px[ok] - (tx[ok] - tx[0]), py[ok] - (ty[ok] - ty[0])
    out = dict(tracked=float(np.mean(ok)), pos=rms(np.concatenate([ex, ey])),
               bias_x=float(np.mean(ex)) if ex.size else float("nan"),
               bias_y=float(np.mean(ey)) if ey.size else float("nan"))
    frame = s["frame"].astype(np.int64)
    lag = s["pair_lag"].astype(np.int64)
    sel = (s["paired"] > 0.5) & (lag > 0)
    i, j = frame[sel], frame[sel] - lag[sel]
    dx, dy = s["pair_dx"][sel] - (tx[i] - tx[j]), s["pair_dy"][sel] - (ty[i] - ty[j])
    late = i >= len(frame) // 2
    out.update(pair=rms(np.concatenate([dx, dy])), pairs=int(sel.sum()),
               late=rms(np.concatenate([dx[late], dy[late]])))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--motions", default="pan,slow,stopgo,jitter")
    add_suite_options(ap, "/dev/shm/irnuc-registration-eval", "k=v,... for structured (snake_case)")
    a = ap.parse_args()
    setup = suite_setup(a, "registration_eval")
    if setup is None:
        return 0
    img_dir, params = setup
    print(f"{'kind':5s} {'img':3s} {'motion':7s} | {'pos px':>7s} {'bias x':>7s} {'bias y':>7s} "
          f"{'tracked':>7s} | {'pair px':>7s} {'pairs':>5s} {'2nd half':>8s}")
    for kind in a.kinds.split(","):
        for mo in a.motions.split(","):
            for im in a.images.split(","):
                raw, tx, ty = sequence(a.cache, img_dir, kind, im, mo, a.frames, a.size, a.noise)
                r = measure(raw, tx, ty, params)
                print(f"{kind:5s} {im:3s} {mo:7s} | {r['pos']:7.3f} {r['bias_x']:+7.3f} "
                      f"{r['bias_y']:+7.3f} {r['tracked']:7.1%} | {r['pair']:7.3f} "
                      f"{r['pairs']:5d} {r['late']:8.3f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
