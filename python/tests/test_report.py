# SPDX-License-Identifier: Apache-2.0
"""The report: valid PNGs of the sizes report_figures.py sets, an HTML page referencing every one of
them, the command line the CLI calls, and all-or-nothing output."""

import html
import importlib
import inspect
import json
import os
import re
import struct
import subprocess
import sys

import numpy as np
import pytest

# Skips the module cleanly when the C++ extension is not built (nothing here runs without it).
irnuc = pytest.importorskip(
    "irnuc", reason="the irnuc extension is not built (build _irnuc; PYTHONPATH=build/python)")

rep = importlib.import_module("irnuc.report_figures")

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

#: The figure stems any method's declared diagnostics draw into.
DECLARED_FIGURES = {d["figure"] or d["name"] for m in irnuc.methods() for d in m["diagnostics"]}


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == PNG_SIGNATURE, f"{path} is not a PNG"
    length, kind = struct.unpack(">I4s", head[8:16])
    assert kind == b"IHDR" and length == 13
    return struct.unpack(">II", head[16:24])


def py_env():
    """The environment for `python -m irnuc.report` in another folder: this irnuc, absolute."""
    pkg = os.path.dirname(os.path.dirname(os.path.abspath(irnuc.__file__)))
    old = os.environ.get("PYTHONPATH")
    return dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=pkg + (":" + old if old else ""))


def px(size_in):
    return (int(size_in[0] * rep.DPI), int(size_in[1] * rep.DPI))


def expected_sizes(with_truth):
    frame = px(rep.frame_figure_size_in(3 if with_truth else 2))
    series = px(rep.SERIES_SIZE_IN)
    metric = px(rep.METRIC_SIZE_IN)
    # The Kalman methods' P_k and K_k figures, which every report here has.
    sizes = {"covariance.png": series, "kalman_gain.png": series}
    names = ["rmse.png", "q.png"] if with_truth else ["roughness.png", "colnoise.png",
                                                      "rownoise.png"]
    names.append("sharpness.png")
    sizes.update({n: metric for n in names})
    return frame, sizes


def check_report(out, n, with_truth, selected=None):
    frame_size, sizes = expected_sizes(with_truth)
    pngs = sorted(f for f in os.listdir(out) if f.endswith(".png"))
    frames = [f for f in pngs if f.startswith("frame_")]
    want = selected or rep.select_frames(n)
    assert frames == [f"frame_{k:05d}.png" for k in want]
    for f in frames:
        assert png_size(os.path.join(out, f)) == frame_size, f
    for name, size in sizes.items():
        assert name in pngs, name
        assert png_size(os.path.join(out, name)) == size, name
    # The no-truth judgement (sizes follow the frame shape): side by side and the correction map.
    judge = {f for f in pngs if f.startswith("side_")} | {"correction_map.png"}
    assert len(judge) >= 2
    # Further figures of declared diagnostics (kalman-robust's updated_fraction), series-sized.
    diag = {f for f in pngs if f[:-4] in DECLARED_FIGURES} - set(sizes)
    for f in diag:
        assert png_size(os.path.join(out, f)) == px(rep.SERIES_SIZE_IN), f
    assert set(pngs) == set(frames) | set(sizes) | judge | diag
    page = open(os.path.join(out, "index.html"), encoding="utf-8").read()
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    refs = re.findall(r"<img src='([^']+)'", page)
    assert sorted(refs) == pngs  # every PNG, by relative path, and nothing else
    assert "http" not in page.split("</style>")[0]  # self-contained: no external resources
    summary = json.load(open(os.path.join(out, "summary.json")))
    assert summary["frames"] == n and summary["with_truth"] == with_truth
    assert sorted(f["file"] for f in summary["figures"]) == pngs
    return page, summary


@pytest.fixture(scope="module")
def run():
    raw, truth = irnuc.simulate(frames=120, size=(48, 32), seed=5)
    cor, stats = irnuc.correct(raw, mask=7, probe=(10, 10))
    return raw, truth, cor, stats


