# SPDX-License-Identifier: Apache-2.0
"""irnuc.Corrector, irnuc.correct and irnuc.methods on tiny data: results, state, validation."""

import math
import threading

import numpy as np
import pytest

# Skips the module cleanly when the C++ extension is not built (nothing here runs without it).
irnuc = pytest.importorskip(
    "irnuc", reason="the irnuc extension is not built (build _irnuc; PYTHONPATH=build/python)")


def calibration_for(shape):
    h, w = shape
    return (np.ones((h, w), np.float32), np.zeros((h, w), np.float32))


def test_methods_table():
    ms = irnuc.methods()
    names = [m["name"] for m in ms]
    # The default method comes first; the paper's filter is still there by name.
    assert names[0] == "kalman-robust" and "kalman" in names and "two-point" in names
    k = ms[0]
    assert "Sobarzo" in k["citation"] and k["summary"]
    by = {p["name"]: p for p in k["params"]}
    assert by["mask"]["flag"] == "--mask" and by["mask"]["kind"] == "integer"
    assert by["mask"]["default"] == 17 and by["mask"]["odd"] is True
    gs = by["gain_sigma"]
    assert gs["flag"] == "--gain-sigma" and gs["default"] is None and gs["auto_rule"]
    assert gs["min"] > 0 and gs["max"] >= gs["min"]
    for m in ms:
        for p in m["params"]:
            assert set(p) >= {"name", "flag", "kind", "default", "min", "max", "help", "auto_rule"}
            assert "-" not in p["name"] and p["flag"] == "--" + p["name"].replace("_", "-")


def test_process_state_and_diagnostics(seq):
    raw, _ = seq
    c = irnuc.Corrector("kalman", mask=7, probe=(3, 4))
    assert c.frames == 0 and c.shape is None and c.gain is None
    assert c.params["mask"] == 7 and c.params["gain_sigma"] is None  # auto until a frame
    assert math.isnan(c.diagnostics["mean_p_gain"])
    outs = [c.process(f) for f in raw[:5]]
    assert c.frames == 5 and c.shape == raw.shape[1:]
    assert all(o.dtype == np.float32 and o.shape == raw.shape[1:] for o in outs)
    assert all(np.isfinite(o).all() for o in outs)
    g, b = c.gain, c.bias
    assert g.dtype == np.float32 and g.shape == raw.shape[1:] and b.shape == raw.shape[1:]
    assert abs(float(g.mean()) - 1) < 0.5
    cov = c.covariance
    assert set(cov) == {"p_gain", "p_cross", "p_bias"}
    d = c.diagnostics
    assert set(d) == {"mean_p_gain", "mean_p_bias", "mean_k_gain", "mean_k_bias",
                      "probe_p_gain", "probe_p_bias", "probe_k_gain", "probe_k_bias"}
    assert d["mean_p_gain"] == pytest.approx(float(cov["p_gain"].mean()), rel=1e-5)
    assert d["probe_p_bias"] == pytest.approx(float(cov["p_bias"][4, 3]), rel=1e-6)
    p = c.params
    assert p["gain_sigma"] > 0 and p["bias_sigma"] > 0 and p["noise_var"] > 0
    assert isinstance(p["mask"], int) and p["mask"] == 7
    # The state accessors return copies: the next frame does not change what was read.
    g_before = g.copy()
    c.process(raw[5])
    assert np.array_equal(g, g_before)
    assert "kalman" in repr(c)


def test_correct_matches_process_loop(seq):
    raw, _ = seq
    cor, stats = irnuc.correct(raw, "kalman", mask=7)
    c = irnuc.Corrector("kalman", mask=7)
    loop = np.stack([c.process(f) for f in raw])
    assert np.array_equal(cor, loop)
    assert list(stats) == ["frame", "mean_p_gain", "mean_p_bias", "mean_k_gain", "mean_k_bias"]
    assert stats["frame"].tolist() == list(range(len(raw)))
    assert all(v.shape == (len(raw),) for v in stats.values())
    assert stats["mean_p_gain"][-1] == c.diagnostics["mean_p_gain"]
    # The filter converges: the covariance shrinks over the run (the paper's Fig. 3a).
    assert stats["mean_p_bias"][-1] < stats["mean_p_bias"][0]


def test_correct_with_probe_has_probe_columns(seq):
    raw, _ = seq
    _, stats = irnuc.correct(raw[:6], mask=7, probe=(1, 2))
    assert list(stats)[5:9] == ["probe_p_gain", "probe_p_bias", "probe_k_gain", "probe_k_bias"]


