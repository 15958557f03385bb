# SPDX-License-Identifier: Apache-2.0
"""The report's inputs: raw, corrected and truth sequences (arrays or paths, read lazily), the
per-frame stats (a dict or the CSV of ``irnuc correct --stats``) and the run metadata (JSON)."""

import csv
import json
import os
import sys

import numpy as np



def read_stats(stats):
    """The per-frame stats as a dict of 1-D arrays: a dict (irnuc.correct()) or a CSV path."""
    if isinstance(stats, dict):
        out = {k: np.asarray(v) for k, v in stats.items()}
    else:
        path = os.fspath(stats)
        try:
            with open(path, newline="", encoding="utf-8") as f:
                rows = list(csv.reader(f))
        except (UnicodeDecodeError, csv.Error) as e:  # binary bytes, NUL, a field past csv's limit
            raise ValueError(f"{path}: not a stats CSV of `irnuc correct --stats` ({e})") from None
        if not rows or rows[0][:1] != ["frame"]:
            raise ValueError(f"{path}: not a stats CSV of `irnuc correct --stats` "
                             "(the header must start with 'frame')")
        header = rows[0]
        lines = [i + 1 for i, r in enumerate(rows) if r and i > 0]
        body = [r for r in rows[1:] if r]
        out = {}
        for j, name in enumerate(header):
            try:
                col = [float(r[j]) for r in body]
            except (IndexError, ValueError) as e:
                raise ValueError(f"{path}: bad value in column {name}: {e}") from None
            if name == "frame":
                _check_frame_numbers(col, lambda k: f"{path}: line {lines[k]}")
            out[name] = np.asarray(col, dtype=np.int64 if name == "frame" else np.float64)
    if "frame" not in out:
        raise ValueError("stats have no 'frame' column")
    if isinstance(stats, dict):
        _check_frame_numbers([float(v) for v in np.ravel(out["frame"])],
                             lambda k: f"stats row {k}")
    return out


# The largest frame number a stats table may hold: beyond any real recording (2^40 frames are
# 35 years at 1000 fps), so 1e18 is a corrupt file, not a long run.
MAX_FRAME = 2 ** 40


def _check_frame_numbers(col, where):
    """Frame numbers must be whole, 0 <= f <= MAX_FRAME and strictly increasing (as `irnuc
    correct --stats` writes them): ValueError naming where(k) of the first bad row k."""
    prev = None
    for k, f in enumerate(col):
        if not (f == f and 0 <= f <= MAX_FRAME and f == int(f)):
            raise ValueError(f"{where(k)}: frame number {f:g} is not a whole number in "
                             f"0..{MAX_FRAME}")
        if prev is not None and f <= prev:
            raise ValueError(f"{where(k)}: frame number {int(f)} "
                             f"{'repeats' if f == prev else 'goes back from'} "
                             f"{'the previous row' if f == prev else int(prev)}: the frame "
                             "column must increase")
        prev = f


def diagnostic_specs(columns, method=None):
    """The declaration (irnuc.methods()' "diagnostics" entry: name, unit, meaning, figure,
    figure_title, probe, probe_only) of each stats column but "frame", in the order the tables
    declare them (columns no method declares last): from `method`'s table when it is known,
    else from the first method declaring that column; a column no method declares gets a bare
    one (its name as meaning, no unit)."""
    from ._irnuc import methods

    tables = [m["diagnostics"] for m in methods() if m["name"] == method]
    tables += [m["diagnostics"] for m in methods() if m["name"] != method]
    known = {}
    for t in tables:
        for d in t:
            known.setdefault(d["name"], d)
    rank = {name: k for k, name in enumerate(known)}
    out = []
    for c in sorted(columns, key=lambda c: rank.get(c, len(rank))):
        if c == "frame":
            continue
        out.append(known.get(c, {"name": c, "unit": "", "meaning": c, "figure": None,
                                 "figure_title": None, "probe": None, "probe_only": False,
                                 "note": None}))
    return out


