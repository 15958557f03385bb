# SPDX-License-Identifier: Apache-2.0
"""Temporaries: no file is removed for its name, each run removes its own; and the readers'
frame-size ceiling is a keyword."""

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


def test_files_named_like_old_temporaries_survive_a_write(tmp_path):
    """A name (or a dead PID in it) proves nothing about who made a file: nothing is swept."""
    dead = dead_pid()
    names = [f".out.npy.tmp.{dead}.0", ".mydata.tmp.2024.txt", ".vim.tmp.12.swp"]
    for n in names:
        (tmp_path / n).write_text(n)
    folder = tmp_path / ".photos.tmp.31337.x"
    folder.mkdir()
    (folder / "a.jpg").write_text("photo")
    moved = tmp_path / f".prev.tmp.{dead}.q1.old"
    moved.mkdir()
    (moved / "index.html").write_text("previous")
    with _atomic.replacing_file(str(tmp_path / "new.txt")) as f:
        f.write("new")
    with _atomic.replacing_folder(str(tmp_path / "rep"), "index.html") as d:
        open(os.path.join(d, "index.html"), "w").close()
    assert sorted(os.listdir(tmp_path)) == sorted(
        names + [folder.name, moved.name, "new.txt", "rep"])
    for n in names:
        assert (tmp_path / n).read_text() == n
    assert (folder / "a.jpg").read_text() == "photo"
    assert (moved / "index.html").read_text() == "previous"


def test_python_temporaries_are_unguessable_and_removed(tmp_path):
    seen = []
    with _atomic.replacing_file(str(tmp_path / "a.txt")) as f:
        seen = os.listdir(tmp_path)
        f.write("a")
    assert len(seen) == 1 and seen[0].startswith(".a.txt.irnuc-tmp-py.")
    with _atomic.replacing_folder(str(tmp_path / "rep"), "index.html") as d:
        seen = [n for n in os.listdir(tmp_path) if n.startswith(".rep")]
        open(os.path.join(d, "index.html"), "w").close()
    assert len(seen) == 1 and seen[0].startswith(".rep.irnuc-tmp-py.")
    assert sorted(os.listdir(tmp_path)) == ["a.txt", "rep"]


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
