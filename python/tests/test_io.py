# SPDX-License-Identifier: Apache-2.0
"""irnuc.read / write / open round trips for every format the CLI reads, and the I/O errors."""

import os

import numpy as np
import pytest

# Skips the module cleanly when the C++ extension is not built (nothing here runs without it).
irnuc = pytest.importorskip(
    "irnuc", reason="the irnuc extension is not built (build _irnuc; PYTHONPATH=build/python)")


@pytest.fixture
def frames(rng):
    return {
        "u8": rng.integers(0, 256, (3, 7, 9), dtype=np.uint8),
        "u16": rng.integers(0, 65536, (3, 7, 9), dtype=np.uint16),
        "f32": rng.normal(1000, 300, (3, 7, 9)).astype(np.float32),
    }


@pytest.mark.parametrize("ext", [".npy", ".tif", ".tiff"])
@pytest.mark.parametrize("dt", ["u8", "u16", "f32"])
def test_self_describing_round_trip(tmp_path, frames, ext, dt):
    a = frames[dt]
    p = tmp_path / f"seq{ext}"
    irnuc.write(p, a)
    b = irnuc.read(p)
    assert b.dtype == a.dtype and np.array_equal(a, b)
    assert not list(tmp_path.glob("*.tmp*"))  # written through a temporary, renamed


@pytest.mark.parametrize("ext", [".npy", ".tif"])
def test_big_endian_files(tmp_path, frames, ext):
    a = frames["u16"]
    p = tmp_path / f"be{ext}"
    irnuc.write(p, a, endian="big")
    b = irnuc.read(p)
    assert b.dtype == np.uint16 and b.dtype.isnative and np.array_equal(a, b)
    if ext == ".npy":
        assert np.load(p).dtype == np.dtype(">u2")


@pytest.mark.parametrize("dt", ["u8", "u16", "f32"])
def test_raw_round_trip_with_hints(tmp_path, frames, dt):
    a = frames[dt]
    p = tmp_path / "seq.bin"
    irnuc.write(p, a, endian="big", file_header=16, frame_header=4)
    size = 16 + a.shape[0] * (4 + a[0].nbytes)
    assert os.path.getsize(p) == size
    b = irnuc.read(p, width=9, height=7, dtype=dt, endian="big", file_header=16, frame_header=4)
    assert b.dtype == a.dtype and np.array_equal(a, b)
    plain = tmp_path / "plain.raw"
    irnuc.write(plain, a)
    assert plain.read_bytes() == a.astype(a.dtype.newbyteorder("<")).tobytes()
    assert np.array_equal(irnuc.read(plain, width=9, height=7, dtype=a.dtype), a)


@pytest.mark.parametrize("dt", ["u8", "u16"])
def test_png_and_pgm_folders(tmp_path, frames, dt):
    a = frames[dt]
    for folder, ext in ((tmp_path / "pngs", "png"), (tmp_path / "x.pgm", "pgm")):
        irnuc.write(str(folder) + "/", a)
        names = sorted(os.listdir(folder))
        assert names == [f"frame_{i:06d}.{ext}" for i in range(3)]
        b = irnuc.read(folder)
        assert b.dtype == a.dtype and np.array_equal(a, b)
        with irnuc.open(folder) as r:
            assert r.format == f"{ext}-dir"


def test_single_png_and_read_image(tmp_path, frames):
    a = frames["u16"][0]
    p = tmp_path / "one.png"
    irnuc.write(p, a)  # a 2-D array is a one-frame sequence
    b = irnuc.read(p)
    assert b.shape == (1, 7, 9) and np.array_equal(b[0], a)
    img = irnuc.read_image(p)
    assert img.dtype == np.float32 and np.array_equal(img, a.astype(np.float32))


def test_dtype_conversion_on_write(tmp_path, frames):
    a = frames["f32"]
    p = tmp_path / "as_u16.npy"
    irnuc.write(p, a, dtype="u16")
    b = irnuc.read(p)
    assert b.dtype == np.uint16
    assert np.array_equal(b, np.clip(np.floor(a + 0.5), 0, 65535).astype(np.uint16))
    irnuc.write(tmp_path / "f64.npy", a.astype(np.float64))  # other dtypes: via float32
    assert irnuc.read(tmp_path / "f64.npy").dtype == np.float32
    irnuc.write(tmp_path / "np.npy", a, dtype=np.uint8)
    assert irnuc.read(tmp_path / "np.npy").dtype == np.uint8


def test_strided_write(tmp_path, frames):
    a = frames["u16"]
    irnuc.write(tmp_path / "s.npy", a[:, ::-1, 1:8])
    assert np.array_equal(irnuc.read(tmp_path / "s.npy"), a[:, ::-1, 1:8])


def test_reader_chunks_and_start_count(tmp_path, frames):
    a = np.concatenate([frames["u16"]] * 3)  # 9 frames
    p = tmp_path / "s.tif"
    irnuc.write(p, a)
    with irnuc.open(p) as r:
        assert (r.frames, r.height, r.width, r.dtype) == (9, 7, 9, np.dtype(np.uint16))
        assert r.shape == (9, 7, 9) and r.format == "tiff"
        first = next(r)
        assert np.array_equal(first, a[0]) and r.index == 1
        chunk = r.read(4)
        assert np.array_equal(chunk, a[1:5])
        rest = list(r)
        assert len(rest) == 4 and np.array_equal(rest[-1], a[-1])
        assert r.read().shape == (0, 7, 9)
    with pytest.raises(ValueError, match="closed"):
        r.read()
    assert np.array_equal(irnuc.read(p, start=2, count=3), a[2:5])
    assert np.array_equal(irnuc.read(p, start=7), a[7:])