def diagnostic_figures(stats, method=None):
    """The report's diagnostic figures for stats `stats` (a dict of columns): a list of
    (file stem, title, [declarations of its panels]) in the order of their first column; the
    probe-only columns are drawn in the panel of the diagnostic naming them as its probe, and
    columns without a finite value are left out."""
    specs = diagnostic_specs(list(stats), method)
    drawn_as_probe = {d["probe"] for d in specs if d.get("probe")}
    groups = {}
    for d in specs:
        if d["name"] in drawn_as_probe and d.get("probe_only"):
            continue
        v = np.asarray(stats[d["name"]], dtype=np.float64)
        if not np.isfinite(v).any():
            continue
        stem = d.get("figure") or d["name"]
        title = d.get("figure_title") or d["meaning"]
        groups.setdefault(stem, (stem, title, []))[2].append(d)
    return list(groups.values())


def read_meta(meta):
    """The run metadata: None, a dict, or the path of ``irnuc correct --meta`` JSON."""
    if meta is None or isinstance(meta, dict):
        return meta
    path = os.fspath(meta)
    with open(path) as f:
        try:
            j = json.load(f)
        except (json.JSONDecodeError, UnicodeDecodeError) as e:
            raise ValueError(f"{path}: not valid JSON: {e}") from None
    if not isinstance(j, dict):
        raise ValueError(f"{path}: run metadata must be a JSON object, got {type(j).__name__}")
    return j


def check_run_meta(meta, where):
    """ValueError naming `where` when the keys the report reads from ``irnuc correct --meta``
    have the wrong types (a missing key is fine: the page leaves it out)."""
    if meta is None:
        return meta
    if not isinstance(meta, dict):
        raise ValueError(f"{where}: run metadata must be a JSON object, got {type(meta).__name__}")
    def bad(key, want):
        raise ValueError(f"{where}: run metadata key {key!r} must be {want}, got "
                         f"{json.dumps(meta[key])[:60]}")
    for k in ("method", "citation"):
        if k in meta and not isinstance(meta[k], str):
            bad(k, "a string")
    for k in ("seconds", "correct_seconds", "mpix_per_s"):
        if k in meta and (isinstance(meta[k], bool) or not isinstance(meta[k], (int, float))):
            bad(k, "a number")
    if "probe" in meta and not (isinstance(meta["probe"], list) and len(meta["probe"]) == 2
                                and all(isinstance(v, int) and not isinstance(v, bool)
                                        for v in meta["probe"])):
        bad("probe", "[x, y] (two integers)")
    if "params" in meta and not isinstance(meta["params"], (dict, type(None))):
        bad("params", "an object")
    if "param_table" in meta:
        t = meta["param_table"]
        if not isinstance(t, (dict, type(None))) or not all(
                isinstance(v, dict) for v in (t or {}).values()):
            bad("param_table", "an object of objects")
    return meta


def parse_frame_range(frames):
    """(first, last) for a frame range: None (everything: (0, None)), "A:B", "A:", ":B", a
    (first, last) pair or a slice with step 1. 0-based, last excluded (None: to the end), as
    ``--frames A:B`` on the command line."""
    if frames is None:
        return 0, None
    if isinstance(frames, slice):
        if frames.step not in (None, 1):
            raise ValueError(f"frames: a slice with step {frames.step} is not a frame range")
        first, last = frames.start or 0, frames.stop
    elif isinstance(frames, str):
        a, colon, b = frames.partition(":")
        if not colon or not (a.strip() or "0").isdigit() or not (b.strip() or "0").isdigit():
            raise ValueError(f"frame range {frames!r} is not A:B (0-based, B excluded, as in "
                             "Python: 100:400, 100:, :400)")
        first, last = int(a or 0), (int(b) if b.strip() else None)
    else:
        try:
            first, last = frames
        except (TypeError, ValueError):
            raise ValueError(f"frames: expected 'A:B' or (A, B), got {frames!r}") from None
        first = 0 if first is None else first
    if int(first) < 0 or (last is not None and int(last) <= int(first)):
        raise ValueError(f"frame range {frames!r} is empty or negative: need 0 <= A < B")
    return int(first), (None if last is None else int(last))


def stats_in_range(st, first, last, n):
    """The rows of stats `st` for input frames first..first+n-1: those numbered so (stats of the
    whole run, or of ``irnuc correct --frames``), else exactly n rows taken as they are."""
    f = np.asarray(st["frame"])
    keep = (f >= first) & (f < first + n)
    if keep.sum() == n:
        return {k: np.asarray(v)[keep] for k, v in st.items()}
    if len(f) == n:
        return dict(st, frame=np.arange(first, first + n, dtype=np.int64))
    raise ValueError(f"the stats have {len(f)} rows and do not cover frames {first}.."
                     f"{first + n - 1} (last = {last})")


