# SPDX-License-Identifier: Apache-2.0
"""`irnuc compare --report DIR`: the comparison figures and page written by irnuc.compare_report."""

import os
import re
import subprocess

import pytest

pytest.importorskip("irnuc._irnuc", reason="the irnuc extension is not built")

from test_report import png_size  # noqa: E402


def test_compare_report_on_a_tiny_ghost_run(cli, tmp_path):
    run = lambda *a: subprocess.run([cli, *a], cwd=tmp_path, capture_output=True, text=True)
    r = run("simulate", "--scenario", "ghost", "--size", "48x48", "--frames", "300",
            "--ghost-stare-start", "80", "--ghost-leave", "180", "--ghost-resume", "220",
            "-o", "raw.npy", "--truth", "truth.npy")
    assert r.returncode == 0, r.stderr
    r = run("compare", "raw.npy", "--truth", "truth.npy", "--methods", "kalman,kalman-dg",
            "--threads", "1", "--report", "rep")
    assert r.returncode == 0, r.stderr
    assert "report: rep/index.html" in r.stdout
    rep = tmp_path / "rep"
    page = (rep / "index.html").read_text(encoding="utf-8")
    pngs = sorted(p.name for p in rep.glob("*.png"))
    for col in ("rmse", "q", "roughness", "colnoise", "ghost_region_error"):
        assert f"compare_{col}.png" in pngs
    for name in pngs:
        if name.startswith("compare_"):
            assert png_size(os.path.join(rep, name)) == (750, 400), name  # 7.5x4 in at 100 dpi
        assert f'src="{name}"' in page
    for method in ("raw", "kalman", "kalman-dg"):
        assert re.search(rf"<td>{re.escape(method)}</td>", page), method
    assert not list(rep.glob("*.tmp*")), "temporary files left behind"


def test_compare_report_errors(tmp_path):
    import irnuc.compare_report as cr

    assert cr.main([]) == 1
    assert cr.main([str(tmp_path / "missing")]) == 2


def test_outputs_are_renamed_into_place(tmp_path, monkeypatch):
    """Every file of a report is written under a temporary name: a failure leaves the earlier
    file as it was and no temporary behind; a success gives a plain open()'s permissions."""
    from irnuc._atomic import replacing_file, save_figure

    page = tmp_path / "index.html"
    page.write_text("earlier")
    with pytest.raises(RuntimeError):
        with replacing_file(str(page), "w", encoding="utf-8") as f:
            f.write("half")
            raise RuntimeError("interrupted")
    assert page.read_text() == "earlier" and os.listdir(tmp_path) == ["index.html"]

    from matplotlib.figure import Figure

    def failing_savefig(self, f, **kw):
        f.write(b"\x89PNG partial")
        raise OSError("disk full")

    monkeypatch.setattr(Figure, "savefig", failing_savefig)
    with pytest.raises(OSError, match="disk full"):
        save_figure(Figure(), str(tmp_path / "compare_q.png"), dpi=100)
    assert os.listdir(tmp_path) == ["index.html"]
    monkeypatch.undo()

    with replacing_file(str(page), "w", encoding="utf-8") as f:
        f.write("new")
    plain = tmp_path / "plain"
    plain.write_text("x")
    assert page.read_text() == "new"
    assert os.stat(page).st_mode & 0o777 == os.stat(plain).st_mode & 0o777
