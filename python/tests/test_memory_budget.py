# SPDX-License-Identifier: Apache-2.0
"""The memory budget: a tiny file declaring a huge frame is refused before the run allocates,
naming what it needs and the flag; a budget that holds the run lets it through; Python raises the
same error (issue 27, item 7)."""
import struct
import subprocess
import zlib

import numpy as np
import pytest

import irnuc


def _png(path, w, h):
    """A 16-bit gray PNG of w x h zeros: a few kB that decode to w*h*2 bytes."""
    row = b"\x00" + bytes(2 * w)
    comp = zlib.compressobj(9)
    data = b"".join(comp.compress(row) for _ in range(h)) + comp.flush()

    def chunk(tag, body):
        return (struct.pack(">I", len(body)) + tag + body +
                struct.pack(">I", zlib.crc32(tag + body) & 0xFFFFFFFF))

    ihdr = struct.pack(">IIBBBBB", w, h, 16, 0, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", data) +
                     chunk(b"IEND", b""))
    return path


def _run(cli, *args):
    return subprocess.run([cli, *map(str, args)], capture_output=True, text=True, timeout=300)


def test_tiny_png_of_a_huge_frame_is_refused_before_the_run(cli, tmp_path):
    big = _png(tmp_path / "big.png", 4096, 4096)
    assert big.stat().st_size < 64 * 1024
    out = tmp_path / "out.npy"
    r = _run(cli, "correct", big, "-o", out, "--max-memory", "256M", "-q")
    assert r.returncode == 2, r.stderr
    assert "big.png: 4096x4096 frames need" in r.stderr, r.stderr
    assert "above the memory budget of 268 MB" in r.stderr, r.stderr
    assert "method kalman-robust" in r.stderr and "pipeline rings" in r.stderr, r.stderr
    assert "--max-memory 3G" in r.stderr, r.stderr
    assert not out.exists()
    # convert and evaluate read it too, and refuse it the same way.
    r = _run(cli, "convert", big, "-o", tmp_path / "c.npy", "--max-memory", "64M")
    assert r.returncode == 2 and "4096x4096 frames need" in r.stderr, r.stderr
    r = _run(cli, "evaluate", "--test", big, "--max-memory", "64M")
    assert r.returncode == 2 and "4096x4096 frames need" in r.stderr, r.stderr


def test_a_budget_that_holds_the_run_lets_it_through(cli, tmp_path):
    src = tmp_path / "in.npy"
    np.save(src, (np.arange(4 * 256 * 256, dtype=np.uint16).reshape(4, 256, 256) % 4000) + 3000)
    out = tmp_path / "out.npy"
    r = _run(cli, "correct", src, "-o", out, "--max-memory", "1M", "-q")
    assert r.returncode == 2 and "256x256 frames need" in r.stderr, r.stderr
    assert not out.exists()
    r = _run(cli, "correct", src, "-o", out, "--max-memory", "64M", "-q")
    assert r.returncode == 0, r.stderr
    assert np.load(out).shape == (4, 256, 256)
    r = _run(cli, "correct", src, "-o", out, "--max-memory", "lots")
    assert r.returncode == 1 and "memory size 'lots' is not a byte count" in r.stderr, r.stderr


def test_python_raises_the_same_error(tmp_path):
    big = _png(tmp_path / "big.png", 4096, 4096)
    out = tmp_path / "out.npy"
    with pytest.raises(irnuc.DataError, match=r"4096x4096 frames need .* memory budget of 268 MB"):
        irnuc.correct_file(str(big), str(out), max_memory="256M")
    assert not out.exists()
    with pytest.raises(irnuc.DataError, match="4096x4096 frames need"):
        irnuc.open(str(big), max_memory="64M")
