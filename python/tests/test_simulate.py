# SPDX-License-Identifier: Apache-2.0
"""irnuc.simulate: shapes, reproducibility by seed, scenarios, scene sources, validation."""

import os

import numpy as np
import pytest

# Skips the module cleanly when the C++ extension is not built (nothing here runs without it).
irnuc = pytest.importorskip(
    "irnuc", reason="the irnuc extension is not built (build _irnuc; PYTHONPATH=build/python)")


def test_shapes_and_types():
    raw, truth = irnuc.simulate(frames=5, size=(40, 20))
    assert raw.shape == truth.shape == (5, 20, 40)
    assert raw.dtype == np.uint16 and truth.dtype == np.float32
    raw2, _ = irnuc.simulate(frames=5, width=40, height=20)
    assert np.array_equal(raw, raw2)
    with pytest.raises(ValueError, match="not both"):
        irnuc.simulate(frames=2, size=(8, 8), width=8)


def test_reproducible_by_seed():
    a = irnuc.simulate(frames=8, size=(16, 16), seed=7)
    b = irnuc.simulate(frames=8, size=(16, 16), seed=7)
    c = irnuc.simulate(frames=8, size=(16, 16), seed=8)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    assert not np.array_equal(a[0], c[0])


def test_parameters_take_effect():
    clean, truth = irnuc.simulate(frames=3, size=(16, 16), gain_sigma=0, bias_sigma=0,
                                  noise_sigma=0, seed=2)
    assert np.array_equal(clean, np.floor(truth + 0.5).astype(np.uint16))
    raw14, _ = irnuc.simulate(frames=3, size=(16, 16), bits=14)
    assert raw14.max() <= 2**14 - 1
    striped, t = irnuc.simulate(frames=2, size=(32, 32), scenario="stripes", seed=2)
    plain, _ = irnuc.simulate(frames=2, size=(32, 32), seed=2)
    col = lambda r: np.std(r[0].astype(float).mean(0) - t[0].mean(0))  # noqa: E731
    assert col(striped) > col(plain)


def test_ghost_scenario_returns_the_object():
    raw, truth, ghost = irnuc.simulate(frames=60, size=(32, 32), scenario="ghost",
                                       ghost_stare_start=10, ghost_leave=30, ghost_resume=40)
    assert raw.shape == (60, 32, 32)
    assert (ghost["stare_start"], ghost["leave"], ghost["resume"]) == (10, 30, 40)
    m = ghost["mask"]
    assert m.dtype == np.uint8 and m.shape == (32, 32) and 0 < m.sum() < m.size
    assert ghost["width"] > 0 and ghost["value"] > 0
    assert len(irnuc.simulate(frames=5, size=(16, 16))) == 2


def test_image_and_external_scenes(rng):
    img = rng.uniform(0, 1, (48, 64)).astype(np.float32)
    raw, truth = irnuc.simulate(frames=4, size=(32, 24), scene=img)
    assert raw.shape == (4, 24, 32)
    clean = rng.uniform(20000, 30000, (6, 12, 10)).astype(np.float32)
    raw, truth = irnuc.simulate(scene=clean, seed=4)
    assert raw.shape == (6, 12, 10) and np.array_equal(truth, clean)  # used as is
    raw, truth = irnuc.simulate(scene=clean, frames=3)
    assert raw.shape == (3, 12, 10)


def test_scene_from_a_file(tmp_path, rng):
    clean = rng.uniform(20000, 30000, (5, 12, 10)).astype(np.float32)
    irnuc.write(tmp_path / "clean.npy", clean)
    raw, truth = irnuc.simulate(scene=tmp_path / "clean.npy", seed=4)
    raw2, truth2 = irnuc.simulate(scene=clean, seed=4)
    assert np.array_equal(raw, raw2) and np.array_equal(truth, truth2)


@pytest.mark.parametrize("kw, word", [
    ({"gain_sigma": 0.9}, "gain"),
    ({"bits": 20}, "bits"),
    ({"size": (4, 4)}, "width"),
    ({"scenario": "storm"}, "storm"),
    ({"frames": 0}, "frames"),
])
def test_validation(kw, word):
    with pytest.raises(ValueError, match=word):
        irnuc.simulate(**{"frames": 3, "size": (16, 16), **kw})


def _still_frames(truth):
    """Boolean per frame k >= 1: truth k is bit-identical to truth k-1."""
    return np.array([np.array_equal(truth[k], truth[k - 1]) for k in range(1, len(truth))])


def test_motion_profiles():
    pan, tp = irnuc.simulate(frames=20, size=(32, 24), seed=5)
    pan2, tp2 = irnuc.simulate(frames=20, size=(32, 24), seed=5, motion="pan")
    assert np.array_equal(pan, pan2) and np.array_equal(tp, tp2)  # pan is the default
    _, t = irnuc.simulate(frames=30, size=(32, 24), motion="stopgo", stop_frames=10, go_frames=5)
    still = _still_frames(t)
    assert still[:9].all() and not still[10:14].any() and still[15:24].all()
    _, t = irnuc.simulate(frames=30, size=(32, 24), motion="still", objects=0)
    assert _still_frames(t).all()
    _, t = irnuc.simulate(frames=60, size=(64, 48), motion="still", objects=3, seed=2)
    assert not _still_frames(t).all()
    for m in ("slow", "jitter", "zoom"):
        raw, t = irnuc.simulate(frames=10, size=(32, 24), motion=m)
        assert raw.shape == (10, 24, 32) and not _still_frames(t).all(), m
    with pytest.raises(ValueError, match="motion = still"):
        irnuc.simulate(frames=3, size=(16, 16), objects=2)
    with pytest.raises(ValueError, match="orbit"):
        irnuc.simulate(frames=3, size=(16, 16), motion="orbit")
    with pytest.raises(ValueError, match="zoom_rate"):
        irnuc.simulate(frames=3, size=(16, 16), motion="zoom", zoom_rate=1.0)


