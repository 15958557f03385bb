# SPDX-License-Identifier: Apache-2.0
"""Judging a correction without a truth: the sharpness measure, raw beside corrected in
`irnuc evaluate --raw`, side-by-side frames and correction maps in `irnuc report` and
`irnuc compare --report`, and the report fixes of issue 14 item 7 (K_B axis, row noise, the
FPN template's provenance, the parameter table's alignment)."""

import json
import os
import re
import subprocess

import numpy as np
import pytest

irnuc = pytest.importorskip("irnuc", reason="the irnuc extension is not built")

from irnuc import metrics  # noqa: E402
from irnuc.frame_figures import pick_frames  # noqa: E402


def panned(n=10, h=40, w=48, shift=2, seed=1):
    """A textured scene panned `shift` pixels a frame, float32 (n, h, w)."""
    rng = np.random.default_rng(seed)
    wide = (2000 + 100 * rng.standard_normal((h, w + shift * n))).astype(np.float32)
    return np.stack([wide[:, k * shift:k * shift + w] for k in range(n)])


def box_blur(a, r):
    """(2r+1)^2 box mean with clipped windows, per frame, by summed-area tables."""
    out = np.empty_like(a)
    n, h, w = a.shape
    for k in range(n):
        c = np.pad(a[k].astype(np.float64), ((1, 0), (1, 0))).cumsum(0).cumsum(1)
        y0 = np.clip(np.arange(h) - r, 0, h)[:, None]
        y1 = np.clip(np.arange(h) + r + 1, 0, h)[:, None]
        x0 = np.clip(np.arange(w) - r, 0, w)[None, :]
        x1 = np.clip(np.arange(w) + r + 1, 0, w)[None, :]
        s = c[y1, x1] - c[y0, x1] - c[y1, x0] + c[y0, x0]
        out[k] = s / ((y1 - y0) * (x1 - x0))
    return out


def test_sharpness_known_answers():
    raw = panned()
    s = metrics.sharpness(raw)
    assert np.isnan(s[0]) and np.all(s[1:] > 10)
    assert metrics.sharpness_ratio(raw, raw.copy()) == 1.0
    pattern = (300 * np.random.default_rng(2).standard_normal(raw.shape[1:])).astype(np.float32)
    assert metrics.sharpness_ratio(raw, raw + pattern) == pytest.approx(1.0, abs=1e-5)
    assert metrics.sharpness_ratio(raw, raw - pattern) == pytest.approx(1.0, abs=1e-5)
    blurred = box_blur(raw, 2)
    assert metrics.sharpness_ratio(raw, blurred) < 0.5
    # Roughness is fooled the other way: it calls the blurred sequence the better one.
    assert metrics.roughness(blurred).mean() < metrics.roughness(raw).mean()
    # Precomputed per-frame arrays and a frame selection are accepted.
    assert metrics.sharpness_ratio(s, metrics.sharpness(blurred), frames=[3, 4]) == \
        pytest.approx(np.mean(metrics.sharpness(blurred)[3:5]) / np.mean(s[3:5]))
    with pytest.raises(ValueError, match="sequence"):
        metrics.sharpness(raw[0])
    # The scene leak: 0 for a correction that does not change, large for a blur.
    assert metrics.scene_leak(raw, raw) == 0.0
    assert metrics.scene_leak(raw, raw + pattern) < 1e-5
    assert metrics.scene_leak(raw, blurred) > 0.5
    with pytest.raises(ValueError, match="shapes"):
        metrics.scene_leak(raw, raw[:3])
    ev = metrics.evaluate(raw)
    assert "sharpness" in metrics.COLUMNS
    np.testing.assert_array_equal(ev["sharpness"][1:], s[1:])


def test_pick_frames():
    s = np.array([np.nan, 1, 9, 5, 0.5, 7, 3, 2.0])
    # Searched from n // 4 = 2 on: the least change at 4, the most at 2.
    assert pick_frames(s) == [(4, "still"), (2, "moving")]
    assert pick_frames(s, [6, 4]) == [(6, "chosen"), (4, "chosen"), (2, "moving")]
    assert pick_frames([np.nan]) == [(0, "last")]
    with pytest.raises(ValueError, match="0-based"):
        pick_frames(s, [8])


