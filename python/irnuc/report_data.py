"""The report's inputs: raw, corrected and truth sequences (arrays or paths, read lazily), the
per-frame stats (a dict or the CSV of ``irnuc correct --stats``) and the run metadata (JSON)."""

import csv
import json
import os
import sys

import numpy as np

STATS_COLUMNS = ("frame", "mean_p_gain", "mean_p_bias", "mean_k_gain", "mean_k_bias")
PROBE_COLUMNS = ("probe_p_gain", "probe_p_bias", "probe_k_gain", "probe_k_bias")


def read_stats(stats):
    """The per-frame stats as a dict of 1-D arrays: a dict (irnuc.correct()) or a CSV path."""
    if isinstance(stats, dict):
        out = {k: np.asarray(v) for k, v in stats.items()}
    else:
        path = os.fspath(stats)
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        if not rows or rows[0][:1] != ["frame"]:
            raise ValueError(f"{path}: not a stats CSV of `irnuc correct --stats` "
                             "(the header must start with 'frame')")
        header = rows[0]
        body = [r for r in rows[1:] if r]
        out = {}
        for j, name in enumerate(header):
            try:
                col = [float(r[j]) for r in body]
            except (IndexError, ValueError) as e:
                raise ValueError(f"{path}: bad value in column {name}: {e}") from None
            out[name] = np.asarray(col, dtype=np.int64 if name == "frame" else np.float64)
    if "frame" not in out:
        raise ValueError("stats have no 'frame' column")
    for name in STATS_COLUMNS:
        out.setdefault(name, np.full(len(out["frame"]), np.nan))
    return out


def read_meta(meta):
    """The run metadata: None, a dict, or the path of ``irnuc correct --meta`` JSON."""
    if meta is None or isinstance(meta, dict):
        return meta
    with open(os.fspath(meta)) as f:
        try:
            return json.load(f)
        except json.JSONDecodeError as e:
            raise ValueError(f"{os.fspath(meta)}: not valid JSON: {e}") from None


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
