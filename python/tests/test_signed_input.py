# SPDX-License-Identifier: Apache-2.0
"""The kalman filters on float input at any level: a panning scene shifted to zero mean or to
1e8 is corrected as the same scene at 0...8000 (bounded output, offset carried through), the
level survives a saved state, and unsigned input is not touched."""
import numpy as np
import pytest

irnuc = pytest.importorskip(
    "irnuc", reason="the irnuc extension is not built (build _irnuc; PYTHONPATH=build/python)")


@pytest.fixture(scope="module")
def scene():
    raw, _ = irnuc.simulate(frames=120, size=(96, 64), seed=3)
    f = raw.astype(np.float64)
    return ((f - f.min()) / (f.max() - f.min()) * 8000).astype(np.float32)


@pytest.mark.parametrize("method", ["kalman", "kalman-dg"])
@pytest.mark.parametrize("offset", [-4000.0, -1e5, 1e8])
def test_output_independent_of_the_input_level(scene, method, offset):
    ref = irnuc.correct(scene, method=method)[0]
    x = (scene.astype(np.float64) + offset).astype(np.float32)
    out = irnuc.correct(x, method=method)[0]
    rng = float(x.max() - x.min())
    assert out.min() >= x.min() - rng and out.max() <= x.max() + rng
    assert (out.max() - out.min()) < 1.5 * rng
    # The correction of the same scene at 0...8000 (the filter runs from frame 0's low end, not
    # from 0, and the input is rounded to float32 at its level: close, not equal).
    assert np.mean(np.abs(out.astype(np.float64) - offset - ref)) < 0.005 * rng


@pytest.mark.parametrize("method", ["kalman", "kalman-dg"])
def test_signed_levels_agree(scene, method):
    # Two signed levels both run from frame 0's low end: the same output, shifted (up to the
    # input's float32 rounding at 1e5, which flips a few of kalman-dg's gate decisions).
    a = irnuc.correct(scene - np.float32(4000), method=method)[0].astype(np.float64) + 4000
    b = irnuc.correct(scene - np.float32(1e5), method=method)[0].astype(np.float64) + 1e5
    assert np.mean(np.abs(a - b)) < 0.5
    if method == "kalman":
        np.testing.assert_allclose(a, b, atol=0.5)


@pytest.mark.parametrize("method", ["kalman", "kalman-dg"])
def test_level_is_state(tmp_path, scene, method):
    x = scene - np.float32(4000)
    whole = irnuc.Corrector(method)
    ref = [whole.process(f) for f in x]
    part = irnuc.Corrector(method)
    for f in x[:60]:
        part.process(f)
    part.save(tmp_path / "s.irnuc")
    resumed = irnuc.Corrector.load(str(tmp_path / "s.irnuc"))
    for f, r in zip(x[60:], ref[60:]):
        np.testing.assert_array_equal(resumed.process(f), r)


def test_unsigned_and_in_range_float_unchanged(scene):
    # Float input within [0, 2^20] runs as before: exactly the u16 input's correction.
    u = np.round(scene).astype(np.uint16)
    a = irnuc.correct(u, method="kalman")[0]
    b = irnuc.correct(u.astype(np.float32), method="kalman")[0]
    np.testing.assert_array_equal(a, b)
