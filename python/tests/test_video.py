# SPDX-License-Identifier: Apache-2.0
"""Video through irnuc.write/read (FFmpeg, when the build has it): FFV1 bit-exact, H.264 close,
a colour clip from the ffmpeg CLI, cut files, display=, codec=, refused extensions, the CLI
on the real Lynred video."""

import os
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

import irnuc

video = pytest.mark.skipif(not irnuc.has_video, reason="irnuc built without IRNUC_WITH_VIDEO")
DATA = pathlib.Path(__file__).resolve().parents[3] / "shared" / "data"


def smooth(n=12, h=48, w=64):
    y, x = np.mgrid[0:h, 0:w]
    return np.stack([128 + 60 * np.sin(x / 9 + k / 5) + 50 * np.cos(y / 7)
                     for k in range(n)]).astype(np.uint8)


def test_unknown_extension_is_refused(tmp_path):
    a = np.zeros((2, 8, 8), np.uint16)
    for name in ("o.xyz", "o.avi", "o.jpg", "noext"):
        with pytest.raises(ValueError, match="irnuc writes .npy"):
            irnuc.write(tmp_path / name, a)
    with pytest.raises(ValueError, match="display"):
        irnuc.write(tmp_path / "o.npy", a, display="auto")
    with pytest.raises(ValueError, match="codec"):
        irnuc.write(tmp_path / "o.tif", a, codec="ffv1")
    with pytest.raises(ValueError, match="fixed:LO:HI"):
        irnuc.write(tmp_path / "o.png", a[0], display="fixed:9:1")
    assert list(tmp_path.iterdir()) == []
    irnuc.write(tmp_path / "o.bin", a)
    assert (tmp_path / "o.bin").stat().st_size == a.nbytes


def test_display_on_png(tmp_path):
    f = np.linspace(1000, 2000, 64 * 48, dtype=np.float32).reshape(1, 48, 64)
    irnuc.write(tmp_path / "a.png", f, dtype="u8", display="fixed:1000:2000")
    b = irnuc.read(tmp_path / "a.png")
    assert b.dtype == np.uint8
    assert b.min() == 0 and b.max() == 255
    irnuc.write(f"{tmp_path}/u16/", f, display="auto")  # float frames default to u16
    assert irnuc.read(tmp_path / "u16").dtype == np.uint16


@video
def test_ffv1_sixteen_bit_is_bit_exact(tmp_path):
    a = np.random.default_rng(1).integers(0, 65536, (10, 48, 64)).astype(np.uint16)
    irnuc.write(tmp_path / "a.mkv", a, codec="ffv1")
    b = irnuc.read(tmp_path / "a.mkv")
    assert b.dtype == np.uint16 and b.shape == a.shape
    assert np.array_equal(a, b)
    with irnuc.open(tmp_path / "a.mkv") as r:
        assert r.format.startswith("video:matroska")
        assert r.frames is None  # Matroska stores no frame count


@video
@pytest.mark.parametrize("codec", [None, "h264", "mpeg4"])
def test_eight_bit_mp4_has_small_error(tmp_path, codec):
    f = smooth()
    irnuc.write(tmp_path / "s.mp4", f, codec=codec, display="none")
    g = irnuc.read(tmp_path / "s.mp4")
    assert g.shape == f.shape and g.dtype == np.uint8
    err = np.abs(g.astype(int) - f)
    assert err.mean() < 1.5 and err.max() <= 12


@video
def test_auto_display_default_for_mp4(tmp_path):
    a = (3000 + np.arange(20 * 48 * 64) % 400).astype(np.uint16).reshape(20, 48, 64)
    irnuc.write(tmp_path / "agc.mp4", a)
    g = irnuc.read(tmp_path / "agc.mp4")
    assert g[-1].min() <= 10 and g[-1].max() >= 245


@video
@pytest.mark.skipif(shutil.which("ffmpeg") is None, reason="ffmpeg is not installed")
def test_colour_clip_becomes_gray(tmp_path):
    p = tmp_path / "c.mp4"
    subprocess.run(["ffmpeg", "-v", "error", "-f", "lavfi", "-i", "testsrc=size=64x48:rate=10",
                    "-frames:v", "12", str(p)], check=True)
    c = irnuc.read(p)
    assert c.shape == (12, 48, 64) and c.dtype == np.uint8
    assert int(c[0].max()) - int(c[0].min()) > 100