def write_npy(path, a):
    np.save(path, np.ascontiguousarray(a, dtype=np.float32))


def test_evaluate_raw_beside_corrected(cli, tmp_path):
    raw = panned(n=12)
    write_npy(tmp_path / "raw.npy", raw)
    write_npy(tmp_path / "same.npy", raw)
    write_npy(tmp_path / "blur.npy", box_blur(raw, 2))
    run = lambda *a: subprocess.run([cli, *a], cwd=tmp_path, capture_output=True, text=True)
    r = run("evaluate", "--test", "same.npy", "--raw", "raw.npy", "--csv", "s.csv")
    assert r.returncode == 0, r.stderr
    assert "raw beside corrected" in r.stdout
    line = next(x for x in r.stdout.splitlines() if x.startswith("sharpness "))
    assert line.split()[-1] == "1.000"
    header = open(tmp_path / "s.csv").readline().strip().split(",")
    assert header[-7:] == ["sharpness", "raw_roughness", "raw_colnoise", "raw_rownoise",
                           "raw_sharpness", "sharpness_ratio", "scene_leak"]
    leak = next(x for x in r.stdout.splitlines() if x.startswith("scene leak"))
    # The leak is relative already: under "corr last", no ratio (as compare's leak column).
    assert leak.split()[-2:] == ["0.000", "-"]
    r = run("evaluate", "--test", "blur.npy", "--raw", "raw.npy")
    assert r.returncode == 0, r.stderr
    line = next(x for x in r.stdout.splitlines() if x.startswith("sharpness "))
    assert float(line.split()[-1]) < 0.5
    leak = next(x for x in r.stdout.splitlines() if x.startswith("scene leak"))
    assert float(leak.split()[-2]) > 0.5
    rough = next(x for x in r.stdout.splitlines() if x.startswith("roughness "))
    assert float(rough.split()[-1]) < 1  # blur "improves" roughness: hence the note
    assert "burned in" in r.stdout
    write_npy(tmp_path / "short.npy", raw[:5])
    r = run("evaluate", "--test", "short.npy", "--raw", "raw.npy")
    assert r.returncode == 2 and "raw.npy" in r.stderr


def test_report_judging_section(tmp_path):
    raw = panned(n=40, h=32, w=48)
    cor = box_blur(raw, 1)
    stats = {"frame": np.arange(40), "mean_k_bias": np.where(np.arange(40) % 7 == 3, -0.01, 0.02),
             "mean_k_gain": np.full(40, 1e-4)}
    meta = {"method": "kalman", "params": {"mask": 7},
            "param_table": {"mask": {"given": True, "default": 11, "help": "window side"}}}
    irnuc.report(raw, cor, stats, out_dir=tmp_path / "r", meta=meta, show=[5])
    out = tmp_path / "r"
    summary = json.load(open(out / "summary.json"))
    page = open(out / "index.html", encoding="utf-8").read()
    assert summary["sharpness_ratio"] < 0.8
    # The report's streamed scene leak over the last 10 % equals irnuc.metrics.scene_leak's.
    assert summary["scene_leak"] == pytest.approx(
        metrics.scene_leak(raw, cor, frames=np.arange(36, 40)), rel=1e-9)
    assert summary["scene_leak"] > 0.3
    labels = [(f["frame"], f["label"]) for f in summary["shown_frames"]]
    assert labels[0] == (5, "chosen") and {lab for _, lab in labels[1:]} <= {"still", "moving"}
    files = {f["file"]: f for f in summary["figures"]}
    for name in ["side_00005.png", "correction_map.png", "sharpness.png", "rownoise.png"]:
        assert name in files and (out / name).exists(), name
    for f, _ in labels:
        assert f"side_{f:05d}.png" in files
    # K_B is negative at 6 frames: a symlog axis keeps them, and the caption says so.
    kg = files["kalman_gain.png"]
    assert kg["yscale"] == ["log", "symlog"]
    assert "zero or negative at 6 frames" in kg["caption"]
    # The correction map is the mean of corrected - raw over the last 10 %.
    assert "frames 36..39" in files["correction_map.png"]["caption"]
    assert "Sharpness ratio" in page and "reward blur" in page
    # The parameter table's text columns (source, meaning) are left-aligned.
    assert "<td class='l'>window side</td>" in page and "<td class='l'>given</td>" in page
    assert "th.l,td.l{text-align:left}" in page


