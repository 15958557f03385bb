# SPDX-License-Identifier: Apache-2.0
"""bench/suite.py --quick: the tables, the CSV, the summary and the page have the expected rows
and finite numbers (the real Lynred videos only when ../shared/data is present)."""

import csv
import math
import os
import pathlib
import subprocess
import sys

import pytest

irnuc = pytest.importorskip(
    "irnuc", reason="the irnuc extension is not built (build _irnuc; PYTHONPATH=build/python)")

REPO = pathlib.Path(__file__).resolve().parents[2]
DATA = REPO.parent / "shared" / "data"
MOTIONS = ["pan", "slow", "stopgo", "jitter", "zoom", "still", "ghost"]
LF = ["pan+lf", "slow+lf", "jitter+lf"]


def test_quick_suite(tmp_path):
    methods = ["kalman", "highpass"]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [p for p in sys.path if p] + [os.environ.get("PYTHONPATH", "")]))
    out = tmp_path / "suite"
    r = subprocess.run([sys.executable, str(REPO / "bench" / "suite.py"), "--quick", "--out",
                        str(out), "--methods", ",".join(methods), "--data", str(DATA)],
                       capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    with open(out / "suite.csv") as f:
        rows = list(csv.DictReader(f))
    sims = [row for row in rows if row["kind"] == "sim"]
    nulls = [row for row in rows if row["kind"] == "null"]
    reals = [row for row in rows if row["kind"] == "real"]
    # One sequence per motion profile plus the ghost case and the +lf variants, each with raw
    # and every method; the null test on every motion profile.
    assert sorted({row["motion"] for row in sims}) == sorted(MOTIONS + LF)
    assert len(sims) == len(MOTIONS + LF) * (1 + len(methods))
    assert sorted({row["motion"] for row in nulls}) == sorted(m for m in MOTIONS if m != "ghost")
    assert len(nulls) == (len(MOTIONS) - 1) * (1 + len(methods))
    for row in nulls:
        assert math.isfinite(float(row["rmse0"])) and math.isfinite(float(row["rmse"]))
        if row["method"] == "raw":
            assert 7 < float(row["rmse"]) < 9  # the input is truth + 8 DN of noise
    summary = (out / "summary.md").read_text()
    assert "Null test" in summary and "pan+lf" in summary
    for row in sims:
        for col in ("rmse", "rmse0", "q", "frac_gt_2000", "max_abs_error", "settle_frames"):
            assert math.isfinite(float(row[col])), (row["sequence"], row["method"], col)
        assert 0 <= float(row["frac_gt_2000"]) <= 1 and -1 <= float(row["q"]) <= 1
        if row["method"] != "raw":
            assert float(row["mpix_s"]) > 0
        assert (row["ghost_excess"] != "") == (row["motion"] == "ghost")
    # Every method corrects: its final RMSE is below the raw one on the panning sequence.
    pan = {row["method"]: float(row["rmse"]) for row in sims if row["motion"] == "pan"}
    assert all(pan[m] < pan["raw"] for m in methods)
    if (DATA / "lynred").is_dir():
        assert sorted({row["sequence"] for row in reals}) == ["car_origin_1", "scene1"]
        assert len(reals) == 2 * (1 + len(methods))
        for row in reals:
            for col in ("roughness", "colnoise", "rownoise"):
                assert math.isfinite(float(row[col])) and float(row[col]) >= 0
    else:
        assert not reals and "skipping the Lynred" in r.stderr
    # The printed tables: one per sequence, one line per method.
    n_seq = len({row["sequence"] for row in rows})
    assert r.stdout.count("\nmethod ") + r.stdout.startswith("method ") == n_seq
    for m in ["raw"] + methods:
        assert r.stdout.count(f"\n{m} ") >= n_seq
    md = (out / "summary.md").read_text()
    for m in ["raw"] + methods:
        assert f"| {m} |" in md
    page = (out / "index.html").read_text()
    imgs = sorted((out / "img").glob("*.png"))
    assert len(imgs) == 2 * n_seq
    assert all(f"img/{p.name}" in page for p in imgs)
    assert not list(out.rglob("*.tmp"))