def test_select_frames():
    # 0-based: the paper's 10th, 100th, 1000th... frames are 9, 99, 999.
    assert rep.select_frames(1500) == [9, 99, 999, 1499]
    assert rep.select_frames(4000) == [9, 99, 999, 1999, 2999, 3999]
    assert rep.select_frames(5000) == [9, 99, 999, 1999, 2999, 3999, 4999]
    assert rep.select_frames(100) == [9, 99]
    assert rep.select_frames(5) == [0, 4]
    assert rep.select_frames(1) == [0]
    assert rep.select_frames(50, [3, 1, 3]) == [1, 3]
    assert rep.select_frames(100, first=500) == [509, 599]  # counted from the range's start
    for bad in ([50], [-1]):
        with pytest.raises(ValueError, match="0-based"):
            rep.select_frames(50, bad)
    with pytest.raises(ValueError, match="outside 500..599"):
        rep.select_frames(100, [10], first=500)


def test_frame_ranges_parse_like_the_cli():
    from irnuc.report_data import parse_frame_range

    assert parse_frame_range(None) == (0, None)
    assert parse_frame_range("100:400") == (100, 400)
    assert parse_frame_range("100:") == (100, None)
    assert parse_frame_range(":400") == (0, 400)
    assert parse_frame_range((3, 9)) == (3, 9)
    assert parse_frame_range(slice(2, None)) == (2, None)
    for bad in ("5", "3:3", "4:2", "-1:4", "a:b", (5, 1), slice(0, 9, 2)):
        with pytest.raises(ValueError):
            parse_frame_range(bad)


def test_report_over_a_range(tmp_path, run):
    raw, truth, cor, stats = run
    irnuc.report(raw, cor, stats, truth=truth, out_dir=tmp_path / "a", frames="20:80")
    page, summary = check_report(tmp_path / "a", 60, True, selected=[29, 79])
    assert summary["first_frame"] == 20
    assert "20..79" in page
    rows = {r["metric"]: r for r in summary["metrics"]}
    rm = irnuc.metrics.rmse(truth, cor)
    assert rows["rmse"]["corrected_first"] == pytest.approx(rm[20])
    assert rows["rmse"]["corrected_last10"] == pytest.approx(rm[74:80].mean())
    # A corrected sequence (and stats) of exactly the range, as `irnuc correct --frames 20:80`
    # writes them, gives the same report.
    part = {k: v[20:80] for k, v in stats.items()}
    irnuc.report(raw, cor[20:80], part, truth=truth, out_dir=tmp_path / "b", frames=(20, 80),
                 show=[20, 50])
    _, s2 = check_report(tmp_path / "b", 60, True, selected=[20, 50])
    assert s2["metrics"] == summary["metrics"]
    with pytest.raises(ValueError, match="corrected"):
        irnuc.report(raw, cor[:30], stats, out_dir=tmp_path / "c", frames="20:80")
    with pytest.raises(ValueError, match="select no frame"):
        irnuc.report(raw, cor, stats, out_dir=tmp_path / "c", frames="500:")
    assert not (tmp_path / "c").exists()


def test_page_title_without_metadata(tmp_path, run):
    raw, _, cor, stats = run
    irnuc.report(raw, cor, stats, out_dir=tmp_path / "r")
    page = open(tmp_path / "r" / "index.html", encoding="utf-8").read()
    assert "unknown method" not in page
    assert "<title>irnuc report: array</title>" in page


