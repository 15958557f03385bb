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


def test_correction_maps_each_get_their_own_scale(tmp_path):
    # Issue 20 item 3: a gentle method's map is not drawn on the scale of a hard one.
    import numpy as np

    from irnuc.frame_figures import correction_png

    rng = np.random.default_rng(1)
    gentle = rng.normal(0, 0.5, (40, 48))
    hard = rng.normal(0, 50.0, (40, 48))
    amps = correction_png(str(tmp_path / "maps.png"), [("gentle", gentle), ("hard", hard)], "t")
    assert len(amps) == 2
    for a, m in zip(amps, (gentle, hard)):
        assert a == pytest.approx(np.percentile(np.abs(m), 99.5))
    assert amps[1] > 50 * amps[0]
    assert png_size(tmp_path / "maps.png")[0] > 0


def test_compare_page_shows_the_verdict_and_bold_winners(cli, tmp_path):
    import json

    run = lambda *a: subprocess.run([cli, *a], cwd=tmp_path, capture_output=True, text=True)
    r = run("simulate", "--size", "48x40", "--frames", "120", "-o", "raw.npy", "--truth", "t.npy")
    assert r.returncode == 0, r.stderr
    r = run("compare", "raw.npy", "--methods", "kalman-robust,highpass,lms", "--threads", "1",
            "--report", "rep")
    assert r.returncode == 0, r.stderr
    verdict = json.load(open(tmp_path / "rep" / "verdict.json"))
    page = (tmp_path / "rep" / "index.html").read_text(encoding="utf-8")
    said = re.search(r"^verdict: (?:use (\S+):|none)", r.stdout, re.M)
    assert said, r.stdout
    if verdict["method"]:
        assert said.group(1) == verdict["method"]
        assert f"Verdict: use {verdict['method']}" in page
    assert "own colour scale" in page
    summary = json.load(open(tmp_path / "rep" / "summary.json"))
    cols = [c for c in re.findall(r"<th>([^<]+)</th>", page)]
    # Each winner's cell is bold, in its row and column.
    for key, method in verdict["winners"].items():
        col = {"sharp": "sharpness_ratio", "leak": "scene_leak", "converge": "frames_to_converge",
               "ghost": "ghost_excess"}.get(key, key)
        row = next(x for x in re.findall(r"<tr>(.*?)</tr>", page) if f"<td>{method}</td>" in x)
        cells = re.findall(r"<td>(.*?)</td>", row)
        assert cells[cols.index(col)].startswith("<b>"), (key, method, row)
    assert {r["method"] for r in summary["rows"]} >= set(verdict["winners"].values())
