# SPDX-License-Identifier: Apache-2.0
"""Bad pixels from Python: NaN/Inf samples and a static map (bad_pixels=, set_bad_pixels)."""

import numpy as np
import pytest

irnuc = pytest.importorskip(
    "irnuc", reason="the irnuc extension is not built (build _irnuc; PYTHONPATH=build/python)")


def neighbour_mean(f, y, x):
    win = f[y - 1:y + 2, x - 1:x + 2].astype(np.float64)
    return (win.sum() - win[1, 1]) / 8


@pytest.mark.parametrize("name", [m["name"] for m in irnuc.methods() if m["name"] != "two-point"])
def test_nan_and_inf_never_reach_the_output(seq, name):
    raw, _ = seq
    frames = raw.astype(np.float32)
    frames[0, 5, 5] = np.nan
    frames[3, :, 7] = np.inf
    frames[10] = np.nan
    out, _ = irnuc.correct(frames, name)
    assert np.isfinite(out).all()


def test_static_map_keyword_setter_and_correct(seq):
    raw, _ = seq
    frames = raw.copy()
    frames[:, 10, 12] = 16000  # hot
    mask = np.zeros(raw.shape[1:], bool)
    mask[10, 12] = True
    c = irnuc.Corrector("kalman-dg", bad_pixels=mask)
    assert c.shape == raw.shape[1:]  # the map fixes the shape
    for f in frames:
        o = c.process(f)
    assert c.bad_samples == 1
    assert o[10, 12] == pytest.approx(neighbour_mean(o, 10, 12), rel=1e-5)
    plain = irnuc.Corrector("kalman-dg")
    for f in frames:
        p = plain.process(f)
    assert abs(p[10, 12] - neighbour_mean(p, 10, 12)) > 100
    c.set_bad_pixels(None)
    c.process(frames[0])
    assert c.bad_samples == 0
    out, _ = irnuc.correct(frames, "kalman-dg", bad_pixels=mask.astype(np.uint8) * 255)
    assert out[-1, 10, 12] == pytest.approx(neighbour_mean(out[-1], 10, 12), rel=1e-5)


def test_map_errors(seq):
    raw, _ = seq
    with pytest.raises(ValueError, match="2-D"):
        irnuc.Corrector("kalman", bad_pixels=np.zeros((2, 3, 4)))
    c = irnuc.Corrector("kalman")
    c.process(raw[0])
    with pytest.raises(ValueError, match="bad-pixel map is 5x4"):
        c.set_bad_pixels(np.zeros((4, 5)))
