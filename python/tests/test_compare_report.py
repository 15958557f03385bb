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
        assert png_size(os.path.join(rep, name)) == (750, 400), name  # 7.5x4 in at 100 dpi
        assert f'src="{name}"' in page
    for method in ("raw", "kalman", "kalman-dg"):
        assert re.search(rf"<td>{re.escape(method)}</td>", page), method
    assert not list(rep.glob("*.tmp*")), "temporary files left behind"


def test_compare_report_errors(tmp_path):
    import irnuc.compare_report as cr

    assert cr.main([]) == 1
    assert cr.main([str(tmp_path / "missing")]) == 2