def test_cli_flags_and_keywords_are_one_table():
    """Every numeric `irnuc simulate` flag is a keyword of irnuc.simulate and vice versa."""
    import re
    import subprocess
    cli = os.environ.get("IRNUC_CLI")
    if not cli:
        pytest.skip("IRNUC_CLI is not set")
    help_text = subprocess.run([cli, "simulate", "--help"], capture_output=True, text=True).stdout
    section = re.split(r"^\S.*:$", help_text.split("Simulation parameters:")[1], flags=re.M)[0]
    flags = re.findall(r"^\s+--([a-z0-9-]+)", section, re.M)
    assert "ghost-stare-start" in flags and "col-stripe-sigma" in flags and "zoom-rate" in flags
    doc = irnuc.simulate.__doc__
    keywords = re.findall(r"^  ([a-z0-9_]+): ", doc.split("Numeric keywords")[1], re.M)
    assert sorted(f.replace("-", "_") for f in flags) == sorted(keywords)
    for k in keywords:  # None keeps the default: every listed keyword is accepted
        irnuc.simulate(**{"frames": 2, "size": (8, 8), k: None})
    with pytest.raises(ValueError, match="unknown keyword 'stripe_sigma'"):
        irnuc.simulate(frames=2, size=(8, 8), stripe_sigma=3.0)


def test_low_frequency_pattern_and_null_test_keywords():
    kw = dict(frames=2, size=(96, 64), bits=14, gain_sigma=0, bias_sigma=0, noise_sigma=0, seed=4)
    flat, truth = irnuc.simulate(**kw)
    lf, _ = irnuc.simulate(**kw, shading_sigma=150, shading_cell=32, bands_sigma=60)
    d = lf[0].astype(float) - flat[0]
    assert 120 < d.std() < 190  # 150 DN shading + 60/30 DN bands, independent, rounded
    raw, t = irnuc.simulate(frames=3, size=(64, 48), no_pattern=True, noise_sigma=0, seed=4)
    assert np.array_equal(raw, np.floor(t + 0.5).astype(np.uint16))
    with pytest.raises(ValueError, match="shading-sigma"):
        irnuc.simulate(frames=2, size=(16, 16), no_pattern=True, shading_sigma=5)


def test_cli_shading_and_bands_spellings(tmp_path):
    import subprocess
    cli = os.environ.get("IRNUC_CLI")
    if not cli:
        pytest.skip("IRNUC_CLI is not set")
    common = ["simulate", "--size", "48x32", "--frames", "2"]
    a, b = tmp_path / "a.npy", tmp_path / "b.npy"
    subprocess.run([cli, *common, "--shading", "150:32", "--bands", "60:20", "-o", str(a),
                    "--truth", str(tmp_path / "at.npy")], check=True, capture_output=True)
    subprocess.run([cli, *common, "--shading-sigma", "150", "--shading-cell", "32",
                    "--bands-sigma", "60", "--bands-width", "20", "-o", str(b),
                    "--truth", str(tmp_path / "bt.npy")], check=True, capture_output=True)
    assert np.array_equal(np.load(a), np.load(b))
    r = subprocess.run([cli, *common, "--shading", "150:x", "-o", str(a), "--truth",
                        str(tmp_path / "at.npy")], capture_output=True, text=True)
    assert r.returncode != 0 and "--shading '150:x'" in r.stderr


def test_cli_trajectory_csv_is_the_python_trajectory(tmp_path):
    import subprocess
    cli = os.environ.get("IRNUC_CLI")
    if not cli:
        pytest.skip("IRNUC_CLI is not set")
    csv = tmp_path / "path.csv"
    subprocess.run([cli, "simulate", "--size", "40x30", "--frames", "9", "--seed", "11",
                    "--motion", "jitter", "-o", str(tmp_path / "r.npy"), "--truth",
                    str(tmp_path / "t.npy"), "--trajectory", str(csv)], check=True,
                   capture_output=True)
    lines = csv.read_text().splitlines()
    assert lines[0] == "frame,x,y,scale" and len(lines) == 10
    got = np.array([[float(v) for v in l.split(",")] for l in lines[1:]])
    *_, t = irnuc.simulate(size=(40, 30), frames=9, seed=11, motion="jitter", trajectory=True)
    assert np.array_equal(got[:, 0], np.arange(9))
    for k, name in enumerate(("x", "y", "scale"), start=1):
        assert np.array_equal(got[:, k], t[name]), name
    assert np.ptp(got[:, 1]) > 0