def test_report_from_arrays_with_truth(tmp_path, run):
    raw, truth, cor, stats = run
    meta = {"method": "kalman", "citation": "Sobarzo & Torres 2005", "params": {"mask": 7}}
    page_path = irnuc.report(raw, cor, stats, truth=truth, out_dir=tmp_path / "r", meta=meta)
    assert page_path == str(tmp_path / "r" / "index.html")
    page, summary = check_report(tmp_path / "r", len(raw), True)
    assert "Sobarzo &amp; Torres 2005" in page and "mask" in page
    rows = {r["metric"]: r for r in summary["metrics"]}
    rm = irnuc.metrics.rmse(truth, cor)
    assert rows["rmse"]["corrected_first"] == pytest.approx(rm[0])
    assert rows["rmse"]["corrected_last10"] == pytest.approx(rm[-12:].mean())
    assert rows["q"]["corrected_last10"] > rows["q"]["raw_last10"]
    assert not [f for f in os.listdir(tmp_path) if f != "r"]  # no temporaries left


def test_report_without_truth(tmp_path, run):
    raw, _, cor, stats = run
    irnuc.report(raw, cor, stats, out_dir=tmp_path / "r", show=[0, 59])
    page, summary = check_report(tmp_path / "r", len(raw), False, selected=[0, 59])
    assert [r["metric"] for r in summary["metrics"]] == ["roughness", "colnoise", "rownoise",
                                                         "sharpness"]
    assert "No run metadata" in page


def test_method_without_covariance(tmp_path, run):
    raw, _, _, _ = run
    cor, stats = irnuc.correct(raw, "cs")
    irnuc.report(raw, cor, stats, out_dir=tmp_path / "r")
    pngs = os.listdir(tmp_path / "r")
    assert "covariance.png" not in pngs and "kalman_gain.png" not in pngs
    assert "declares no per-frame diagnostics" in open(tmp_path / "r" / "index.html").read()


def declared_figures(method):
    m = next(m for m in irnuc.methods() if m["name"] == method)
    return {(d["figure"] or d["name"]) + ".png" for d in m["diagnostics"] if not d["probe_only"]}


@pytest.mark.parametrize("method", ["kalman-mr", "gated-lms"])
def test_report_draws_what_the_method_declares(tmp_path, run, method):
    raw, _, _, _ = run
    cor, stats = irnuc.correct(raw, method)
    irnuc.report(raw, cor, stats, out_dir=tmp_path / "r", meta={"method": method})
    pngs = set(os.listdir(tmp_path / "r"))
    want = declared_figures(method)
    assert want and want <= pngs
    # No figure of another method's diagnostics (the Kalman P_k and K_k).
    assert not (pngs & (DECLARED_FIGURES_PNG - want))
    page = open(tmp_path / "r" / "index.html").read()
    for d in next(m for m in irnuc.methods() if m["name"] == method)["diagnostics"]:
        assert html.escape(d["meaning"]) in page  # the declared meaning is the caption


DECLARED_FIGURES_PNG = {f + ".png" for f in DECLARED_FIGURES}