@video
def test_cut_video_is_a_data_error(tmp_path):
    a = np.random.default_rng(2).integers(0, 65536, (20, 48, 64)).astype(np.uint16)
    irnuc.write(tmp_path / "a.mkv", a, codec="ffv1")
    data = (tmp_path / "a.mkv").read_bytes()
    (tmp_path / "cut.mkv").write_bytes(data[: len(data) * 2 // 3])
    with pytest.raises(irnuc.DataError, match="cut.mkv.*truncated"):
        irnuc.read(tmp_path / "cut.mkv")
    (tmp_path / "junk.mp4").write_bytes(b"\0" * 4000)
    with pytest.raises(irnuc.DataError, match="junk.mp4"):
        irnuc.read(tmp_path / "junk.mp4")


def _gap_video(path):
    """30 FFV1 frames at 30 frames/s whose last 20 are 18 periods (0.6 s) late."""
    subprocess.run(["ffmpeg", "-v", "error", "-f", "lavfi", "-i", "testsrc=size=32x24:rate=30",
                    "-frames:v", "30", "-vf", "setpts=(N+18*gte(N\\,10))/(30*TB)",
                    "-fps_mode", "passthrough", "-c:v", "ffv1", "-pix_fmt", "gray", str(path)],
                   check=True)


@video
@pytest.mark.skipif(shutil.which("ffmpeg") is None, reason="ffmpeg is not installed")
def test_correct_file_refuses_missing_frames_unless_allowed(tmp_path):
    _gap_video(tmp_path / "gap.mkv")
    out = tmp_path / "out.npy"
    with pytest.raises(irnuc.DataError, match=r"gap\.mkv: frame 10: frames are missing.*0\.600 s"):
        irnuc.correct_file(tmp_path / "gap.mkv", out)
    assert not out.exists()
    with pytest.warns(RuntimeWarning, match=r"gap\.mkv: 1 gap .*0\.600 s"):
        s = irnuc.correct_file(tmp_path / "gap.mkv", out, allow_gaps=True)
    assert s["frames"] == 30 and len(s["warnings"]) == 1
    assert np.load(out).shape == (30, 24, 32)
    with pytest.warns(RuntimeWarning, match="1 gap"):
        assert irnuc.correct_file(tmp_path / "gap.mkv", out, flags=["--allow-gaps"])["frames"] == 30


@pytest.mark.skipif(irnuc.has_video, reason="video support is built in")
def test_without_video_says_so(tmp_path):
    with pytest.raises(ValueError, match=r"built without video support \(IRNUC_WITH_VIDEO\)"):
        irnuc.write(tmp_path / "a.mp4", np.zeros((1, 8, 8), np.uint8))


@video
def test_cli_corrects_the_lynred_video(tmp_path, cli):
    avi = DATA / "lynred" / "car_origin_1.avi"
    if not avi.exists():
        pytest.skip(f"no real data at {avi}")
    info = subprocess.run([cli, "info", str(avi)], capture_output=True, text=True, check=True)
    assert "640 x 480" in info.stdout and "frames:  600" in info.stdout
    with irnuc.open(avi) as r:
        assert (r.frames, r.height, r.width) == (600, 480, 640)
    subprocess.run([cli, "convert", str(avi), "--frames", "0:40", "-o", str(tmp_path / "c.npy")],
                   check=True)
    subprocess.run([cli, "correct", str(tmp_path / "c.npy"), "-o", str(tmp_path / "c.mp4")],
                   check=True, capture_output=True)
    out = irnuc.read(tmp_path / "c.mp4")
    assert out.shape == (40, 480, 640)
    assert os.path.getsize(tmp_path / "c.mp4") > 0


def ffprobe(path):
    """(r_frame_rate, avg_frame_rate, time_base, duration s, frames) of the first video stream."""
    out = subprocess.run(
        ["ffprobe", "-v", "error", "-select_streams", "v:0", "-count_frames", "-show_entries",
         "stream=r_frame_rate,avg_frame_rate,time_base,duration,nb_read_frames",
         "-of", "default=noprint_wrappers=1", str(path)],
        capture_output=True, text=True, check=True).stdout
    d = dict(line.split("=", 1) for line in out.split())
    dur = float(d["duration"]) if d.get("duration", "N/A") != "N/A" else None
    return d["r_frame_rate"], d["avg_frame_rate"], d["time_base"], dur, int(d["nb_read_frames"])


needs_ffprobe = pytest.mark.skipif(not shutil.which("ffprobe") or not shutil.which("ffmpeg"),
                                   reason="ffmpeg/ffprobe not installed")


@video
@needs_ffprobe
@pytest.mark.parametrize("ext, rate", [(".mp4", "60"), (".mkv", "60"), (".mp4", "30000/1001"),
                                       (".avi", "25")])
def test_correct_keeps_the_frame_rate_and_time_base(tmp_path, cli, ext, rate):
    src = tmp_path / f"in{ext}"
    # A 60 fps clip of 24 frames lasts 0.4 s; at a forced 30 fps it would last 0.8 s.
    subprocess.run(["ffmpeg", "-v", "error", "-f", "lavfi", "-i",
                    f"testsrc=size=64x48:rate={rate}", "-frames:v", "24", "-pix_fmt", "yuv420p",
                    *(["-c:v", "mpeg4"] if ext == ".avi" else []), str(src)], check=True)
    r_in, avg_in, tb_in, dur_in, n_in = ffprobe(src)
    for out_ext in (".mp4", ".mkv"):
        out = tmp_path / f"out{out_ext}"
        p = subprocess.run([cli, "correct", str(src), "--mask", "3", "-o", str(out)],
                           capture_output=True, text=True, check=True)
        assert "the input's" in p.stderr and f"{out.name}" in p.stderr
        r, avg, tb, dur, n = ffprobe(out)
        assert n == n_in == 24
        assert r == avg == avg_in, (r, avg, avg_in)
        if out_ext == ext:  # same container: same time base as the input
            assert tb == tb_in
        if dur is not None and dur_in is not None:
            assert abs(dur - dur_in) < 1e-3, (dur, dur_in)
    # convert keeps it too
    conv = tmp_path / "conv.mkv"
    subprocess.run([cli, "convert", str(src), "-o", str(conv), "--codec", "ffv1"],
                   check=True, capture_output=True)
    assert ffprobe(conv)[1] == avg_in


@video
@needs_ffprobe
def test_fps_for_inputs_without_a_rate(tmp_path, cli):
    npy = tmp_path / "in.npy"
    np.save(npy, smooth(n=20))
    out = tmp_path / "a.mp4"
    p = subprocess.run([cli, "correct", str(npy), "--mask", "3", "-o", str(out)],
                       capture_output=True, text=True, check=True)
    assert "30 fps (default: the input states no frame rate; set one with --fps)" in p.stderr
    assert ffprobe(out)[:2] == ("30/1", "30/1")
    p = subprocess.run([cli, "correct", str(npy), "--mask", "3", "--fps", "12.5", "-o", str(out)],
                       capture_output=True, text=True, check=True)
    assert "12.5 (25/2) fps (--fps)" in p.stderr
    r, avg, _, dur, n = ffprobe(out)
    assert (r, avg, n) == ("25/2", "25/2", 20) and abs(dur - 20 / 12.5) < 1e-3
    raw = tmp_path / "in.u8"
    raw.write_bytes(smooth(n=6).tobytes())
    p = subprocess.run([cli, "correct", str(raw), "--width", "64", "--height", "48", "--dtype",
                        "u8", "--fps", "30000/1001", "-o", str(tmp_path / "b.mkv")],
                       capture_output=True, text=True, check=True)
    assert ffprobe(tmp_path / "b.mkv")[1] == "30000/1001"
    for bad in ("0", "-5", "abc", "30/0", "1e9"):
        p = subprocess.run([cli, "correct", str(npy), "--fps", bad, "-o", str(tmp_path / "c.mp4")],
                           capture_output=True, text=True)
        assert p.returncode != 0 and "frame rate" in p.stderr, (bad, p.stderr)
    assert not (tmp_path / "c.mp4").exists()
    # A non-video output says nothing about a rate.
    p = subprocess.run([cli, "correct", str(npy), "--mask", "3", "-o", str(tmp_path / "o.npy")],
                       capture_output=True, text=True, check=True)
    assert " fps (" not in p.stderr


@video
@needs_ffprobe
def test_write_fps(tmp_path):
    irnuc.write(tmp_path / "a.mp4", smooth(n=10), fps=50)
    assert ffprobe(tmp_path / "a.mp4")[1] == "50/1"
    irnuc.write(tmp_path / "b.mkv", smooth(n=10), codec="ffv1", fps="24000/1001")
    assert ffprobe(tmp_path / "b.mkv")[1] == "24000/1001"
    irnuc.write(tmp_path / "c.mp4", smooth(n=10))
    assert ffprobe(tmp_path / "c.mp4")[1] == "30/1"
    with pytest.raises(ValueError, match="frame rate"):
        irnuc.write(tmp_path / "d.mp4", smooth(n=2), fps=0)