@pytest.mark.parametrize("m", irnuc.methods(), ids=lambda m: m["name"])
def test_stats_are_the_declared_diagnostics(seq, m):
    raw, _ = seq
    kw = {"calibration": calibration_for(raw.shape[1:])} if m["name"] == "two-point" else {}
    declared = [d["name"] for d in m["diagnostics"] if not d["probe_only"]]
    for d in m["diagnostics"]:
        assert d["unit"] and d["meaning"] and "-" not in d["name"]
    _, stats = irnuc.correct(raw[:12], m["name"], **kw)
    assert list(stats) == ["frame"] + declared
    for name in declared:  # every declared column carries values, none is there for show
        assert np.isfinite(stats[name]).any(), name
    c = irnuc.Corrector(m["name"], **kw)
    assert list(c.diagnostics) == declared and all(math.isnan(v) for v in c.diagnostics.values())
    c.process(raw[0])
    assert list(c.diagnostics) == declared
    if m["name"] == "kalman-mr":  # its own values, all finite (the Kalman columns were NaN)
        assert "learnt" in stats and all(np.isfinite(v).all() for v in stats.values())
        rule = next(d for d in m["diagnostics"] if d["name"] == "learnt")["note"]
        assert "{share}" in rule["text"] and rule["first_frame"] == 1 and 0 < rule["share"] <= 1


@pytest.mark.parametrize("name", [m["name"] for m in irnuc.methods()])
def test_every_method_runs(seq, name):
    raw, _ = seq
    kw = {"calibration": calibration_for(raw.shape[1:])} if name == "two-point" else {}
    cor, stats = irnuc.correct(raw[:12], name, **kw)
    assert cor.shape == raw[:12].shape and cor.dtype == np.float32
    assert np.isfinite(cor).all()
    c = irnuc.Corrector(name, **kw)
    c.process(raw[0])
    assert c.frames == 1 and c.method == name
    assert isinstance(c.params, dict) and isinstance(c.diagnostics, dict)


def test_two_point_applies_the_calibration(rng):
    y = rng.integers(0, 1000, (3, 5, 6)).astype(np.uint16)
    gain = np.full((5, 6), 2.0, np.float32)
    offset = np.full((5, 6), -7.0, np.float32)
    cor, _ = irnuc.correct(y, "two-point", calibration=(gain, offset))
    assert np.allclose(cor, 2.0 * y - 7.0)
    c = irnuc.Corrector("two-point", calibration=(gain, offset))
    assert c.shape == (5, 6)  # known from the calibration


def test_two_point_needs_a_calibration(seq):
    with pytest.raises(ValueError, match="calibration"):
        irnuc.Corrector("two-point").process(seq[0][0])


def test_shape_fixed_up_front():
    c = irnuc.Corrector(mask=3, shape=(6, 8))
    assert c.shape == (6, 8)
    assert c.gain.shape == (6, 8)
    with pytest.raises(ValueError, match="8x6"):
        c.process(np.zeros((6, 9), np.uint16))


@pytest.mark.parametrize("kw, words", [
    ({"mask": 8}, ["mask", "odd"]),
    ({"mask": 0}, ["mask", "outside"]),
    ({"mask": 3.5}, ["mask", "integer"]),
    ({"mask": "7"}, ["mask", "number"]),
    ({"gain_sigma": -1.0}, ["gain_sigma", "outside"]),
    ({"alpha": 2}, ["alpha"]),
    ({"no_such_param": 1}, ["no_such_param", "gain_sigma"]),
])
def test_kwargs_validation(kw, words):
    with pytest.raises(ValueError) as e:
        irnuc.Corrector("kalman", **kw)
    for w in words:
        assert w in str(e.value)
    with pytest.raises(ValueError):
        irnuc.correct(np.zeros((2, 8, 8), np.uint16), "kalman", **kw)


def test_unknown_method_and_probe_errors():
    with pytest.raises(ValueError, match="unknown method 'nope'.*kalman"):
        irnuc.Corrector("nope")
    with pytest.raises(ValueError, match="probe"):
        irnuc.Corrector(probe=(1, 2, 3))
    with pytest.raises(ValueError, match="probe"):
        irnuc.Corrector(probe=(100, 100)).process(np.zeros((8, 8), np.uint16))
    with pytest.raises(ValueError, match="cs: unknown parameter 'mask'"):
        irnuc.Corrector("cs", mask=3)
    with pytest.raises(ValueError, match="lms: mask has no effect unless four-neighbor = 0"):
        irnuc.Corrector("lms", mask=9)
    irnuc.Corrector("lms", mask=9, four_neighbor=False)
    with pytest.raises(ValueError, match="cs: has no probe"):
        irnuc.Corrector("cs", probe=(1, 1))


