#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Measures the `kalman` method over mask, alpha and R on the built-in scene and car_origin_1.

Usage: /usr/bin/python3 scripts/sweep_kalman.py [--irnuc build/tools/irnuc/irnuc] [--car PATH]
Prints one row per setting: RMSE, Q and roughness at frames 900-1000 and over the last 10% of
the simulated run, and column noise / roughness on car_origin_1 frames 500-600.
"""
import argparse, json, os, subprocess, sys, tempfile

import numpy as np


def sh(*args):
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def csv(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--irnuc", default="build/tools/irnuc/irnuc")
    ap.add_argument("--car", default=os.path.join(os.path.dirname(__file__), "../../shared/data/lynred/car_origin_1.avi"))
    ap.add_argument("--masks", default="15,21,31")
    ap.add_argument("--alphas", default="0.9999,0.99999")
    ap.add_argument("--rscales", default="0.3,1,3")
    a = ap.parse_args()
    B = os.path.abspath(a.irnuc)
    tmp = tempfile.mkdtemp(prefix="irnuc-sweep-")
    raw, truth = f"{tmp}/raw.npy", f"{tmp}/truth.npy"
    sh(B, "simulate", "-o", raw, "--truth", truth)
    car = None
    if os.path.exists(a.car):
        car = f"{tmp}/car.npy"
        dec = subprocess.run(["ffmpeg", "-v", "error", "-i", a.car, "-f", "rawvideo", "-pix_fmt", "gray16le", "-"],
                             check=True, stdout=subprocess.PIPE).stdout
        frames = np.frombuffer(dec, "<u2").reshape(-1, 480, 640)
        np.save(car, frames)
        np.save(f"{tmp}/car_500_600.npy", frames[500:600])
        sh(B, "evaluate", "--test", f"{tmp}/car_500_600.npy", "--csv", f"{tmp}/cr.csv")
        cr = csv(f"{tmp}/cr.csv")
        print(f"car_origin_1 raw frames 500-600: roughness {cr['roughness'].mean():.5f} colnoise {cr['colnoise'].mean():.2f}")
    print("mask alpha  R/auto | sim@900-1000: rmse      q  rough | sim last10%: rmse      q  rough | car 500-600: rough colnoise")
    for mask in a.masks.split(","):
        sh(B, "correct", raw, "-o", f"{tmp}/c.npy", "--method", "kalman", "--mask", mask, "--meta", f"{tmp}/m.json")
        r_sim = json.load(open(f"{tmp}/m.json"))["params"]["noise-var"]
        r_car = None
        if car:
            sh(B, "correct", car, "-o", f"{tmp}/cc.npy", "--method", "kalman", "--mask", mask, "--meta", f"{tmp}/mc.json")
            r_car = json.load(open(f"{tmp}/mc.json"))["params"]["noise-var"]
        for alpha in a.alphas.split(","):
            for rs in map(float, a.rscales.split(",")):
                common = ["--method", "kalman", "--mask", mask, "--alpha", alpha, "--beta", alpha]
                sh(B, "correct", raw, "-o", f"{tmp}/c.npy", *common, "--noise-var", str(r_sim * rs))
                sh(B, "evaluate", "--truth", truth, "--test", f"{tmp}/c.npy", "--csv", f"{tmp}/e.csv")
                d = csv(f"{tmp}/e.csv")
                s = slice(900, 1000)
                line = (f"{mask:>4} {alpha:<7} {rs:>6g} | {d['rmse'][s].mean():17.0f} {d['q'][s].mean():.4f} "
                        f"{d['roughness'][s].mean():.4f} | {d['rmse'][-150:].mean():16.0f} {d['q'][-150:].mean():.4f} "
                        f"{d['roughness'][-150:].mean():.4f}")
                if car:
                    sh(B, "correct", car, "-o", f"{tmp}/cc.npy", *common, "--noise-var", str(r_car * rs))
                    cc = np.load(f"{tmp}/cc.npy", mmap_mode="r")
                    np.save(f"{tmp}/cc_500_600.npy", np.asarray(cc[500:600]))
                    sh(B, "evaluate", "--test", f"{tmp}/cc_500_600.npy", "--csv", f"{tmp}/ce.csv")
                    ce = csv(f"{tmp}/ce.csv")
                    line += f" | {ce['roughness'].mean():17.5f} {ce['colnoise'].mean():8.2f}"
                print(line, flush=True)


if __name__ == "__main__":
    sys.exit(main())
