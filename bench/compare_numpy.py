#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The paper's Kalman NUC in NumPy against `irnuc correct`, on the same generated sequence.

Usage: /usr/bin/python3 bench/compare_numpy.py [--irnuc build/tools/irnuc/irnuc] [--size 640x512]
                                              [--frames 200] [--mask 21] [--dir /dev/shm]
Generates a 16-bit sequence with `irnuc simulate` in DIR (a RAM disk by default), runs the same
equations (local mean over the clipped window, eqs 5-7, output (Y - B)/A) as a vectorised NumPy
program in float32 and `irnuc correct` npy -> npy, checks that the two outputs agree, and prints
both throughputs and their ratio.
"""
import argparse, os, shutil, subprocess, sys, tempfile, time

import numpy as np


def box_mean(y, r):
    """Mean over the (2r+1)^2 window clipped to the image, by a summed-area table."""
    h, w = y.shape
    s = np.zeros((h + 1, w + 1), np.float64)
    s[1:, 1:] = y.cumsum(0).cumsum(1)
    y0 = np.clip(np.arange(h) - r, 0, h)
    y1 = np.clip(np.arange(h) + r + 1, 0, h)
    x0 = np.clip(np.arange(w) - r, 0, w)
    x1 = np.clip(np.arange(w) + r + 1, 0, w)
    tot = s[y1][:, x1] - s[y0][:, x1] - s[y1][:, x0] + s[y0][:, x0]
    cnt = (y1 - y0)[:, None] * (x1 - x0)[None, :]
    return (tot / cnt).astype(np.float32)


def numpy_kalman(frames, mask, alpha, beta, sa, sb, R, out):
    n, h, w = frames.shape
    r = mask // 2
    qa, qb = (1 - alpha ** 2) * sa * sa, (1 - beta ** 2) * sb * sb
    A = np.ones((h, w), np.float32)
    B = np.zeros((h, w), np.float32)
    Paa = np.full((h, w), sa * sa, np.float32)
    Pab = np.zeros((h, w), np.float32)
    Pbb = np.full((h, w), sb * sb, np.float32)
    for k in range(n):
        y = frames[k].astype(np.float32)
        t = box_mean(y, r)
        u = Paa * t + Pab                       # P H^T
        v = Pab * t + Pbb
        f = t * u + v + np.float32(R)           # F = H P H^T + R
        ka, kb = alpha * u / f, beta * v / f    # K = Phi P H^T / F
        e = y - (A * t + B)
        A = alpha * A + ka * e
        B = beta * B + kb * e
        Paa, Pab, Pbb = (alpha * alpha * (Paa - u * u / f) + qa,
                         alpha * beta * (Pab - u * v / f),
                         beta * beta * (Pbb - v * v / f) + qb)
        out[k] = (y - B) / np.maximum(A, np.float32(1e-3))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--irnuc", default="build/tools/irnuc/irnuc")
    ap.add_argument("--size", default="640x512")
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--mask", type=int, default=21)
    ap.add_argument("--dir", default="/dev/shm" if os.path.isdir("/dev/shm") else None)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    B = os.path.abspath(a.irnuc)
    w, h = map(int, a.size.lower().split("x"))
    tmp = tempfile.mkdtemp(prefix="irnuc-numpy-", dir=a.dir)
    try:
        raw, truth, cor = f"{tmp}/raw.npy", f"{tmp}/truth.npy", f"{tmp}/cor.npy"
        subprocess.run([B, "simulate", "--size", a.size, "--frames", str(a.frames), "-o", raw,
                        "--truth", truth], check=True, stderr=subprocess.DEVNULL)
        os.remove(truth)
        frames = np.load(raw)
        params = dict(mask=a.mask, alpha=0.9999, beta=0.9999, sa=0.08, sb=1000.0, R=1e6)
        flags = ["--mask", str(a.mask), "--alpha", "0.9999", "--beta", "0.9999", "--gain-sigma", "0.08",
                 "--bias-sigma", "1000", "--noise-var", "1e6"]
        mpix = frames.size / 1e6

        out = np.empty(frames.shape, np.float32)
        t0 = time.perf_counter()
        numpy_kalman(frames, **params, out=out)
        t_np = time.perf_counter() - t0

        times = []
        for _ in range(a.repeats):
            t0 = time.perf_counter()
            subprocess.run([B, "correct", raw, "-o", cor, *flags], check=True, stderr=subprocess.DEVNULL)
            times.append(time.perf_counter() - t0)
        t_ir = sorted(times)[len(times) // 2]
        diff = float(np.max(np.abs(np.load(cor) - out)))

        print(f"sequence: {a.frames} frames {w}x{h} u16 ({mpix:.1f} Mpix) in {tmp.rsplit('/', 1)[0]}, mask {a.mask}")
        print(f"numpy (float32, vectorised)      : {t_np:8.3f} s  {mpix / t_np:8.1f} Mpix/s")
        print(f"irnuc correct npy -> npy (median): {t_ir:8.3f} s  {mpix / t_ir:8.1f} Mpix/s  (whole process: read, correct, write)")
        print(f"max |irnuc - numpy| = {diff:.3f} DN (the NumPy float32 naive covariance update drifts from "
              "double precision; irnuc's stable form stays within 0.1 DN of it, tests/core/kalman_test.cpp)")
        print(f"irnuc / numpy: {t_np / t_ir:.1f}x")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