def test_command_line_on_cli_outputs(cli, tmp_path):
    d = tmp_path
    subprocess.run([cli, "simulate", "--size", "32x32", "--frames", "110", "--seed", "2",
                    "-o", "raw.tif", "--truth", "truth.npy"], cwd=d, check=True,
                   capture_output=True)
    subprocess.run([cli, "correct", "raw.tif", "-o", "cor.npy", "--stats", "s.csv", "--meta",
                    "m.json", "--mask", "7"], cwd=d, check=True, capture_output=True)
    r = subprocess.run([sys.executable, "-m", "irnuc.report", "--raw", "raw.tif", "--corrected",
                        "cor.npy", "--stats", "s.csv", "--truth", "truth.npy", "--meta", "m.json",
                        "-o", "rep"], cwd=d, env=py_env(), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "RuntimeWarning" not in r.stderr
    page, _ = check_report(d / "rep", 110, True)
    assert "kalman" in page and "Simulation" in page  # meta and the truth's sidecar
    # And through the CLI's own runner (irnuc report), replacing the earlier report.
    r = subprocess.run([cli, "report", "--raw", "raw.tif", "--corrected", "cor.npy", "--stats",
                        "s.csv", "-o", "rep"], cwd=d, env=py_env(), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    check_report(d / "rep", 110, False)
    # A range, with the frames to draw, through both command lines; the page is named after
    # the method of --meta.
    r = subprocess.run([cli, "report", "--raw", "raw.tif", "--corrected", "cor.npy", "--stats",
                        "s.csv", "--meta", "m.json", "--frames", "50:", "--show-frames",
                        "50,60", "-o", "rep"], cwd=d, env=py_env(), capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    page, summary = check_report(d / "rep", 60, False, selected=[50, 60])
    assert "<title>irnuc report: kalman-robust</title>" in page and summary["first_frame"] == 50
    subprocess.run([cli, "correct", "raw.tif", "--frames", "50:", "-o", "part.npy", "--stats",
                    "p.csv", "--mask", "7"], cwd=d, check=True, capture_output=True)
    r = subprocess.run([sys.executable, "-m", "irnuc.report", "--raw", "raw.tif", "--corrected",
                        "part.npy", "--stats", "p.csv", "--frames", "50:", "-o", "rep2"], cwd=d,
                       env=py_env(), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert json.load(open(d / "rep2" / "summary.json"))["metrics"] == summary["metrics"]
    for bad in (["--frames", "9"], ["--show-frames", "a,b"]):
        r = subprocess.run([sys.executable, "-m", "irnuc.report", "--raw", "raw.tif",
                            "--corrected", "cor.npy", "--stats", "s.csv", "-o", "rep3"] + bad,
                           cwd=d, env=py_env(), capture_output=True, text=True)
        assert r.returncode == 1, (bad, r.stderr)
    assert not (d / "rep3").exists()


def test_command_line_errors(tmp_path, run):
    raw, _, cor, stats = run
    r = subprocess.run([sys.executable, "-m", "irnuc.report", "--raw", "x.npy"], cwd=tmp_path,
                       env=py_env(), capture_output=True, text=True)
    assert r.returncode == 1 and "--corrected" in r.stderr
    r = subprocess.run([sys.executable, "-m", "irnuc.report", "--raw", "x.npy", "--corrected",
                        "y.npy", "--stats", "s.csv", "-o", "rep"], cwd=tmp_path,
                       env=py_env(), capture_output=True, text=True)
    assert r.returncode == 2 and "x.npy" in r.stderr
    assert os.listdir(tmp_path) == []


def test_failure_leaves_nothing(tmp_path, run):
    raw, truth, cor, stats = run
    with pytest.raises(ValueError, match="frames"):
        irnuc.report(raw, cor[:-1], stats, out_dir=tmp_path / "r")
    with pytest.raises(ValueError, match="stats"):
        bad = tmp_path / "bad.csv"
        bad.write_text("not,a,stats,file\n")
        irnuc.report(raw, cor, bad, out_dir=tmp_path / "r")
    assert sorted(os.listdir(tmp_path)) == ["bad.csv"]
    # A failure half-way (a frame beyond the sequence) leaves no temporary folder either.
    with pytest.raises(ValueError):
        irnuc.report(raw, cor, stats, out_dir=tmp_path / "r", show=[1000])
    assert sorted(os.listdir(tmp_path)) == ["bad.csv"]


def test_existing_folders(tmp_path, run):
    raw, _, cor, stats = run
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep me")
    with pytest.raises(FileExistsError):
        irnuc.report(raw[:20], cor[:20], {k: v[:20] for k, v in stats.items()}, out_dir=foreign)
    assert os.listdir(foreign) == ["notes.txt"]
    empty = tmp_path / "empty"
    empty.mkdir()
    irnuc.report(raw[:20], cor[:20], {k: v[:20] for k, v in stats.items()}, out_dir=empty)
    assert (empty / "index.html").exists()


def test_report_is_a_function_and_the_module_only_its_command_line(tmp_path, run):
    raw, _, cor, stats = run
    assert inspect.isfunction(irnuc.report) and irnuc.report is rep.report
    # Importing the command-line module would shadow the function: it refuses, and
    # irnuc.report stays the function.
    with pytest.raises(ImportError, match="irnuc.report_figures"):
        importlib.import_module("irnuc.report")
    assert "irnuc.report" not in sys.modules
    assert inspect.isfunction(irnuc.report)
    irnuc.report(raw[:15], cor[:15], {k: v[:15] for k, v in stats.items()}, out_dir=tmp_path / "r")
    assert (tmp_path / "r" / "index.html").exists()


def test_cli_report_on_a_raw_dump_computes_what_is_missing(cli, tmp_path):
    # Issue 20 item 7: the input flags of `irnuc correct` (a raw dump with a header before each
    # frame), no --corrected and no --stats: the report corrects the sequence itself.
    import numpy as np

    raw, _ = irnuc.simulate(frames=40, size=(32, 24), seed=4)
    with open(tmp_path / "dump.dat", "wb") as f:
        for k, frame in enumerate(raw):
            f.write(bytes([k % 256]) * 8)  # an 8-byte frame header
            f.write(frame.astype("<u2").tobytes())
    r = subprocess.run([cli, "report", "--raw", "dump.dat", "--width", "32", "--height", "24",
                        "--frame-header", "8", "--method", "kalman", "--mask", "7", "-o", "rep"],
                       cwd=tmp_path, env=py_env(), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    page, summary = check_report(tmp_path / "rep", 40, False)
    assert summary["method"] == "kalman"
    assert "covariance.png" in os.listdir(tmp_path / "rep")  # the stats were computed
    # The same figures as from `irnuc correct` outputs of the same run.
    np.save(tmp_path / "raw.npy", raw)
    subprocess.run([cli, "correct", "raw.npy", "-o", "cor.npy", "--method", "kalman", "--mask",
                    "7"], cwd=tmp_path, check=True, capture_output=True)
    ref = json.load(open(tmp_path / "rep" / "summary.json"))
    r = subprocess.run([cli, "report", "--raw", "raw.npy", "--corrected", "cor.npy", "-o", "rep2"],
                       cwd=tmp_path, env=py_env(), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr  # --stats is not required
    other = json.load(open(tmp_path / "rep2" / "summary.json"))
    assert json.dumps(other["metrics"]) == json.dumps(ref["metrics"])  # NaN-safe
    assert "covariance.png" not in os.listdir(tmp_path / "rep2")  # no stats: no P figure
    # Bad usage is still refused before any work: an unknown flag names itself.
    r = subprocess.run([cli, "report", "--raw", "dump.dat", "--widht", "32"], cwd=tmp_path,
                       capture_output=True, text=True)
    assert r.returncode == 1 and "did you mean --width" in r.stderr


def test_progress_names_each_stage(run, tmp_path, capsys):
    # Issue 20 item 7: the report says what it is doing (the CLI asks for it on a terminal).
    raw, _, cor, stats = run
    rep.report(raw, cor, stats, out_dir=tmp_path / "r", progress=True)
    err = capsys.readouterr().err
    assert "[1/6] measuring the raw frames" in err and "[6/6] writing the page" in err
    rep.report(raw, cor, stats, out_dir=tmp_path / "r2")
    assert capsys.readouterr().err == ""


def test_report_tells_when_kalman_mr_learns_nothing(tmp_path):
    # A still camera: kalman-mr's declared rule on its learnt flag fires, as in `irnuc correct`.
    import numpy as np

    raw, _ = irnuc.simulate(frames=30, size=(48, 32), seed=4, motion="still")
    cor, stats = irnuc.correct(raw, "kalman-mr")
    assert not stats["learnt"][1:].any()
    irnuc.report(raw, cor, stats, out_dir=tmp_path / "r", meta={"method": "kalman-mr"})
    page = open(tmp_path / "r" / "index.html").read()
    assert "No usable shift in 100 % of frames" in page
    # The same stats with every frame learnt give no such note.
    irnuc.report(raw, cor, dict(stats, learnt=np.ones(30)), out_dir=tmp_path / "r2",
                 meta={"method": "kalman-mr"})
    assert "No usable shift" not in open(tmp_path / "r2" / "index.html").read()


def _stats_csv(path, stats, frames):
    cols = [k for k in stats if k != "frame"]
    lines = ["frame," + ",".join(cols)]
    for i, f in enumerate(frames):
        lines.append(f"{f}," + ",".join(repr(float(stats[c][i])) for c in cols))
    path.write_text("\n".join(lines) + "\n")
    return path


def test_stats_csv_with_bad_frame_numbers_is_refused(tmp_path, run):
    raw, _, cor, stats = run
    n = len(stats["frame"])
    ok = list(range(n))
    for frames, line, what in [(ok[:3] + [2] + ok[4:], 5, "repeats"),
                               (ok[:5] + [1] + ok[6:], 7, "goes back"),
                               ([-1] + ok[1:], 2, "not a whole number"),
                               (ok[:7] + ["1e18"] + ok[8:], 9, "not a whole number"),
                               (ok[:2] + ["2.5"] + ok[3:], 4, "not a whole number")]:
        bad = _stats_csv(tmp_path / "bad.csv", stats, frames)
        with pytest.raises(ValueError, match=rf"bad\.csv: line {line}: .*{what}"):
            irnuc.report(raw, cor, bad, out_dir=tmp_path / "r")
        assert not (tmp_path / "r").exists()
    with pytest.raises(ValueError, match="stats row 1: .*repeats"):
        irnuc.report(raw, cor, dict(stats, frame=[0] * n), out_dir=tmp_path / "r")
    # The command line: exit 2, the file and line named, no traceback, no folder.
    np.save(tmp_path / "raw.npy", raw)
    np.save(tmp_path / "cor.npy", cor)
    _stats_csv(tmp_path / "bad.csv", stats, ["1e18"] + ok[1:])
    r = subprocess.run([sys.executable, "-m", "irnuc.report", "--raw", "raw.npy", "--corrected",
                        "cor.npy", "--stats", "bad.csv", "-o", "rep"], cwd=tmp_path,
                       env=py_env(), capture_output=True, text=True)
    assert r.returncode == 2 and "bad.csv: line 2" in r.stderr, r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "rep").exists()


def test_hostile_meta_is_refused_naming_the_file(tmp_path, run):
    raw, _, cor, stats = run
    np.save(tmp_path / "raw.npy", raw)
    np.save(tmp_path / "cor.npy", cor)
    _stats_csv(tmp_path / "s.csv", stats, list(range(len(stats["frame"]))))
    for text, what in [("[1, 2]", "JSON object"), ('"kalman"', "JSON object"),
                       ('{"method": 3}', "'method'"), ('{"seconds": "fast"}', "'seconds'"),
                       ('{"probe": "10,10"}', "'probe'"), ('{"probe": [1]}', "'probe'"),
                       ('{"params": [1]}', "'params'"), ('{"param_table": {"a": 1}}',
                                                         "'param_table'"),
                       ("\xff\xfe", "not valid JSON")]:
        (tmp_path / "m.json").write_bytes(text.encode("latin-1"))
        r = subprocess.run([sys.executable, "-m", "irnuc.report", "--raw", "raw.npy",
                            "--corrected", "cor.npy", "--stats", "s.csv", "--meta", "m.json",
                            "-o", "rep"], cwd=tmp_path, env=py_env(), capture_output=True,
                           text=True)
        assert r.returncode == 2, (text, r.stderr)
        assert "m.json: " in r.stderr and what in r.stderr, (text, r.stderr)
        assert "Traceback" not in r.stderr and not (tmp_path / "rep").exists(), text
    # Missing keys are fine: the page leaves them out.
    irnuc.report(raw, cor, stats, out_dir=tmp_path / "ok", meta={"params": {"q": 1}})
    assert (tmp_path / "ok" / "index.html").exists()
