#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Null test and pattern suite of issue 28 (the `structured` method and its rivals): 320x240
windows of infrared100 images over every motion profile, 14-bit, sigma_A 0.08, sigma_B 250 DN,
sigma_V 8 DN, seed 7 (--size and --noise change the last two); the "main" set with the pattern, "+lf" with wide shading and bands on top,
the "null" set on a perfect camera (raw = truth + 8 DN of noise). Prints one line per sequence:
the RMSE (DN) against the truth of frame 0 and the mean of the last 10 % of frames, raw and each
method with its wall time.

    PYTHONPATH=build/python /usr/bin/python3 bench/parts_eval.py \\
        --methods structured,kalman-robust,kalman-mr,kalman,lms --images 101,104,108

Simulated sequences are cached as .npz in --cache (default /dev/shm/irnuc-parts-eval).
"""
import argparse
import os
import pathlib
import sys
import time

import numpy as np

import irnuc
import irnuc.metrics as M

REPO = pathlib.Path(__file__).resolve().parents[1]
LF = dict(shading_sigma=150.0, shading_cell=64.0, bands_sigma=60.0, bands_width=25.0)
#: The error against the truth (RMSE): the metric of the table's truth_error role.
ERROR = getattr(M, M.of_role("truth_error")["name"])


def suite_kwargs(img_dir, kind, im, mo, frames, size=(320, 240), noise=8.0):
    """irnuc.simulate's keywords for one sequence of the suite: kind "main" or "null", image
    number `im` of infrared100 in img_dir ("sN": the built-in synthetic scene with seed N),
    motion `mo` (a "+lf" suffix adds LF); the suite's frame size and temporal noise (DN) unless
    told."""
    kw = dict(size=size, frames=frames, bits=14, gain_sigma=0.08, bias_sigma=250.0,
              noise_sigma=noise, motion=mo.replace("+lf", ""), seed=7)
    if str(im).startswith("s"):  # "sN": the built-in synthetic scene, seed N
        kw["seed"] = int(str(im)[1:])
    else:
        kw["scene"] = irnuc.read_image(str(pathlib.Path(img_dir) / f"{im}.png"))
    if kind == "null":
        kw["no_pattern"] = True
    if mo.endswith("+lf"):
        kw.update(LF)
    return kw


def add_suite_options(ap, cache, params_help):
    """The options that choose the suite's sequences, shared with registration_eval.py."""
    ap.add_argument("--images", default="101,104,108")
    ap.add_argument("--frames", type=int, default=400)
    ap.add_argument("--kinds", default="main,null")
    ap.add_argument("--size", default="320x240", help="frame size WxH (the suite's: 320x240)")
    ap.add_argument("--noise", type=float, default=8.0,
                    help="temporal noise, DN (the suite's: 8)")
    # The shared data beside the clone, or /work/shared/data from a worktree under /work/wt.
    data = REPO.parent / "shared" / "data"
    ap.add_argument("--data", default=str(data if data.is_dir() else "/work/shared/data"))
    ap.add_argument("--cache", default=cache)
    ap.add_argument("--params", default="", help=params_help)


def suite_setup(a, prog):
    """(infrared100 folder, parameters of --params) with the cache made, or None when the data
    is absent (said on stderr)."""
    params = {}
    for kv in filter(None, a.params.split(",")):
        k, v = kv.split("=")
        params[k] = float(v)
    img_dir = pathlib.Path(a.data) / "infrared100"
    if not img_dir.is_dir():
        print(f"{prog}: {img_dir} is absent: nothing to measure", file=sys.stderr)
        return None
    os.makedirs(a.cache, exist_ok=True)
    return img_dir, params


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--methods", default="structured,kalman-robust")
    ap.add_argument("--motions", default="pan,slow,stopgo,jitter,zoom,still,pan+lf,slow+lf,jitter+lf")
    add_suite_options(ap, "/dev/shm/irnuc-parts-eval", "k=v,... for the first method (snake_case)")
    a = ap.parse_args()
    setup = suite_setup(a, "parts_eval")
    if setup is None:
        return 0
    img_dir, params = setup
    methods = a.methods.split(",")
    for kind in a.kinds.split(","):
        for im in a.images.split(","):
            for mo in a.motions.split(","):
                lf = mo.endswith("+lf")
                if lf and kind == "null":
                    continue
                size = tuple(int(v) for v in a.size.split("x"))
                tag = "" if (size, a.noise) == ((320, 240), 8.0) else f"-{a.size}-n{a.noise:g}"
                f = pathlib.Path(a.cache) / f"{kind}-{im}-{mo}-{a.frames}{tag}.npz"
                if not f.exists():
                    r = irnuc.simulate(**suite_kwargs(img_dir, kind, im, mo, a.frames, size,
                                                      a.noise))
                    tmp = f.with_suffix(".tmp.npz")
                    np.savez(tmp, raw=r[0], truth=r[1])
                    os.replace(tmp, f)
                z = np.load(f)
                raw, truth = z["raw"], z["truth"]
                k = max(1, raw.shape[0] // 10)
                rr = ERROR(truth, raw)
                line = f"{kind:5s} {im} {mo:10s} raw {rr[0]:7.1f} {np.mean(rr[-k:]):7.1f} |"
                for i, meth in enumerate(methods):
                    t0 = time.time()
                    c, _ = irnuc.correct(raw, meth, **(params if i == 0 else {}))
                    dt = time.time() - t0
                    rm = ERROR(truth, c)
                    line += f" {meth} {rm[0]:6.1f} {np.mean(rm[-k:]):6.1f} ({dt:.1f}s) |"
                print(line, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
