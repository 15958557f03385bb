# SPDX-License-Identifier: Apache-2.0
"""irnuc.metrics against known answers and small NumPy reference implementations."""

import math

import numpy as np
import pytest

# Skips the module cleanly when the C++ extension is not built (nothing here runs without it).
irnuc = pytest.importorskip(
    "irnuc", reason="the irnuc extension is not built (build _irnuc; PYTHONPATH=build/python)")
metrics = irnuc.metrics


def ref_q(t, c):
    t, c = t.astype(float).ravel(), c.astype(float).ravel()
    mt, mc = t.mean(), c.mean()
    vt, vc = t.var(ddof=1), c.var(ddof=1)
    cov = ((t - mt) * (c - mc)).sum() / (t.size - 1)
    return (2 * mt * mc / (mt**2 + mc**2)) * (2 * cov / (vt + vc))


def ref_colnoise(f):
    m = f.astype(float).mean(0)
    r = np.array([m[x] - m[max(0, x - 4):x + 5].mean() for x in range(m.size)])
    return r.std(ddof=1)


def test_identical_frames(rng):
    t = rng.uniform(100, 200, (16, 20)).astype(np.float32)
    assert metrics.rmse(t, t) == 0 and metrics.rmse_paper(t, t) == 0
    assert metrics.q(t, t) == pytest.approx(1, abs=1e-12)
    assert metrics.uqi(t, t) == pytest.approx(1, abs=1e-12)
    assert metrics.psnr(t, t) == math.inf


def test_known_values(rng):
    t = rng.uniform(100, 200, (16, 20)).astype(np.float32)
    c = t + 3
    assert metrics.rmse(t, c) == pytest.approx(3, rel=1e-6)
    assert metrics.rmse_paper(t, c) == pytest.approx(3 / math.sqrt(t.size), rel=1e-6)
    u = (0.5 * t + rng.normal(0, 5, t.shape)).astype(np.float32)
    assert metrics.q(t, u) == pytest.approx(ref_q(t, u), rel=1e-9)
    z = np.zeros((4, 4), np.uint8)
    assert metrics.psnr(z, z + 1) == pytest.approx(20 * math.log10(255))
    assert metrics.psnr(z, z + 1, peak=1.0) == pytest.approx(0.0, abs=1e-12)
    f = np.array([[1, 2], [3, 4]], np.float32)
    assert metrics.roughness(f) == pytest.approx(0.6)  # (1 + 1 + 2 + 2) / 10
    assert metrics.roughness(np.full((5, 5), 7, np.uint16)) == 0
    s = rng.normal(0, 3, (12, 30)).astype(np.float32)
    assert metrics.colnoise(s) == pytest.approx(ref_colnoise(s), rel=1e-9)
    assert metrics.rownoise(s) == pytest.approx(ref_colnoise(s.T), rel=1e-9)


def test_sequences_give_one_value_per_frame(seq):
    raw, truth = seq
    r = metrics.rmse(truth, raw)
    assert r.shape == (len(raw),) and r.dtype == np.float64
    assert r[5] == metrics.rmse(truth[5], raw[5])
    assert np.array_equal(metrics.roughness(raw), [metrics.roughness(f) for f in raw])
    one = metrics.rmse(truth[0], raw)  # a 2-D truth is reused for every frame
    assert one[0] == r[0] and one.shape == (len(raw),)
    with pytest.raises(ValueError, match="frames"):
        metrics.rmse(truth[:3], raw[:4])
    with pytest.raises(ValueError, match="32x24"):
        metrics.rmse(truth[:, :, :-1], raw)
    with pytest.raises(ValueError, match="window"):
        metrics.uqi(truth[0], raw[0], window=100)


def test_evaluate_columns(seq):
    raw, truth = seq
    ev = metrics.evaluate(raw, truth)
    assert tuple(ev) == metrics.COLUMNS
    assert ev["frame"].tolist() == list(range(len(raw)))
    assert np.allclose(ev["rmse"], metrics.rmse(truth, raw))
    assert np.allclose(ev["q"], metrics.q(truth, raw))
    assert np.allclose(ev["psnr"], metrics.psnr(truth, raw, peak=65535))  # f32 truth < 2^16
    nt = metrics.evaluate(raw)
    assert np.isnan(nt["rmse"]).all() and np.isnan(nt["q"]).all()
    assert np.array_equal(nt["roughness"], ev["roughness"])
    with pytest.raises(ValueError, match="length"):
        metrics.evaluate(raw, truth[:-1])


def test_evaluate_reads_files(tmp_path, seq):
    raw, truth = seq
    irnuc.write(tmp_path / "raw.tif", raw)
    irnuc.write(tmp_path / "truth.npy", truth)
    a = metrics.evaluate(tmp_path / "raw.tif", tmp_path / "truth.npy")
    b = metrics.evaluate(raw, truth)
    for k in a:
        assert np.array_equal(a[k], b[k], equal_nan=True)  # sharpness[0] is NaN


def test_summary():
    first, last = metrics.summary(np.arange(20.0))
    assert first == 0 and last == 18.5
    assert metrics.summary([4.0]) == (4.0, 4.0)


def test_of_role_finds_each_role_in_the_table():
    roles = ["truth_error", "truth_match", "texture", "stripes", "detail", "leak"]
    table = metrics.metric_table()
    for role in roles:
        holders = [m for m in table if m["role"] == role]
        assert len(holders) == 1, role
        assert metrics.of_role(role) == holders[0]
    assert {m["role"] for m in table} <= set(roles) | {"none"}
    assert all(m["term"] for m in table)
    assert metrics.of_role("leak")["over"] == metrics.of_role("detail")["name"]
    for bad in ("none", "no such role"):
        with pytest.raises(KeyError):
            metrics.of_role(bad)