def test_none_means_default():
    c = irnuc.Corrector(mask=None, gain_sigma=None)
    assert c.params["mask"] == 17


@pytest.mark.parametrize("frame, words", [
    (np.zeros((8, 8), np.complex64), ["complex", "complex64"]),
    (np.full((8, 8), "a"), ["real numbers", "<U1"]),
    (np.zeros((2, 8, 8), np.uint16), ["2-D", "(2, 8, 8)"]),
    (np.zeros(8, np.uint16), ["2-D"]),
    (np.zeros((0, 8), np.uint16), ["empty"]),
    ([[1, 2], [3]], ["same (h, w) shape"]),
    ("frame.npy", ["NumPy array or a sequence", "str"]),
    (None, ["NumPy array or a sequence", "NoneType"]),
])
def test_frame_dtype_and_shape_errors(frame, words):
    with pytest.raises(ValueError) as e:
        irnuc.Corrector(mask=3).process(frame)
    for w in words:
        assert w in str(e.value)


def test_correct_shape_errors():
    with pytest.raises(ValueError, match=r"2-D \(h, w\) or 3-D \(n, h, w\)"):
        irnuc.correct(np.zeros(8, np.uint16))
    with pytest.raises(ValueError, match="no frames"):
        irnuc.correct(np.zeros((0, 8, 8), np.uint16))


def test_correct_one_2d_frame():
    rng = np.random.default_rng(5)
    frame = rng.integers(1000, 3000, size=(12, 16)).astype(np.uint16)
    one, stats = irnuc.correct(frame, "lms")
    assert one.shape == (12, 16) and one.dtype == np.float32
    stacked, _ = irnuc.correct(frame[None], "lms")
    np.testing.assert_array_equal(one, stacked[0])
    assert list(stats["frame"]) == [0]
    out = np.empty((12, 16), np.float32)
    got, _ = irnuc.correct(frame, "lms", out=out)
    assert got is out or np.shares_memory(got, out)
    np.testing.assert_array_equal(out, stacked[0])
    with pytest.raises(ValueError, match=r"\(12, 16\)"):
        irnuc.correct(frame, "lms", out=np.empty((1, 12, 16), np.float32))


def test_unknown_method_suggests_the_nearest():
    with pytest.raises(ValueError, match="unknown method 'kalmn'; did you mean kalman\\?"):
        irnuc.correct(np.zeros((2, 8, 8), np.uint16), "kalmn")
    with pytest.raises(ValueError) as e:
        irnuc.Corrector("zzzzzzzz")
    assert "did you mean" not in str(e.value)


