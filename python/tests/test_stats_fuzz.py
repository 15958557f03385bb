# SPDX-License-Identifier: Apache-2.0
"""Fuzzing the report's stats CSV reader (irnuc.report_data.read_stats, the reader of `irnuc
report --stats`): a few thousand mutations of a real `irnuc correct --stats` file (bytes flipped,
inserted and cut, lines repeated, dropped and truncated, hostile numbers and frame numbers, random
bytes) each give a ValueError naming the file, or stats the report can use: equal-length float
columns and a whole, increasing frame column. Never another exception (issue 27)."""
import random
import subprocess

import numpy as np
import pytest

from irnuc.report_data import MAX_FRAME, read_stats

HOSTILE = [b"nan", b"NaN", b"inf", b"-inf", b"1e18", b"-1", b"1e400", b"-0", b"0x10", b"1_000",
           b"", b"\x00", b"\xff\xfe", b'"', b'"a,b"', b"\r", b"\n", b",", b",,,,", b"frame",
           b"9" * 400, b"\xe2\x82\xac", b"1e-400", b"4.5", b" 7", b"+3"]


@pytest.fixture(scope="module")
def seed_csv(tmp_path_factory, cli):
    d = tmp_path_factory.mktemp("stats")
    src = d / "in.npy"
    rng = np.random.default_rng(3)
    np.save(src, (rng.normal(5000, 40, (12, 24, 32))).astype(np.uint16))
    stats = d / "stats.csv"
    r = subprocess.run([cli, "correct", str(src), "-o", str(d / "out.npy"), "--stats", str(stats),
                        "-q"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return stats.read_bytes()


def _mutate(data, rng):
    lines = data.split(b"\n")
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(9)
        if op == 0 and data:  # flip a byte
            i = rng.randrange(len(data))
            data = data[:i] + bytes([rng.randrange(256)]) + data[i + 1:]
        elif op == 1:  # insert a hostile token
            i = rng.randrange(len(data) + 1)
            data = data[:i] + rng.choice(HOSTILE) + data[i:]
        elif op == 2 and data:  # cut the file
            data = data[:rng.randrange(len(data))]
        elif op == 3 and len(lines) > 2:  # repeat a line (a duplicated frame number)
            k = rng.randrange(1, len(lines))
            lines.insert(k, lines[k])
            data = b"\n".join(lines)
        elif op == 4 and len(lines) > 2:  # drop a line or the header
            del lines[rng.randrange(len(lines))]
            data = b"\n".join(lines)
        elif op == 5 and len(lines) > 2:  # replace one field by a hostile value
            k = rng.randrange(len(lines))
            fields = lines[k].split(b",")
            fields[rng.randrange(len(fields))] = rng.choice(HOSTILE)
            lines[k] = b",".join(fields)
            data = b"\n".join(lines)
        elif op == 6 and len(lines) > 2:  # swap two lines (frames going back)
            a, b = rng.randrange(1, len(lines)), rng.randrange(1, len(lines))
            lines[a], lines[b] = lines[b], lines[a]
            data = b"\n".join(lines)
        elif op == 7:  # drop a column from one line
            k = rng.randrange(len(lines))
            lines[k] = b",".join(lines[k].split(b",")[:-1])
            data = b"\n".join(lines)
        else:  # random bytes
            data = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 200)))
        lines = data.split(b"\n")
    return data


def _check(path):
    try:
        st = read_stats(path)
    except ValueError as e:  # the one error a caller expects, naming the file
        assert str(path) in str(e), f"{e!r} does not name the file"
        return False
    n = {len(v) for v in st.values()}
    assert len(n) == 1, f"columns of different lengths: {n}"
    f = st["frame"]
    assert f.dtype == np.int64
    assert np.all(f >= 0) and np.all(f <= MAX_FRAME)
    assert np.all(np.diff(f) > 0), "frame numbers not increasing"
    for k, v in st.items():
        assert v.dtype in (np.int64, np.float64), k
    return True


def test_mutated_stats_give_a_clear_error_or_usable_stats(seed_csv, tmp_path):
    assert _check_bytes(seed_csv, tmp_path / "seed.csv")
    rng = random.Random(27)
    kept = refused = 0
    for i in range(3000):
        ok = _check_bytes(_mutate(seed_csv, rng), tmp_path / f"m{i % 7}.csv")
        kept += ok
        refused += not ok
    # Both outcomes occur: the mutations reach past the header check.
    assert kept > 100 and refused > 100, (kept, refused)


def _check_bytes(data, path):
    path.write_bytes(data)
    return _check(path)


@pytest.mark.parametrize("data", [
    b"",                                  # empty file
    b"frame\n",                           # header only
    b"frame,a\n0,1\n1\n",                 # a truncated line
    b"frame,a\n0,1\n0,2\n",               # a repeated frame
    b"frame,a\n-1,1\n",                   # a negative frame
    b"frame,a\n1e18,1\n",                 # a frame beyond any recording
    b"frame,a\nnan,1\n",                  # NaN frame
    b"frame,a\n0,\x00\n",                 # NUL byte
    b"\xff\xfe\x00f\x00r\x00",            # UTF-16 / not text
    b"frame,a\n0," + b"9" * 200000 + b"\n",  # a field beyond csv's limit
])
def test_hostile_stats_files(tmp_path, data):
    _check_bytes(data, tmp_path / "s.csv")
