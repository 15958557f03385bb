# SPDX-License-Identifier: Apache-2.0
"""The Python module gives exactly what the irnuc CLI gives: simulate, correct (+ stats),
calibrate + two-point, evaluate."""

import csv
import subprocess

import numpy as np
import pytest

# Skips the module cleanly when the C++ extension is not built (nothing here runs without it).
irnuc = pytest.importorskip(
    "irnuc", reason="the irnuc extension is not built (build _irnuc; PYTHONPATH=build/python)")


def run(cli, *args, cwd):
    r = subprocess.run([cli, *map(str, args)], cwd=cwd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, f"irnuc {' '.join(map(str, args))} failed:\n{r.stderr}"
    return r


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def as_cli_text(v):
    """What the CLI's CSV holds, read back: irnuc::format_number() prints the shortest text
    that reads back as the same double, so the values themselves."""
    return np.array([float(repr(float(x))) for x in v])


@pytest.fixture(scope="module")
def sim(cli, tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    run(cli, "simulate", "--size", "32x24", "--frames", 30, "--seed", 3, "-o", "raw.npy",
        "--truth", "truth.npy", cwd=d)
    return d


def test_simulate_same_frames(sim):
    raw, truth = irnuc.simulate(frames=30, size=(32, 24), seed=3)
    assert np.array_equal(np.load(sim / "raw.npy"), raw)
    assert np.array_equal(np.load(sim / "truth.npy"), truth)


def test_correct_default_identical(cli, sim):
    """Neither side names a method: both run the default, kalman-robust, with the same result."""
    out = sim / "default.npy"
    run(cli, "correct", "raw.npy", "-o", out, "--mask", 7, cwd=sim)
    cor, _ = irnuc.correct(np.load(sim / "raw.npy"), mask=7)
    assert irnuc.Corrector().method == "kalman-robust"
    assert np.array_equal(np.load(out), cor)


@pytest.mark.parametrize("flags, kw", [
    (["--mask", 7, "--probe", "3,4"], {"mask": 7, "probe": (3, 4)}),
    (["--mask", 5, "--alpha", 0.999, "--gain-sigma", 0.05, "--threads", 1],
     {"mask": 5, "alpha": 0.999, "gain_sigma": 0.05, "threads": 1}),
])
def test_correct_kalman_identical(cli, sim, flags, kw):
    out = sim / f"k{len(flags)}.npy"
    stats = sim / f"k{len(flags)}.csv"
    run(cli, "correct", "raw.npy", "-o", out, "--stats", stats, "--method", "kalman", *flags, cwd=sim)
    cor, st = irnuc.correct(np.load(sim / "raw.npy"), "kalman", **kw)
    assert np.array_equal(np.load(out), cor)
    cli_stats = read_csv(stats)
    assert list(cli_stats) == list(st)
    for k in st:
        assert np.array_equal(cli_stats[k], as_cli_text(st[k]), equal_nan=True), k


@pytest.mark.parametrize("method", [m["name"] for m in irnuc.methods() if m["name"] != "two-point"])
def test_correct_every_method_identical(cli, sim, method):
    out = sim / f"{method}.npy"
    run(cli, "correct", "raw.npy", "-o", out, "--method", method, "--stats", f"{method}.csv",
        cwd=sim)
    cor, st = irnuc.correct(irnuc.read(sim / "raw.npy"), method)
    assert np.array_equal(np.load(out), cor)
    cli_stats = read_csv(sim / f"{method}.csv")
    for k in st:
        assert np.array_equal(cli_stats[k], as_cli_text(st[k]), equal_nan=True), k


def test_calibrate_and_two_point_identical(cli, tmp_path, rng):
    gain = rng.normal(1, 0.05, (6, 8))
    cold = (gain * 1000 + rng.normal(0, 2, (10, 6, 8))).astype(np.uint16)
    hot = (gain * 3000 + rng.normal(0, 2, (10, 6, 8))).astype(np.uint16)
    irnuc.write(tmp_path / "cold.npy", cold)
    irnuc.write(tmp_path / "hot.npy", hot)
    run(cli, "calibrate", "--cold", "cold.npy", "--hot", "hot.npy", "-o", "cal.npy", cwd=tmp_path)
    g, o = irnuc.calibrate(cold, hot)
    g2, o2 = irnuc.load_calibration(tmp_path / "cal.npy")
    assert np.array_equal(g, g2) and np.array_equal(o, o2)
    run(cli, "correct", "hot.npy", "-o", "flat.npy", "--method", "two-point", "--calibration",
        "cal.npy", cwd=tmp_path)
    cor, _ = irnuc.correct(hot, "two-point", calibration=(g, o))
    assert np.array_equal(np.load(tmp_path / "flat.npy"), cor)


def test_evaluate_identical(cli, sim):
    run(cli, "correct", "raw.npy", "-o", "ev_in.npy", "--mask", 7, cwd=sim)
    run(cli, "evaluate", "--truth", "truth.npy", "--test", "ev_in.npy", "--csv", "ev.csv", cwd=sim)
    run(cli, "evaluate", "--test", "raw.npy", "--csv", "ev_raw.csv", cwd=sim)
    cases = (("ev.csv", "ev_in.npy", "truth.npy"), ("ev_raw.csv", "raw.npy", None))
    for csv_name, test, truth in cases:
        c = read_csv(sim / csv_name)
        t = None if truth is None else np.load(sim / truth)
        ev = irnuc.metrics.evaluate(np.load(sim / test), t)
        assert tuple(c) == irnuc.metrics.COLUMNS
        for k in ev:
            assert np.array_equal(c[k], as_cli_text(ev[k]), equal_nan=True), k


def test_correct_file_is_the_cli_job(cli, sim, tmp_path):
    """irnuc.correct_file runs correct's own job: output, --stats and --meta files as the CLI's."""
    run(cli, "correct", "raw.npy", "-o", tmp_path / "c.tif", "--method", "kalman", "--mask", 5,
        "--probe", "3,4", "--stats", tmp_path / "c.csv", "--out-dtype", "u16", cwd=sim)
    s = irnuc.correct_file(sim / "raw.npy", tmp_path / "p.tif", "kalman", mask=5, probe=(3, 4),
                           stats=tmp_path / "p.csv", meta=tmp_path / "p.json", out_dtype="u16")
    a, b = irnuc.read(tmp_path / "c.tif"), irnuc.read(tmp_path / "p.tif")
    assert a.dtype == b.dtype == np.uint16 and np.array_equal(a, b)
    assert (tmp_path / "c.csv").read_text() == (tmp_path / "p.csv").read_text()
    assert s["frames"] == 30 and (s["width"], s["height"]) == (32, 24)
    assert s["params"]["mask"] == 5 and s["params"]["bias-sigma"] > 0
    import json
    meta = json.loads((tmp_path / "p.json").read_text())
    assert meta["method"] == "kalman"
    # The whole run's time holds the method's set-up and the correcting, and the meta file says
    # the same times as the summary.
    assert s["setup_seconds"] > 0 and s["correct_seconds"] > 0
    assert s["seconds"] >= s["setup_seconds"] + s["correct_seconds"]
    assert meta["seconds"] == s["seconds"] and meta["setup_seconds"] == s["setup_seconds"]
    assert s["mpix_per_s"] == pytest.approx(30 * 32 * 24 / s["seconds"] / 1e6)
    with pytest.raises(ValueError, match="mask"):
        irnuc.correct_file(sim / "raw.npy", tmp_path / "q.npy", "kalman", mask=4)
    (tmp_path / "bad.npy").write_bytes(b"\x93NUMPY not an array")
    with pytest.raises(irnuc.DataError, match="bad.npy"):
        irnuc.correct_file(tmp_path / "bad.npy", tmp_path / "q.npy", "kalman")
    assert not (tmp_path / "q.npy").exists()


def test_correct_file_resolves_as_the_cli(cli, sim, tmp_path):
    """Keywords and flags=[...] reach the same resolver as the CLI: a state's method runs when
    none is given, a parameter of another method is refused naming the methods that take it."""
    run(cli, "correct", "raw.npy", "-o", str(tmp_path / "a.npy"), "--method", "lms",
        "--frames", "0:10", "--state-out", str(tmp_path / "s.irnuc"), cwd=sim)
    run(cli, "correct", "raw.npy", "-o", str(tmp_path / "c.npy"), "--state-in",
        str(tmp_path / "s.irnuc"), "--frames", "10:", cwd=sim)
    s = irnuc.correct_file(sim / "raw.npy", tmp_path / "p.npy", state_in=tmp_path / "s.irnuc",
                           frames="10:")
    assert s["method"] == "lms"
    assert np.array_equal(np.load(tmp_path / "p.npy"), np.load(tmp_path / "c.npy"))
    f = irnuc.correct_file(sim / "raw.npy", tmp_path / "q.npy",
                           flags=["--state-in", str(tmp_path / "s.irnuc"), "--frames=10:"])
    assert f["method"] == "lms"
    assert np.array_equal(np.load(tmp_path / "q.npy"), np.load(tmp_path / "c.npy"))
    with pytest.raises(ValueError, match="'window' does not apply to method lms .*cs"):
        irnuc.correct_file(sim / "raw.npy", tmp_path / "r.npy", state_in=tmp_path / "s.irnuc",
                           frames="10:", window=5)
    with pytest.raises(irnuc.DataError, match="the state is of method lms.*kalman"):
        irnuc.correct_file(sim / "raw.npy", tmp_path / "r.npy", "kalman",
                           state_in=tmp_path / "s.irnuc", frames="10:")
    with pytest.raises(ValueError, match="'maks' is not a parameter of any method"):
        irnuc.correct_file(sim / "raw.npy", tmp_path / "r.npy", maks=5)
    with pytest.raises(ValueError, match="mask must be a number, got 'abc'"):
        irnuc.correct_file(sim / "raw.npy", tmp_path / "r.npy", "kalman", flags=["--mask", "abc"])
    assert not (tmp_path / "r.npy").exists()