def _is_path(obj):
    return isinstance(obj, (str, bytes, os.PathLike))


class Sequence:
    """A raw, corrected or truth sequence given as an array or a path, read lazily: npy files
    are memory-mapped, other formats streamed frame by frame with irnuc.open."""

    def __init__(self, obj, what):
        self.what = what
        self.path = os.fsdecode(obj) if _is_path(obj) else None
        self.array = None
        if self.path is None:
            a = np.asarray(obj)
            if a.ndim == 2:
                a = a[None]
            if a.ndim != 3:
                raise ValueError(f"{what} must be an (n, h, w) array, got shape {a.shape}")
            self.array = a
        elif self.path.lower().endswith(".npy"):
            try:
                a = np.load(self.path, mmap_mode="r")
            except ValueError:  # e.g. a big-endian header numpy cannot map here: stream it
                a = None
            if a is not None and a.dtype.byteorder == (">" if sys.byteorder == "little" else "<"):
                a = None  # foreign byte order: streaming converts per frame, a map would copy all
            if a is not None and a.ndim in (2, 3):
                self.array = a[None] if a.ndim == 2 else a
        if self.array is None and self.path is not None:
            from . import _irnuc

            with _irnuc.open(self.path) as r:
                n = r.frames
                self._shape = (n, r.height, r.width)
            if n is None:
                raise ValueError(f"{self.path}: the report needs a file, not a stream")

    def restrict(self, first, last):
        """This sequence cut to frames [first, last) (last None: to the end). Arrays and npy
        files are sliced without copying; other files are read into memory, the range only."""
        n = len(self)
        end = n if last is None else min(last, n)
        if first >= n:
            raise ValueError(f"{self.path or self.what}: frames {first}:{'' if last is None else last}"
                             f" select no frame of its {n}")
        if first == 0 and end == n:
            return self
        out = Sequence.__new__(Sequence)
        out.what, out.path = self.what, self.path
        if self.array is not None:
            out.array = self.array[first:end]
        else:
            from . import _irnuc

            out.array = _irnuc.read(self.path, start=first, count=end - first)
        return out

    @property
    def source(self):
        """What irnuc.metrics.evaluate reads: the (mapped) array or the path."""
        return self.array if self.array is not None else self.path

    @property
    def frame_shape(self):
        """(height, width) of a frame."""
        return self.array.shape[1:] if self.array is not None else self._shape[1:]

    def __len__(self):
        return len(self.array) if self.array is not None else self._shape[0]

    def frames_at(self, indices):
        """{index: float64 2-D frame} for the 0-based indices (one pass over a stream)."""
        want = sorted(set(indices))
        if self.array is not None:
            return {i: np.asarray(self.array[i], dtype=np.float64) for i in want}
        from . import _irnuc

        out = {}
        with _irnuc.open(self.path) as r:
            for i, f in enumerate(r):
                if i in want:
                    out[i] = f.astype(np.float64)
                if i >= want[-1]:
                    break
        return out

    def iter_frames(self, i0, i1):
        """The float64 frames i0..i1-1 one at a time (a stream is read once, from its start)."""
        if self.array is not None:
            for i in range(i0, i1):
                yield np.asarray(self.array[i], dtype=np.float64)
            return
        from . import _irnuc

        with _irnuc.open(self.path) as r:
            for i, f in enumerate(r):
                if i >= i1:
                    break
                if i >= i0:
                    yield f.astype(np.float64)


def diagnostic_notes(stats, method=None):
    """The end-of-run notes of the declared rules (a diagnostic's "note", as `irnuc correct`
    prints them) that the stats `stats` fire, e.g. kalman-mr's "no usable shift in 93 % of
    frames: ..."; frames are counted by their number in the "frame" column."""
    out = []
    frame = np.asarray(stats["frame"])
    for d in diagnostic_specs(list(stats), method):
        rule = d.get("note")
        if not rule:
            continue
        v = np.asarray(stats[d["name"]], dtype=np.float64)[frame >= rule["first_frame"]]
        if v.size == 0:
            continue
        with np.errstate(invalid="ignore"):  # NaN is not below (DiagnosticNotes does so too)
            share = float(np.mean(v < rule["below"]))
        if share >= rule["share"]:
            pct = f"{int(np.floor(share * 100 + 1e-9))} %"
            out.append(rule["text"].replace("{share}", pct))
    return out