def test_calibration_files(tmp_path, rng):
    g = rng.normal(1, 0.1, (5, 6)).astype(np.float32)
    o = rng.normal(0, 10, (5, 6)).astype(np.float32)
    p = tmp_path / "cal.npy"
    irnuc.save_calibration(p, g, o)
    g2, o2 = irnuc.load_calibration(p)
    assert np.array_equal(g, g2) and np.array_equal(o, o2)
    y = rng.integers(0, 100, (2, 5, 6)).astype(np.uint16)
    a, _ = irnuc.correct(y, "two-point", calibration=str(p))
    b, _ = irnuc.correct(y, "two-point", calibration=(g, o))
    assert np.array_equal(a, b)


def test_calibrate_from_uniform_sequences(rng):
    gain = rng.normal(1, 0.05, (6, 8))
    bias = rng.normal(0, 20, (6, 8))
    cold = (gain * 1000 + bias + rng.normal(0, 1, (20, 6, 8))).astype(np.float32)
    hot = (gain * 3000 + bias + rng.normal(0, 1, (20, 6, 8))).astype(np.float32)
    g, o = irnuc.calibrate(cold, hot)
    flat = g * cold.mean(0) + o
    assert np.ptp(flat) < 1.0  # the cold scene comes out uniform


def test_io_errors_are_oserror(tmp_path):
    with pytest.raises(OSError, match="nope.npy"):
        irnuc.read(tmp_path / "nope.npy")
    with pytest.raises(OSError):
        irnuc.open(tmp_path / "nope.tif")
    with pytest.raises(OSError):
        irnuc.write(tmp_path / "no" / "such" / "dir" / "x.npy", np.zeros((1, 4, 4), np.uint16))
    with pytest.raises(irnuc.IoError):
        irnuc.read(tmp_path / "nope.npy")
    assert issubclass(irnuc.IoError, OSError) and issubclass(irnuc.DataError, ValueError)


def test_bad_data_is_valueerror(tmp_path):
    a = np.arange(2 * 4 * 4, dtype=np.uint16).reshape(2, 4, 4)
    p = tmp_path / "trunc.npy"
    np.save(p, a)
    p.write_bytes(p.read_bytes()[:-10])
    with pytest.raises(irnuc.DataError, match="trunc.npy"):
        irnuc.read(p)
    np.save(tmp_path / "f64.npy", a.astype(np.float64))
    with pytest.raises(ValueError):
        irnuc.read(tmp_path / "f64.npy")
    (tmp_path / "junk.tif").write_bytes(b"not a tiff at all")
    with pytest.raises(ValueError):
        irnuc.read(tmp_path / "junk.tif")
    raw = tmp_path / "r.bin"
    raw.write_bytes(bytes(100))
    with pytest.raises(ValueError, match="width"):
        irnuc.read(raw)  # raw needs width and height
    with pytest.raises(ValueError):
        irnuc.read(raw, width=7, height=7)  # 100 bytes is not a whole number of frames


def test_bad_arguments(tmp_path):
    with pytest.raises(ValueError, match="endian"):
        irnuc.read(tmp_path / "x.bin", width=4, height=4, endian="middle")
    with pytest.raises(ValueError, match="dtype"):
        irnuc.read(tmp_path / "x.bin", width=4, height=4, dtype="u32")
    with pytest.raises(ValueError, match="unknown keyword 'widht'"):
        irnuc.read(tmp_path / "x.bin", widht=4)
    with pytest.raises(ValueError, match="u16"):  # f32 cannot go to PNG
        irnuc.write(str(tmp_path / "pngs") + "/", np.zeros((1, 4, 4), np.float32))
    with pytest.raises(ValueError, match="2-D"):
        irnuc.write(tmp_path / "x.npy", np.zeros(5, np.uint16))
    assert not os.path.exists(tmp_path / "pngs")


_READER_THREADS = r"""
import sys, threading
import numpy as np
import irnuc

path = sys.argv[1]
a = np.repeat(np.arange(300, dtype=np.uint16), 16 * 16).reshape(300, 16, 16)
irnuc.write(path, a)

# Four threads share one reader: every frame comes out exactly once.
got, errors = [], []
with irnuc.open(path) as r:
    def reader():
        try:
            while True:
                c = r.read(1)
                if c.shape[0] == 0:
                    return
                got.append(int(c[0, 0, 0]))
                _ = r.index, r.shape
        except Exception as e:
            errors.append(e)
    ts = [threading.Thread(target=reader) for _ in range(4)]
    for t in ts: t.start()
    for t in ts: t.join()
assert not errors, errors
assert sorted(got) == list(range(300)), len(got)

# close() while others read and iterate: they stop with "closed", nothing hangs or crashes.
for _ in range(20):
    r = irnuc.open(path)
    stop = []
    def worker(use_next):
        try:
            while True:
                if use_next:
                    next(r)
                else:
                    r.read(1)
        except (ValueError, StopIteration) as e:
            stop.append(e)
    ts = [threading.Thread(target=worker, args=(i % 2 == 0,)) for i in range(3)]
    for t in ts: t.start()
    r.close()
    for t in ts: t.join()
    assert len(stop) == 3
print("ok")
"""


def test_reader_shared_by_threads_does_not_deadlock(tmp_path):
    import subprocess
    import sys

    # A subprocess with a timeout: a deadlock fails the test instead of hanging the run.
    script = tmp_path / "threads.py"
    script.write_text(_READER_THREADS)
    p = subprocess.run([sys.executable, str(script), str(tmp_path / "s.npy")],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and p.stdout.strip() == "ok", p.stderr