def test_axis_scale():
    from irnuc.report_figures import axis_scale

    assert axis_scale([1, 2, np.nan]) == ("log", None)
    assert axis_scale([1e-3, -2, 0.5]) == ("symlog", 0.5e-3 * 2)
    assert axis_scale([0, 0]) == ("symlog", 1.0)


def _sim(cli, tmp_path, *extra):
    r = subprocess.run([cli, "simulate", "--size", "32x24", "--frames", "20", "-o", "raw.npy",
                        "--truth", "truth.npy", *extra], cwd=tmp_path, capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    return json.load(open(tmp_path / "truth.npy.json"))


def _report_of_sim(tmp_path, out_name):
    """Corrects the last simulation with cs and returns its report page."""
    raw = np.load(tmp_path / "raw.npy")
    cor, stats = irnuc.correct(raw, "cs")
    irnuc.report(tmp_path / "raw.npy", cor, stats, truth=tmp_path / "truth.npy",
                 out_dir=tmp_path / out_name)
    return open(tmp_path / out_name / "index.html", encoding="utf-8").read()


def test_simulation_provenance_names_the_fpn_template(cli, tmp_path):
    assert _sim(cli, tmp_path)["fpn_template"] is None
    page = _report_of_sim(tmp_path, "r1")
    assert "<td>fpn_template</td><td>none (Gaussian gain and bias)</td>" in page

    tmpl = 15000 + 50 * np.random.default_rng(4).standard_normal((24, 32))
    np.save(tmp_path / "fpn.npy", tmpl.astype(np.float32))
    assert _sim(cli, tmp_path, "--fpn-template", "fpn.npy")["fpn_template"] == "fpn.npy"
    page = _report_of_sim(tmp_path, "r2")
    assert "<td>fpn_template</td><td>fpn.npy</td>" in page


def test_compare_report_frames_and_maps(cli, tmp_path):
    run = lambda *a: subprocess.run([cli, *a], cwd=tmp_path, capture_output=True, text=True)
    r = run("simulate", "--size", "48x40", "--frames", "60", "-o", "raw.npy", "--truth", "t.npy")
    assert r.returncode == 0, r.stderr
    r = run("compare", "raw.npy", "--methods", "kalman,cs", "--threads", "1", "--report", "rep",
            "--show-frames", "10,30", "--csv", "m.csv")
    assert r.returncode == 0, r.stderr
    assert any(x.startswith("method")
               and x.split()[-5:] == ["sharp", "leak", "kept", "map", "loss"]
               for x in r.stdout.splitlines())
    rep = tmp_path / "rep"
    summary = json.load(open(rep / "summary.json"))
    shown = summary["shown_frames"]
    assert [s["frame"] for s in shown[:2]] == [10, 30]
    assert {s["label"] for s in shown[2:]} <= {"still", "moving"} and len(shown) >= 3
    rows = {r["method"]: r for r in summary["rows"]}
    assert rows["raw"]["sharpness_ratio"] == 1.0
    assert rows["kalman"]["sharpness_ratio"] > 0
    raw = np.load(tmp_path / "raw.npy").astype(np.float32)
    fr = np.load(rep / "frames" / "frames_raw.npy")
    np.testing.assert_array_equal(fr, raw[[s["frame"] for s in shown]])
    assert np.load(rep / "frames" / "frames_cs.npy").shape == fr.shape
    cmap = np.load(rep / "frames" / "correction_kalman.npy")
    assert cmap.shape == (1, 40, 48)
    page = (rep / "index.html").read_text(encoding="utf-8")
    for s in shown:
        assert f'src="side_{s["frame"]:05d}.png"' in page
    assert 'src="correction_maps.png"' in page and 'src="compare_sharpness.png"' in page
    assert "burned in" in page
    header = open(tmp_path / "m.csv").readline().strip().split(",")
    assert header[-2:] == ["sharpness", "scene_leak"]
    assert rows["raw"]["scene_leak"] is None and rows["cs"]["scene_leak"] >= 0
    r = run("compare", "raw.npy", "--methods", "cs", "--report", "rep2", "--show-frames", "99")
    assert r.returncode == 1 and "0-based" in r.stderr