def test_every_dtype_accepted(seq):
    raw, _ = seq
    small = (raw[:4] // 256).astype(np.uint8)
    for a in (small, small.astype(np.uint16), small.astype(np.float32)):
        cor, _ = irnuc.correct(a, mask=3)
        assert cor.dtype == np.float32
    # The same values in any dtype give the same result (samples are read as numbers).
    a8, _ = irnuc.correct(small, mask=3)
    a32, _ = irnuc.correct(small.astype(np.float32), mask=3)
    assert np.array_equal(a8, a32)


@pytest.mark.parametrize("dtype", [np.float64, np.int16, np.int32, np.int64, np.uint32,
                                   np.int8, np.float16, np.longdouble])
def test_any_real_dtype_converted_once_to_float32(seq, dtype):
    raw, _ = seq
    small = (raw[:4] // 512).astype(np.uint8)  # 0..127: exact in every dtype above
    ref, _ = irnuc.correct(small.astype(np.float32), mask=3)
    got, _ = irnuc.correct(small.astype(dtype), mask=3)
    assert got.dtype == np.float32 and np.array_equal(got, ref)
    c = irnuc.Corrector(mask=3)
    one = np.stack([c.process(f.astype(dtype)) for f in small])
    assert np.array_equal(one, ref)


def test_float64_and_bool_round_like_astype_float32(seq):
    raw, _ = seq
    x = raw[:4].astype(np.float64) + 1 / 3  # not representable in float32
    a, _ = irnuc.correct(x, mask=3)
    b, _ = irnuc.correct(x.astype(np.float32), mask=3)
    assert np.array_equal(a, b)
    m = raw[:4] > np.median(raw)
    a, _ = irnuc.correct(m, mask=3)
    b, _ = irnuc.correct(m.astype(np.float32), mask=3)
    assert np.array_equal(a, b)


def test_any_sequence_of_frames(seq):
    raw, _ = seq
    ref, _ = irnuc.correct(raw[:5], mask=3)
    frames = [f for f in raw[:5]]
    for s in (frames, tuple(frames), (f for f in frames), [f.astype(np.float64) for f in frames]):
        got, _ = irnuc.correct(s, mask=3)
        assert np.array_equal(got, ref)
    assert np.array_equal(irnuc.Corrector(mask=3).process(raw[0].tolist()), ref[0])
    with pytest.raises(ValueError, match="same"):
        irnuc.correct([raw[0], raw[1][:, :-1]], mask=3)


def test_strided_input_same_as_contiguous(seq):
    raw, _ = seq
    n, h, w = raw.shape
    # Rows strided inside a wider buffer (viewed in place), frames every other one, a column
    # step (copied internally), reversed rows and a foreign byte order.
    wide = np.zeros((n, h, w + 9), np.uint16)
    wide[:, :, 4:4 + w] = raw
    views = [wide[:, :, 4:4 + w], raw[::2], raw[:, :, ::-1], raw[:, ::-1, :],
             raw.astype(">u2"), np.asfortranarray(raw)]
    for v in views:
        ref, ref_stats = irnuc.correct(np.ascontiguousarray(v), mask=5)
        got, got_stats = irnuc.correct(v, mask=5)
        assert np.array_equal(ref, got)
        for k in ref_stats:
            assert np.array_equal(ref_stats[k], got_stats[k], equal_nan=True)
    # Frame by frame: a row-strided 2-D view.
    c1, c2 = irnuc.Corrector(mask=5), irnuc.Corrector(mask=5)
    for i in range(5):
        assert np.array_equal(c1.process(wide[i, :, 4:4 + w]), c2.process(raw[i].copy()))


def test_read_only_and_memmap_input(tmp_path, seq):
    raw, _ = seq
    np.save(tmp_path / "raw.npy", raw)
    mm = np.load(tmp_path / "raw.npy", mmap_mode="r")
    a, _ = irnuc.correct(mm, mask=7)
    b, _ = irnuc.correct(np.array(raw), mask=7)
    assert np.array_equal(a, b)


def test_out_argument(seq):
    raw, _ = seq
    c1, c2 = irnuc.Corrector(mask=5), irnuc.Corrector(mask=5)
    buf = np.zeros((raw.shape[1], raw.shape[2] + 3), np.float32)
    out = buf[:, 1:1 + raw.shape[2]]  # a row-strided destination
    r = c1.process(raw[0], out=out)
    assert r is out or np.shares_memory(r, buf)
    assert np.array_equal(out, c2.process(raw[0]))
    whole = np.empty(raw.shape, np.float32)
    cor, _ = irnuc.correct(raw, mask=5, out=whole)
    assert np.shares_memory(cor, whole)
    assert np.array_equal(whole, irnuc.correct(raw, mask=5)[0])


@pytest.mark.parametrize("out, words", [
    (np.zeros((24, 32), np.float64), ["float32"]),
    (np.zeros((24, 31), np.float32), ["shape"]),
    (np.zeros((24, 64), np.float32)[:, ::2], ["contiguous rows"]),
])
def test_out_errors(seq, out, words):
    with pytest.raises(ValueError) as e:
        irnuc.Corrector(mask=3).process(seq[0][0], out=out)
    for w in words:
        assert w in str(e.value)


def test_out_read_only_and_overlap():
    ro = np.zeros((8, 8), np.float32)
    ro.setflags(write=False)
    with pytest.raises(ValueError, match="read-only"):
        irnuc.Corrector(mask=3).process(np.zeros((8, 8), np.uint16), out=ro)
    f = np.ones((8, 8), np.float32)
    with pytest.raises(ValueError, match="overlaps"):
        irnuc.Corrector(mask=3).process(f, out=f)


def test_threads_share_nothing_and_run_concurrently(seq):
    raw, _ = seq
    ref, _ = irnuc.correct(raw, mask=7, threads=1)
    results = [None] * 4

    def work(i):
        results[i] = irnuc.correct(raw, mask=7, threads=1)[0]

    ts = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert all(np.array_equal(r, ref) for r in results)


def test_one_corrector_from_two_threads_is_serialised(seq):
    raw, _ = seq
    c = irnuc.Corrector(mask=5)
    errors = []

    def work():
        try:
            for f in raw[:10]:
                c.process(f)
                c.diagnostics  # noqa: B018  (state read while the other thread corrects)
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    ts = [threading.Thread(target=work) for _ in range(2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert not errors and c.frames == 20


def test_thread_count_does_not_change_results(seq):
    raw, _ = seq
    a, _ = irnuc.correct(raw, mask=7, threads=1)
    b, _ = irnuc.correct(raw, mask=7, threads=3)
    assert np.array_equal(a, b)
