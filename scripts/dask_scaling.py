# SPDX-License-Identifier: Apache-2.0
"""Measures irnuc.dask.correct_files on N simulated files with 1 and 2 local worker processes.

    PYTHONPATH=build/python /usr/bin/python3 scripts/dask_scaling.py [--files 8] [--frames 300]
        [--size 320x256] [--method kalman] [--repeat 2]

Prints, per worker count, the wall time of correct_files (cluster already started; best of
--repeat, each into a fresh folder so nothing is skipped), the aggregate Mpix/s and the speed-up.
Every method runs with threads=1 when it has that parameter, so a worker is one core.
"""

import argparse
import os
import shutil
import tempfile
import time

import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--files", type=int, default=8)
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--size", default="320x256")
    ap.add_argument("--method", default="kalman")
    ap.add_argument("--repeat", type=int, default=2)
    a = ap.parse_args()
    w, h = map(int, a.size.split("x"))

    import irnuc
    import irnuc.dask as idask
    from dask.distributed import Client, LocalCluster

    info = {m["name"]: m for m in irnuc.methods()}[a.method]
    kw = {"threads": 1} if any(p["name"] == "threads" for p in info["params"]) else {}
    root = tempfile.mkdtemp(prefix="irnuc-dask-scaling-")
    try:
        paths = []
        for i in range(a.files):
            raw, _ = irnuc.simulate(frames=a.frames, size=(w, h), seed=100 + i)
            p = os.path.join(root, f"in{i}.npy")
            np.save(p, raw)
            paths.append(p)
        mpix = a.files * a.frames * w * h / 1e6
        print(f"{a.files} files of {a.frames} frames {w}x{h} u16 ({mpix:.0f} Mpix), "
              f"method {a.method} {kw}, {os.cpu_count()} cores")
        base = None
        for n in (1, 2):
            with LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                              dashboard_address=":0") as cluster, Client(cluster) as client:
                best = float("inf")
                for r in range(a.repeat):
                    out = os.path.join(root, f"out{n}-{r}")
                    t0 = time.perf_counter()
                    rows = idask.correct_files(paths, out, method=a.method, client=client, **kw)
                    best = min(best, time.perf_counter() - t0)
                    assert all(x["status"] == "done" for x in rows)
                    shutil.rmtree(out)
            base = base or best
            print(f"workers {n}: {best:.2f} s, {mpix / best:.0f} Mpix/s, "
                  f"speed-up {base / best:.2f}")
    finally:
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
