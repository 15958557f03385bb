# SPDX-License-Identifier: Apache-2.0
"""Corrector.save / Corrector.load: exact resume, and refused state files."""
import numpy as np
import pytest

import irnuc


def frames(n, h=24, w=32, seed=3):
    rng = np.random.default_rng(seed)
    base = rng.normal(4000, 300, (h, w))
    out = []
    for k in range(n):
        scene = 2000 + 800 * np.sin((np.arange(w)[None, :] + 2 * k) / 5.0) + 0 * base
        out.append(np.clip(scene + base + rng.normal(0, 5, (h, w)), 0, 65535).astype(np.uint16))
    return out


@pytest.mark.parametrize("method", ["kalman-robust", "kalman", "kalman-dg", "lms", "cs"])
def test_save_load_resume_bit_for_bit(tmp_path, method):
    seq = frames(80)
    whole = irnuc.Corrector(method)
    ref = [whole.process(f) for f in seq]
    part = irnuc.Corrector(method)
    for f in seq[:40]:
        part.process(f)
    path = tmp_path / "s.irnuc"
    part.save(path)
    resumed = irnuc.Corrector.load(str(path))
    assert resumed.method == method
    assert resumed.frames == 40
    assert resumed.shape == (24, 32)
    for f, r in zip(seq[40:], ref[40:]):
        np.testing.assert_array_equal(resumed.process(f), r)
    assert resumed.params == whole.params


def test_load_refuses_damaged_and_mismatched(tmp_path):
    c = irnuc.Corrector("kalman")
    for f in frames(5):
        c.process(f)
    good = tmp_path / "s.irnuc"
    c.save(good)
    data = good.read_bytes()
    cut = tmp_path / "cut.irnuc"
    cut.write_bytes(data[:-10])
    with pytest.raises(ValueError, match="cut.irnuc.*truncated"):
        irnuc.Corrector.load(cut)
    flip = bytearray(data)
    flip[len(flip) // 2] ^= 4
    bad = tmp_path / "bad.irnuc"
    bad.write_bytes(bytes(flip))
    with pytest.raises(ValueError, match="checksum"):
        irnuc.Corrector.load(bad)
    with pytest.raises(ValueError, match="mask"):
        irnuc.Corrector.load(good, mask=15)
    # A shared parameter may change.
    assert irnuc.Corrector.load(good, threads=1).frames == 5
    with pytest.raises(ValueError, match="nothing to save"):
        irnuc.Corrector("kalman").save(tmp_path / "x.irnuc")
    assert not (tmp_path / "x.irnuc").exists()


def test_report_shows_the_state_maps(tmp_path, cli):
    import json
    import subprocess

    seq = np.stack(frames(30))
    raw = tmp_path / "raw.npy"
    np.save(raw, seq)
    r = subprocess.run([cli, "correct", str(raw), "-o", str(tmp_path / "cor.npy"), "--stats",
                        str(tmp_path / "st.csv"), "--state-out", str(tmp_path / "s.irnuc")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([cli, "report", "--raw", str(raw), "--corrected",
                        str(tmp_path / "cor.npy"), "--stats", str(tmp_path / "st.csv"),
                        "--state", str(tmp_path / "s.irnuc"), "-o", str(tmp_path / "rep")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    summary = json.loads((tmp_path / "rep" / "summary.json").read_text())
    names = [f["file"] for f in summary["figures"]]
    assert "state.png" in names
    assert (tmp_path / "rep" / "state.png").stat().st_size > 1000
    # A damaged state fails the report (exit 2) and leaves no page.
    (tmp_path / "bad.irnuc").write_bytes((tmp_path / "s.irnuc").read_bytes()[:-8])
    r = subprocess.run([cli, "report", "--raw", str(raw), "--corrected",
                        str(tmp_path / "cor.npy"), "--stats", str(tmp_path / "st.csv"),
                        "--state", str(tmp_path / "bad.irnuc"), "-o", str(tmp_path / "rep2")],
                       capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    assert "bad.irnuc" in r.stderr
    assert not (tmp_path / "rep2").exists()
