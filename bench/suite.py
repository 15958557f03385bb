#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""The quality suite: every correction method on a fixed, seeded set of simulated sequences
(real clean images under every camera motion profile, and a ghost case) and on two real Lynred
videos without truth; per-sequence tables, a CSV, a Markdown summary and an HTML page.

    PYTHONPATH=build/python /usr/bin/python3 bench/suite.py [--out DIR] [--methods a,b,c]
        [--quick] [--data DIR] [--sets main,lf,null] [--size WxH] [--frames N]
        [--images 101,104,108] [--no-real]

Simulated sequences: 320x240 windows of infrared100 images 101, 104 and 108 (the built-in
synthetic scene when the data folder is absent), 14-bit, sigma_A 0.08, sigma_B 250 DN, sigma_V
8 DN, 600 frames, motions pan, slow, stopgo, jitter, zoom and still (4 objects), seed fixed per
sequence; plus image 101 in the ghost scenario (stare 200, object leaves 400, pan from 450).
Set "lf": pan, slow and jitter with a low-frequency pattern on top (offset shading of std 150 DN
over 64-px cells, column bands of 60 DN and row bands of 30 DN about 25 px wide), motions
"pan+lf", "slow+lf", "jitter+lf". Set "null": the null test, every motion profile on a perfect
camera (no pattern: gain 1, bias 0; raw = truth + 8 DN noise), reported with the RMSE of frame 0
and of the last 10 % beside the input's.
Metrics against the truth: RMSE (mean of the last 10 % of frames, DN), Q (paper eq. 9, same
frames), ghost excess (DN, ghost scenario only), the fraction of pixels with |error| > 2000 DN
and the max |error| over the last 10 %, frames to settle (first frame after which the per-frame
RMSE stays within 1.25x its final value) and throughput (Mpix/s of irnuc.correct).
Real sequences (no truth): the metric table's truth-free measures, means over frames 100-599
(car_origin_1) and 100-399 (scene1), decoded with ffmpeg to gray16le.
--quick: a small set (one image or the synthetic scene, 96x72, 160 frames; 60 frames of each
Lynred video, metrics over frames 30-59) for tests.
Outputs in DIR: suite.csv, summary.md, index.html and img/*.png, each written to a temporary
name and renamed.
"""

import argparse
import csv
import datetime
import html
import math
import os
import pathlib
import shutil
import subprocess
import sys
import time

import numpy as np

import irnuc
import irnuc.metrics as M
# Side-by-side panels with one display stretch, shared with irnuc report and compare --report.
from irnuc.frame_figures import bin2, strip_png

REPO = pathlib.Path(__file__).resolve().parents[1]
DEFAULT_DATA = REPO.parent / "shared" / "data"
MOTIONS = ("pan", "slow", "stopgo", "jitter", "zoom", "still")
LF_MOTIONS = ("pan", "slow", "jitter")
LF_PATTERN = dict(shading_sigma=150.0, shading_cell=64.0, bands_sigma=60.0, bands_width=25.0)
PROFILES = MOTIONS + tuple(f"{m}+lf" for m in LF_MOTIONS)
SETS = ("main", "lf", "null")
BIG_ERROR = 2000.0  # DN: "blunder" threshold of the error fraction
SETTLE = 1.25       # frames to settle: RMSE stays within SETTLE x its final value
#: The metrics of the simulated tables and of the summary, by their role in the metric table:
#: the error against the truth (RMSE), the match with it (Q) and the stripes (column noise).
ERR, MATCH, STRIPES = M.of_role("truth_error"), M.of_role("truth_match"), M.of_role("stripes")
ERR0 = ERR["name"] + "0"  # the error of frame 0


def log(*a):
    print(*a, file=sys.stderr, flush=True)


def atomic_write_text(path, text):
    tmp = str(path) + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


# ---------------------------------------------------------------------------------------------
# The fixed set

def sim_specs(quick, data, sets=SETS, size=None, frames=None, images=None):
    """The simulated sequences: dicts of name, kind (sim or null), scene (path or None),
    simulate() keywords. Seeds: 1-19 for the main set as before, 101+ for lf, 201+ for null."""
    img_dir = data / "infrared100" if data else None
    have_images = img_dir is not None and img_dir.is_dir()
    if not have_images:
        log(f"suite: {img_dir or 'the data folder'} is absent: simulated sequences use the "
            "built-in synthetic scene instead of the infrared100 images")
    images = images or (["101", "104", "108"] if not quick else ["101"])
    size = size or ((96, 72) if quick else (320, 240))
    frames = frames or (160 if quick else 600)
    common = dict(size=size, frames=frames, bits=14, gain_sigma=0.08, bias_sigma=250.0,
                  noise_sigma=8.0)

    def motion_kw(motion):
        kw = {}
        if motion == "stopgo" and quick:
            kw.update(stop_frames=50, go_frames=30)
        if motion == "zoom" and quick:
            kw.update(zoom_rate=0.004)
        return kw

    specs = []
    for im_i, im in enumerate(images):
        scene = (img_dir / f"{im}.png") if have_images else None
        seed = 1 + im_i * len(MOTIONS)
        label = im if have_images else f"synthetic{seed}"
        for m_i, motion in enumerate(MOTIONS):
            if "main" in sets:
                kw = dict(common, motion=motion, seed=seed + m_i, **motion_kw(motion))
                specs.append(dict(name=f"{label}-{motion}", kind="sim", image=label,
                                  motion=motion, scene=scene, kw=kw))
            if "lf" in sets and motion in LF_MOTIONS:
                kw = dict(common, motion=motion, seed=101 + im_i * len(MOTIONS) + m_i,
                          **motion_kw(motion), **LF_PATTERN)
                specs.append(dict(name=f"{label}-{motion}+lf", kind="sim", image=label,
                                  motion=f"{motion}+lf", scene=scene, kw=kw))
            if "null" in sets:
                kw = dict(common, motion=motion, seed=201 + im_i * len(MOTIONS) + m_i,
                          no_pattern=True, **motion_kw(motion))
                specs.append(dict(name=f"{label}-{motion}-null", kind="null", image=label,
                                  motion=motion, scene=scene, kw=kw))
    if "main" not in sets:
        return specs
    seed = 1 + len(images) * len(MOTIONS)
    im = images[0]
    scene = (img_dir / f"{im}.png") if have_images else None
    label = im if have_images else "synthetic1"
    g = (dict(ghost_stare_start=50, ghost_leave=100, ghost_resume=115) if quick else
         dict(ghost_stare_start=200, ghost_leave=400, ghost_resume=450))
    if frames < 600 and not quick:
        g = dict(ghost_stare_start=frames // 3, ghost_leave=frames * 2 // 3,
                 ghost_resume=frames * 3 // 4)
    specs.append(dict(name=f"{label}-ghost", kind="sim", image=label, motion="ghost",
                      scene=scene, kw=dict(common, scenario="ghost", seed=seed, **g)))
    return specs


def real_specs(quick, data):
    lyn = data / "lynred" if data else None
    if lyn is None or not lyn.is_dir():
        log(f"suite: {lyn or 'the data folder'} is absent: skipping the Lynred videos")
        return []
    if shutil.which("ffmpeg") is None:
        log("suite: ffmpeg not found: skipping the Lynred videos")
        return []
    out = []
    for name, frames, rng in (("car_origin_1", 600, (100, 600)), ("scene1", 400, (100, 400))):
        p = lyn / f"{name}.avi"
        if not p.exists():
            log(f"suite: {p} is absent: skipped")
            continue
        if quick:
            frames, rng = 60, (30, 60)
        out.append(dict(name=name, path=p, frames=frames, range=rng))
    return out


def decode(path, frames, w=640, h=480):
    """The first `frames` frames of a video as uint16 (n, h, w) via ffmpeg gray16le."""
    cmd = ["ffmpeg", "-v", "error", "-i", str(path), "-frames:v", str(frames), "-f", "rawvideo",
           "-pix_fmt", "gray16le", "-"]
    data = subprocess.run(cmd, check=True, stdout=subprocess.PIPE).stdout
    n = len(data) // (w * h * 2)
    return np.frombuffer(data[: n * w * h * 2], dtype="<u2").reshape(n, h, w).astype(np.uint16)


# ---------------------------------------------------------------------------------------------
# Metrics

def settle_frames(err, final):
    """First frame k after which err[j] <= SETTLE * final for every j >= k (len if never)."""
    bad = np.nonzero(~(err <= SETTLE * final))[0]
    return int(bad[-1] + 1) if bad.size else 0


def last10(n):
    return max(1, n // 10)


def sim_row(truth, test, ghost, seconds):
    n = truth.shape[0]
    k = last10(n)
    rm = getattr(M, ERR["name"])(truth, test)
    final = float(np.mean(rm[-k:]))
    err = np.abs(test[-k:].astype(np.float32) - truth[-k:])
    row = {ERR["name"]: final, ERR0: float(rm[0]),
           MATCH["name"]: float(np.mean(getattr(M, MATCH["name"])(truth[-k:], test[-k:])))}
    row.update(ghost_excess=float("nan"), frac_gt_2000=float(np.mean(err > BIG_ERROR)),
               max_abs_error=float(err.max()), settle_frames=settle_frames(rm, final),
               mpix_s=(truth.size / seconds / 1e6) if seconds else float("nan"))
    if ghost is not None:
        m = ghost["mask"].astype(bool)
        reg = np.array([np.mean(np.abs(test[i][m].astype(np.float64) - truth[i][m]))
                        for i in range(n)])
        win = 50
        after = reg[ghost["leave"]:min(n, ghost["leave"] + win)]
        before = reg[max(0, ghost["stare_start"] - win):ghost["stare_start"]]
        row["ghost_excess"] = float(np.mean(after) - np.mean(before))
    return row


#: The measures of the real sequences: the metric table's truth-free single-frame metrics.
REAL_METRICS = [m for m in M.metric_table() if m["needs"] == "none" and not m["temporal"]]


def real_row(frames, rng, seconds, nframes):
    a, b = rng
    f = frames[a:b]
    row = {m["name"]: float(np.mean(getattr(M, m["name"])(f))) for m in REAL_METRICS}
    row["mpix_s"] = (nframes * f.shape[1] * f.shape[2] / seconds / 1e6) if seconds \
        else float("nan")
    return row


# ---------------------------------------------------------------------------------------------
# Tables

SIM_COLS = [(ERR["name"], ERR["term"], "{:.1f}"), (ERR0, f"{ERR['term']} f0", "{:.1f}"),
            (MATCH["name"], MATCH["term"], "{:.4f}"), ("ghost_excess", "ghost", "{:.1f}"),
            ("frac_gt_2000", ">2000", "{:.5f}"), ("max_abs_error", "max|e|", "{:.0f}"),
            ("settle_frames", "settle", "{:d}"), ("mpix_s", "Mpix/s", "{:.1f}")]
REAL_COLS = [(m["name"], m["label"].replace(" (DN)", ""), "{:.%df}" % (5 if not m["unit"] else 2))
             for m in REAL_METRICS] + [("mpix_s", "Mpix/s", "{:.1f}")]


def fmt(v, f):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f.format(v)


def text_table(title, rows, cols):
    head = f"{'method':<12}" + "".join(f"{c[1]:>11}" for c in cols)
    lines = [title, head]
    for r in rows:
        lines.append(f"{r['method']:<12}" + "".join(f"{fmt(r[c[0]], c[2]):>11}" for c in cols))
    return "\n".join(lines)


def md_table(rows, cols):
    out = ["| method | " + " | ".join(c[1] for c in cols) + " |",
           "|---" * (len(cols) + 1) + "|"]
    for r in rows:
        out.append(f"| {r['method']} | " + " | ".join(fmt(r[c[0]], c[2]) for c in cols) + " |")
    return "\n".join(out)


def summary_rows(results, methods):
    """Per method: mean final RMSE per motion over the images, ghost excess, Lynred column
    noise, worst error fraction, median throughput."""
    cols = [m for m in PROFILES if any(r["motion"] == m and r["kind"] == "sim" for r in results)]
    has_ghost = any(r["motion"] == "ghost" for r in results)
    reals = sorted({r["sequence"] for r in results if r["kind"] == "real"})
    out = []
    for meth in ["raw"] + methods:
        row = {"method": meth}
        for m in cols:
            v = [r[ERR["name"]] for r in results
                 if r["method"] == meth and r["motion"] == m and r["kind"] == "sim"]
            row[m] = float(np.mean(v)) if v else float("nan")
        if has_ghost:
            v = [r["ghost_excess"] for r in results if r["method"] == meth and r["motion"] == "ghost"]
            row["ghost"] = float(np.mean(v)) if v else float("nan")
        sims = [r for r in results if r["method"] == meth and r["kind"] == "sim"]
        row["frac"] = float(max(r["frac_gt_2000"] for r in sims)) if sims else float("nan")
        for s in reals:
            v = [r[STRIPES["name"]] for r in results
                 if r["method"] == meth and r["sequence"] == s]
            row[s] = v[0] if v else float("nan")
        sp = [r["mpix_s"] for r in results if r["method"] == meth and math.isfinite(r["mpix_s"])]
        row["mpix_s"] = float(np.median(sp)) if sp else float("nan")
        out.append(row)
    spec = [(m, f"{ERR['term']} {m}", "{:.1f}") for m in cols]
    if has_ghost:
        spec.append(("ghost", "ghost excess", "{:.1f}"))
    spec.append(("frac", "max >2000 frac", "{:.5f}"))
    spec += [(s, f"{s} col noise", "{:.2f}") for s in reals]
    spec.append(("mpix_s", "Mpix/s", "{:.1f}"))
    return out, spec


def null_rows(results, methods):
    """The null test: per method (the input first) and motion profile, the mean over the
    images of the RMSE of frame 0 and of the last 10 %, as "f0 / last"."""
    cols = [m for m in MOTIONS if any(r["motion"] == m and r["kind"] == "null" for r in results)]
    out = []
    for meth in ["raw"] + methods:
        row = {"method": "input" if meth == "raw" else meth}
        for m in cols:
            v = [r for r in results if r["method"] == meth and r["motion"] == m
                 and r["kind"] == "null"]
            row[m] = (f"{np.mean([r[ERR0] for r in v]):.1f} / "
                      f"{np.mean([r[ERR['name']] for r in v]):.1f}") if v else "-"
        out.append(row)
    return out, [(m, f"{m} f0 / last", "{}") for m in cols]


# ---------------------------------------------------------------------------------------------
# Pictures

def show_frames(truth, ghost):
    """[(label, k)]: a still frame (the end of the last long stretch of identical truth frames
    in the second half, else the middle frame) and a moving frame (the last frame whose truth
    differs from the previous one)."""
    n = truth.shape[0]
    same = np.array([False] + [np.array_equal(truth[k], truth[k - 1]) for k in range(1, n)])
    still = None
    run = 0
    for k in range(n):
        run = run + 1 if same[k] else 0
        if run >= 20 and k >= n // 2:
            still = k
    if ghost is not None:
        still = min(n - 1, ghost["leave"] + 25)
    moving = [k for k in range(1, n) if not same[k]]
    out = [("still", still) if still is not None else ("middle", n // 2)]
    out.append(("moving", moving[-1] if moving else n - 1))
    return out


def method_rows(raw, methods, row, shown, ks, view):
    """One timed row per method (row(corrected, seconds) gives its metrics); appends each
    method's view of frames ks to shown. Frees each corrected sequence before the next."""
    rows = []
    for meth in methods:
        c0 = time.perf_counter()
        corrected, _ = irnuc.correct(raw, meth)
        dt = time.perf_counter() - c0
        rows.append(dict(method=meth, **row(corrected, dt)))
        for k in ks:
            shown[k].append((meth, view(corrected[k])))
        del corrected
    return rows


# ---------------------------------------------------------------------------------------------

def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="suite-out", help="output folder (default suite-out)")
    ap.add_argument("--methods", default=None,
                    help="comma-separated methods (default: every method but two-point)")
    ap.add_argument("--quick", action="store_true", help="a reduced set, for tests")
    ap.add_argument("--data", default=os.environ.get("IRNUC_DATA", str(DEFAULT_DATA)),
                    help="the shared data folder (default ../shared/data beside the repository)")
    ap.add_argument("--no-images", action="store_true", help="skip the PNGs and the HTML page")
    ap.add_argument("--sets", default=",".join(SETS),
                    help="simulated sets: main (every motion + ghost), lf (pan, slow, jitter with "
                         "shading and bands), null (no pattern, every motion); default all")
    ap.add_argument("--size", default=None, help="simulated frame size WxH (default 320x240)")
    ap.add_argument("--frames", type=int, default=None,
                    help="simulated frames (default 600; below 600 the ghost timing scales "
                         "with it: stare at 1/3, leave at 2/3, resume at 3/4)")
    ap.add_argument("--images", default=None, help="infrared100 images (default 101,104,108)")
    ap.add_argument("--no-real", action="store_true", help="skip the Lynred videos")
    args = ap.parse_args(argv)
    sets = [x.strip() for x in args.sets.split(",") if x.strip()]
    if any(x not in SETS for x in sets):
        ap.error(f"--sets: expected some of {', '.join(SETS)}")
    size = tuple(int(v) for v in args.size.lower().split("x")) if args.size else None
    images = [x.strip() for x in args.images.split(",")] if args.images else None

    known = [m["name"] for m in irnuc.methods()]
    if args.methods:
        methods = [m.strip() for m in args.methods.split(",") if m.strip()]
        bad = [m for m in methods if m not in known]
        if bad:
            ap.error(f"unknown method(s) {', '.join(bad)}; known: {', '.join(known)}")
    else:
        methods = [m for m in known if m != "two-point"]
    data = pathlib.Path(args.data) if args.data else None
    if data is not None and not data.is_dir():
        log(f"suite: data folder {data} is absent")
    out = pathlib.Path(args.out)
    (out / "img").mkdir(parents=True, exist_ok=True)
    started = time.time()

    results = []          # one dict per (sequence, method), raw included
    tables_txt, tables_md, pictures = [], [], []

    for spec in sim_specs(args.quick, data, sets, size, args.frames, images):
        t0 = time.time()
        kw = dict(spec["kw"])
        if spec["scene"] is not None:
            kw["scene"] = irnuc.read_image(spec["scene"])
        res = irnuc.simulate(**kw)
        raw, truth = res[0], res[1]
        ghost = res[2] if len(res) > 2 else None
        frames_shown = show_frames(truth, ghost)
        shown = {k: [("raw", raw[k]), ("truth", truth[k])] for _, k in frames_shown}
        rows = [dict(method="raw", **sim_row(truth, raw, ghost, None))]
        rows += method_rows(raw, methods, lambda c, dt: sim_row(truth, c, ghost, dt), shown,
                            [k for _, k in frames_shown], lambda f: f.copy())
        n, h, w = raw.shape
        title = (f"{spec['name']}: {spec['motion']} over {spec['image']}, {n} frames {w}x{h}, "
                 f"14-bit, seed {kw['seed']}")
        for r in rows:
            results.append(dict(sequence=spec["name"], kind=spec["kind"], image=spec["image"],
                                motion=spec["motion"], frames=n, width=w, height=h, **r,
                                **{m["name"]: float("nan") for m in REAL_METRICS}))
        tables_txt.append(text_table(title, rows, SIM_COLS))
        tables_md.append(f"**{title}**\n\n" + md_table(rows, SIM_COLS))
        print(tables_txt[-1] + "\n", flush=True)
        pics = []
        if not args.no_images:
            for label, k in frames_shown:
                p = out / "img" / f"{spec['name']}_{label}_{k:05d}.png"
                strip_png(p, shown[k], f"{spec['name']}, {label} frame {k} (same stretch)")
                pics.append(p.name)
        pictures.append((title, pics))
        log(f"suite: {spec['name']} done in {time.time() - t0:.1f} s")

    for spec in ([] if args.no_real else real_specs(args.quick, data)):
        t0 = time.time()
        raw = decode(spec["path"], spec["frames"])
        n, h, w = raw.shape
        a, b = spec["range"]
        b = min(b, n)
        rng = (a, b)
        # Frames 100 and 500 (where burn-in would show); a short (quick) run: middle and last.
        ks = [100, 500] if n > 500 else [a + (b - a) // 2, b - 1]
        shown = {k: [("raw", bin2(raw[k]))] for k in ks}
        rows = [dict(method="raw", **real_row(raw, rng, None, n))]
        rows += method_rows(raw, methods, lambda c, dt: real_row(c, rng, dt, n), shown, ks, bin2)
        title = (f"{spec['name']} (Lynred, no truth): {n} frames {w}x{h}, metrics over frames "
                 f"{a}-{b - 1}")
        for r in rows:
            results.append(dict(sequence=spec["name"], kind="real", image=spec["name"],
                                motion="real", frames=n, width=w, height=h,
                                **{c: float("nan") for c, _, _ in SIM_COLS if c != "mpix_s"},
                                **r))
        tables_txt.append(text_table(title, rows, REAL_COLS))
        tables_md.append(f"**{title}**\n\n" + md_table(rows, REAL_COLS))
        print(tables_txt[-1] + "\n", flush=True)
        pics = []
        if not args.no_images:
            for k in ks:
                p = out / "img" / f"{spec['name']}_frame_{k:05d}.png"
                strip_png(p, shown[k], f"{spec['name']}, frame {k} (2x2 binned, same stretch)")
                pics.append(p.name)
        pictures.append((title, pics))
        log(f"suite: {spec['name']} done in {time.time() - t0:.1f} s")

    # CSV of every row
    fields = ["sequence", "kind", "image", "motion", "frames", "width", "height", "method",
              ] + [c for c, _, _ in SIM_COLS] + [m["name"] for m in REAL_METRICS]
    tmp = out / "suite.csv.tmp"
    with open(tmp, "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        wr.writeheader()
        for r in results:
            wr.writerow({k: ("" if isinstance(r[k], float) and not math.isfinite(r[k]) else r[k])
                         for k in fields})
    os.replace(tmp, out / "suite.csv")

    cmd = "/usr/bin/python3 bench/suite.py " + " ".join(argv if argv is not None else sys.argv[1:])
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    srows, sspec = summary_rows(results, methods)
    summary = md_table(srows, sspec)
    nrows, nspec = null_rows(results, methods)
    if len(nspec):
        summary += ("\n\nNull test (no pattern: raw = truth + 8 DN noise), RMSE in DN of frame 0 / "
                    "of the last 10 %, mean over the images; 'input' is the raw sequence:\n\n"
                    + md_table(nrows, nspec))
    md = (f"# irnuc quality suite\n\n`{cmd.strip()}`, {date}, {time.time() - started:.0f} s.\n\n"
          "RMSE: DN against the truth, mean of the last 10 % of frames, averaged over the "
          "images for each motion profile; ghost excess in DN; '>2000 frac': the largest "
          "fraction over the simulated sequences of last-10 % pixels with |error| > 2000 DN; "
          "col noise: DN, Lynred videos; Mpix/s: median. In the sequence tables 'settle' is the "
          "first frame after which the RMSE stays within 1.25x its final value (0 also when the "
          "error only grows).\n\n" + summary + "\n\n## Sequences\n\n"
          + "\n\n".join(tables_md) + "\n")
    atomic_write_text(out / "summary.md", md)
    print("Summary\n" + summary, flush=True)

    if not args.no_images:
        parts = [f"<!doctype html><meta charset='utf-8'><title>irnuc quality suite</title>"
                 "<style>body{font-family:sans-serif;margin:1em}table{border-collapse:collapse;"
                 "font-size:13px}td,th{border:1px solid #bbb;padding:2px 6px;text-align:right}"
                 "img{max-width:100%;display:block;margin:4px 0}</style>",
                 f"<h1>irnuc quality suite</h1><p><code>{html.escape(cmd.strip())}</code>, "
                 f"{date}</p><h2>Summary</h2>", html_table(srows, sspec)]
        row_by_seq = {}
        for r in results:
            row_by_seq.setdefault(r["sequence"], []).append(r)
        for (title, pics), spec_name in zip(pictures, list(dict.fromkeys(
                r["sequence"] for r in results))):
            cols = SIM_COLS if row_by_seq[spec_name][0]["kind"] != "real" else REAL_COLS
            parts.append(f"<h2>{html.escape(title)}</h2>")
            parts.append(html_table(row_by_seq[spec_name], cols))
            for p in pics:
                parts.append(f"<a href='img/{html.escape(p)}'><img src='img/{html.escape(p)}' "
                             f"alt='{html.escape(p)}'></a>")
        atomic_write_text(out / "index.html", "\n".join(parts) + "\n")
        log(f"suite: wrote {out / 'index.html'}")
    log(f"suite: {len(results)} rows, {time.time() - started:.0f} s, outputs in {out}")
    return 0


def html_table(rows, cols):
    out = ["<table><tr><th>method</th>" + "".join(f"<th>{html.escape(c[1])}</th>" for c in cols)
           + "</tr>"]
    for r in rows:
        out.append(f"<tr><th>{html.escape(r['method'])}</th>" +
                   "".join(f"<td>{fmt(r[c[0]], c[2])}</td>" for c in cols) + "</tr>")
    out.append("</table>")
    return "".join(out)


if __name__ == "__main__":
    sys.exit(main())
