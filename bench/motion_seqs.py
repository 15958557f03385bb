#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Realistic test sequences with a known truth: a 320x240 camera window over a real clean
infrared image (../shared/data/infrared100) moving slowly, stop-and-go, jittering, zooming, or
still with moving objects; corrupted by irnuc.simulate (14-bit, sigma_A 0.08, sigma_B 250 DN,
sigma_V 8 DN). Writes NAME.npy (raw u16) and NAME.t.npy (truth f32) into the output folder.

  PYTHONPATH=build/python:python /usr/bin/python3 bench/motion_seqs.py OUT [--frames N] [--image P]
"""
import argparse
import os

import numpy as np
from PIL import Image
from scipy import ndimage

import irnuc

W, H = 320, 240


def load(path):
    img = np.asarray(Image.open(path).convert("L"), dtype=np.float64)
    lo, hi = img.min(), img.max()
    return 4096.0 + (img - lo) / max(hi - lo, 1.0) * (11469.0 - 4096.0)


def window(img, x, y, zoom=1.0):
    """The W x H window whose centre is (x, y) in image pixels, scaled by zoom (>1 magnifies)."""
    yy, xx = np.mgrid[0:H, 0:W].astype(np.float64)
    sx = x + (xx - (W - 1) / 2) / zoom
    sy = y + (yy - (H - 1) / 2) / zoom
    return ndimage.map_coordinates(img, [sy, sx], order=1, mode="reflect").astype(np.float32)


def path(kind, n, rng):
    cx, cy = 320.0, 240.0
    k = np.arange(n, dtype=np.float64)
    z = np.ones(n)
    if kind == "slow":  # about 0.3 px/frame, smooth
        x = cx + 120 * np.sin(2 * np.pi * k / 2400)
        y = cy + 70 * np.sin(2 * np.pi * k / 1700 + 0.5)
    elif kind == "stopgo":  # 120 frames still, 80 moving at ~1 px/frame
        x, y = np.empty(n), np.empty(n)
        px, py, ang = cx - 60, cy - 40, 0.3
        for i in range(n):
            if i % 200 >= 120:
                px += np.cos(ang)
                py += 0.6 * np.sin(ang)
            elif i % 200 == 0 and i:
                ang += 2.1
            x[i], y[i] = px, py
        x = np.clip(x, 170, 470)
        y = np.clip(y, 125, 355)
    elif kind == "jitter":  # ~1.5 px about a point
        x = cx + rng.normal(0, 1.5, n)
        y = cy + rng.normal(0, 1.5, n)
    elif kind == "zoom":  # slow zoom in and out about the centre, plus a slight drift
        z = 1.0 + 0.5 * (0.5 - 0.5 * np.cos(2 * np.pi * k / 500))
        x = cx + 20 * np.sin(2 * np.pi * k / 900)
        y = cy + 10 * np.sin(2 * np.pi * k / 700)
    elif kind == "still":
        x = np.full(n, cx)
        y = np.full(n, cy)
    else:
        raise ValueError(kind)
    return x, y, z


def make(kind, img, n, seed, objects=3):
    rng = np.random.default_rng(seed)
    x, y, z = path(kind, n, rng)
    truth = np.empty((n, H, W), np.float32)
    for i in range(n):
        truth[i] = window(img, x[i], y[i], z[i])
    if kind == "still":  # warm objects crossing the still view
        yy, xx = np.mgrid[0:H, 0:W]
        for j in range(objects):
            r = 8 + 4 * j
            vx, vy = (1.2 - 0.5 * j) * (1 if j % 2 == 0 else -1), 0.3 * (j - 1)
            x0, y0 = rng.uniform(0, W), rng.uniform(40, H - 40)
            val = 1500 + 500 * j
            for i in range(n):
                ox = (x0 + vx * i) % (W + 2 * r) - r
                oy = y0 + vy * i + 15 * np.sin(i / 40.0 + j)
                m = (xx - ox) ** 2 + (yy - oy) ** 2 < r * r
                truth[i][m] += val
    return truth


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--frames", type=int, default=800)
    ap.add_argument("--image", default=os.path.join(os.path.dirname(__file__),
                                                    "../../shared/data/infrared100/101.png"))
    ap.add_argument("--kinds", default="slow,stopgo,jitter,zoom,still")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    img = load(a.image)
    for s, kind in enumerate(a.kinds.split(",")):
        truth = make(kind, img, a.frames, 10 + s)
        raw, t = irnuc.simulate(scene=truth, bits=14, gain_sigma=0.08, bias_sigma=250,
                                noise_sigma=8, seed=1 + s)
        np.save(os.path.join(a.out, kind + ".npy"), raw)
        np.save(os.path.join(a.out, kind + ".t.npy"), t)
        print(kind, raw.shape, raw.min(), raw.max())


if __name__ == "__main__":
    main()
