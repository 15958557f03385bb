# SPDX-License-Identifier: Apache-2.0
"""Killed runs' temporaries are swept by the next write (C++ and Python names alike), and the
readers' frame-size ceiling is a keyword."""

import os
import subprocess
import sys

import numpy as np
import pytest

from irnuc import _atomic


def dead_pid():
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_stale_temporaries_of_dead_processes_are_swept(tmp_path):
    dead, live = dead_pid(), os.getppid()
    (tmp_path / f".out.npy.tmp.{dead}.0").write_bytes(b"x")          # C++ writer's file
    (tmp_path / f".report.html.tmp.{dead}.k2j_9").write_text("x")    # Python's mkstemp name
    folder = tmp_path / f".figs.tmp.{dead}.abc"
    folder.mkdir()
    (folder / "a.png").write_bytes(b"x")
    moved = tmp_path / f".prev.tmp.{dead}.q1.old"                    # a swap that died midway
    moved.mkdir()
    (moved / "index.html").write_text("previous")
    (tmp_path / f".mine.tmp.{live}.0").write_bytes(b"x")             # a live process's: kept
    (tmp_path / ".hidden.png").write_bytes(b"x")                     # not a temporary: kept
    with _atomic.replacing_file(str(tmp_path / "new.txt")) as f:
        f.write("new")
    assert sorted(os.listdir(tmp_path)) == sorted(
        [f".mine.tmp.{live}.0", ".hidden.png", "new.txt", "prev"])
    assert (tmp_path / "prev" / "index.html").read_text() == "previous"


def test_python_temporaries_carry_the_pid(tmp_path):
    seen = []
    with _atomic.replacing_file(str(tmp_path / "a.txt")) as f:
        seen = os.listdir(tmp_path)
        f.write("a")
    assert len(seen) == 1 and seen[0].startswith(f".a.txt.tmp.{os.getpid()}.")
    with _atomic.replacing_folder(str(tmp_path / "rep"), "index.html") as d:
        seen = [n for n in os.listdir(tmp_path) if n.startswith(".rep")]
        open(os.path.join(d, "index.html"), "w").close()
    assert len(seen) == 1 and seen[0].startswith(f".rep.tmp.{os.getpid()}.")


def test_max_pixels_keyword(tmp_path):
    irnuc = pytest.importorskip("irnuc._irnuc", reason="the irnuc extension is not built")
    import irnuc as ir
    p = tmp_path / "a.tif"
    ir.write(p, np.zeros((2, 8, 16), np.uint16))
    with pytest.raises(ValueError, match="frame-size ceiling"):
        ir.read(p, max_pixels=100)
    assert ir.read(p, max_pixels=128).shape == (2, 8, 16)
    with pytest.raises(ValueError, match="max_pixels"):
        ir.read(p, max_pixels=0)


def test_batch_refuses_an_output_that_is_its_input_through_an_aliased_folder(tmp_path):
    """Issue 21, item 2: `irnuc batch in/a.npy -o alias` with alias -> in replaced the input."""
    import irnuc.dask
    (tmp_path / "in").mkdir()
    a = tmp_path / "in" / "a.npy"
    np.save(a, np.full((3, 8, 8), 1000, np.uint16))
    before = a.read_bytes()
    os.symlink("in", tmp_path / "alias")
    with pytest.raises(ValueError, match="overwritten by its own output"):
        irnuc.dask.correct_files([str(a)], str(tmp_path / "alias"), method="kalman")
    assert a.read_bytes() == before
