# SPDX-License-Identifier: Apache-2.0
"""Correction at archive and giant-frame scale on Dask: many sequences, or one tiled sequence.

    import irnuc.dask
    if __name__ == "__main__":  # the workers re-run a script: see correct_files
        rows = irnuc.dask.correct_files(paths, "out/", method="kalman", threads=1)
        y = irnuc.dask.correct_array(x, method="kalman")   # x: dask array (frames, h, w)

correct_files runs one task per sequence on a dask.distributed client (a LocalCluster of worker
processes when none is given). Each task runs the C++ file-to-file job of ``irnuc correct``
(irnuc._irnuc._correct_file: the CLI's job, resolver and streaming pipeline, GIL released),
so its output equals ``irnuc correct`` bit for bit. The output is written under a temporary name
and renamed into place, then a sidecar NAME.EXT.json records the method, the flags, the effective
parameters and a fingerprint of the input; a rerun skips every sequence whose sidecar matches.
A worker lost mid-run loses nothing: the scheduler reruns its task elsewhere, and the rename makes
the output appear once, complete.

correct_array splits the frame into spatial tiles with a halo of the method's reach (the
registry's MethodInfo::halo, see irnuc.methods()[i]["spatially_local"]) and corrects the whole
time axis of each tile in one task; the derived ("auto") parameters are computed once on the
whole first frame and given to every tile, so the result equals the whole-frame correction.
Methods with a whole-frame stage are refused. See docs/dask.md.

The real dask is imported with absolute imports (this module's name does not shadow it).
"""

import contextlib
import csv
import fcntl
import hashlib
import json
import os
import re
import signal
import socket
import stat
import threading
import time
import uuid

import numpy as np

from . import _irnuc
from .files import flags_from_params, keywords_from_flags

__all__ = ["correct_files", "correct_array", "COLUMNS", "flags_from_params"]

#: The metrics of batch.csv: the truth-free single-frame ones of the metric table.
TAIL_METRICS = tuple(m["name"] for m in _irnuc.metric_table()
                     if m["needs"] == "none" and not m["temporal"])

#: Columns of the table correct_files returns and writes as CSV. The TAIL_METRICS columns are
#: the means over the last 10 % of the corrected frames (at least one), measured on the
#: corrected float values also when the output is an integer or AGC-stretched video.
COLUMNS = ("path", "output", "status", "frames", "width", "height", "seconds",
           "mpix_per_s") + TAIL_METRICS

_TMP_PREFIX = ".irnuc-tmp-"
# Every temporary of a run lives in its run folder out_dir/_TMP_PREFIX + "HOST.PID.RANDOM"
# (RANDOM: 128 bits; host and pid only tell a person whose it is), holding _MARKER. The client
# and every worker running one of its tasks hold a shared flock on the marker; a run removes
# its own folder, and another's only when it can lock the marker exclusively (no live process
# of that run, on any host or PID namespace, holds it) and it reads as ours. A name or a PID
# alone proves nothing: nothing else is ever removed.
_RUN_NAME = re.compile(r"^\.irnuc-tmp-[^/]*\.[0-9a-f]{32}$")
_MARKER = ".irnuc-run"
_RAW_EXT = {".raw": None, ".bin": None, ".dat": None, ".u8": "u8", ".u16": "u16", ".f32": "f32"}
_SIDECAR_VERSION = 1
#: correct's flags that take no value (``--allow-gaps``, or ``--allow-gaps=0/1``).
_SWITCHES = ("--allow-gaps", "--start-at-range")


def _pairs(flags):
    """{flag: [values]} of a flat `--name value` list (every correct flag takes a value, but
    the switches, given alone or as --switch=0/1)."""
    flags = [str(f) for f in flags]
    d = {}
    i = 0
    while i < len(flags):
        name, eq, value = flags[i].partition("=")
        if name in _SWITCHES:
            d.setdefault(name, []).append(value if eq else "1")
            i += 1
            continue
        if not name.startswith("--") or eq or i + 1 >= len(flags):
            raise ValueError(f"correct's flags must be --NAME VALUE pairs, got {flags!r}")
        if name in ("--output", "--stats", "--meta"):
            raise ValueError(f"{name} names one file: correct_files writes into out_dir")
        d.setdefault(name, []).append(flags[i + 1])
        i += 2
    return d


def _tokens(name, value):
    """The command-line words of one flag of _pairs."""
    return [f"{name}={value}"] if name in _SWITCHES else [name, value]


def _on(pairs, switch):
    return pairs.get(switch, ["0"])[-1] not in ("0", "false")


def _fingerprint(path):
    """Size, mtime and a SHA-256 of the first and last MiB (and the size) of a file or folder."""
    st = os.stat(path)
    h = hashlib.sha256()
    if os.path.isdir(path):
        names = sorted(os.listdir(path))
        h.update("\n".join(names).encode())
        size = 0
        for n in names:
            s = os.stat(os.path.join(path, n))
            size += s.st_size
            h.update(f"{n}:{s.st_size}:{s.st_mtime_ns}".encode())
    else:
        size = st.st_size
        with open(path, "rb") as f:
            h.update(f.read(1 << 20))
            if size > 2 << 20:
                f.seek(-(1 << 20), os.SEEK_END)
                h.update(f.read())
        h.update(str(size).encode())
    return {"size": size, "mtime_ns": st.st_mtime_ns, "sha256_head_tail": h.hexdigest()}


def _read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def _marker_text(name):
    return f"irnuc batch run\n{name}\n"


def _start_run(out_dir):
    """Creates this run's folder in out_dir; returns its path and the marker's descriptor,
    flock'ed shared until the run ends."""
    name = f"{_TMP_PREFIX}{socket.gethostname()}.{os.getpid()}.{uuid.uuid4().hex}"
    path = os.path.join(out_dir, name)
    os.mkdir(path)
    fd = os.open(os.path.join(path, _MARKER), os.O_RDWR | os.O_CREAT | os.O_EXCL, 0o644)
    # Locked before it says anything: a sweep that reads the text finds the lock held.
    fcntl.flock(fd, fcntl.LOCK_SH)
    os.write(fd, _marker_text(name).encode())
    return path, fd


def _hold_run(run):
    """A worker's shared lock on its run's marker for one task, or None when the run's folder
    is gone (its client died and a later run removed it)."""
    try:
        fd = os.open(os.path.join(run, _MARKER), os.O_RDWR | os.O_NOFOLLOW | os.O_NONBLOCK)
    except OSError:
        return None
    fcntl.flock(fd, fcntl.LOCK_SH)
    if os.fstat(fd).st_nlink == 0:  # a sweep removed it while we waited for the lock
        os.close(fd)
        return None
    return fd


def _remove_run_folder(path):
    """Empties and removes a run folder (flat: only files of ours), the marker last."""
    with contextlib.suppress(OSError):
        for n in os.listdir(path):
            if n != _MARKER:
                with contextlib.suppress(OSError):
                    os.unlink(os.path.join(path, n))
        os.unlink(os.path.join(path, _MARKER))
        os.rmdir(path)


def _remove_stale_runs(out_dir):
    """Removes the run folders in out_dir that provably no live run holds: the marker locks
    exclusively and reads as ours. Never raises."""
    try:
        names = os.listdir(out_dir)
    except OSError:
        return
    for n in names:
        if not _RUN_NAME.match(n):
            continue
        path = os.path.join(out_dir, n)
        try:
            fd = os.open(os.path.join(path, _MARKER),
                         os.O_RDWR | os.O_NOFOLLOW | os.O_NONBLOCK)
        except OSError:
            continue
        try:
            st = os.fstat(fd)
            if not stat.S_ISREG(st.st_mode) or st.st_size > 4096 or os.path.islink(path):
                continue
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                continue  # a live run's
            if os.pread(fd, 4096, 0) == _marker_text(n).encode():
                _remove_run_folder(path)
        finally:
            os.close(fd)


def _write_atomic(path, text, run):
    tmp = os.path.join(run, f"{uuid.uuid4().hex}-{os.path.basename(path)}")
    try:
        with open(tmp, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def _stores_floats(path, flags):
    """Whether `irnuc correct` writes the corrected values themselves to `path` with `flags`:
    float32 samples, no display stretch (video and PNG/PGM frames are integers, and 8-bit video
    is AGC-stretched by default)."""
    display = flags.get("--display", [None])[-1]
    if display not in (None, "none"):
        return False
    dtype = flags.get("--out-dtype", [None])[-1]
    if dtype is not None:
        return dtype == "f32"
    ext = os.path.splitext(path)[1].lower()
    if ext in _RAW_EXT:
        return (_RAW_EXT[ext] or "f32") == "f32"
    return ext in (".npy", ".tif", ".tiff")


def _tail_metrics(src, path, frames, width, height, flags, out_dir, tag):
    """Means of the TAIL_METRICS over the last 10 % of the corrected frames.

    They are measured on the corrected values: from the output when it stores them, else
    (integer or display-stretched output such as an AGC mp4) from a second float32 run of the
    same correction that writes only those frames."""
    from . import metrics

    k = max(1, frames // 10)
    pairs = _pairs(flags)
    if _stores_floats(path, pairs):
        ext = os.path.splitext(path)[1].lower()
        hints = {}
        if ext in _RAW_EXT:  # headerless: the shape and sample type the job wrote
            hints = {"width": width, "height": height, "dtype": "f32"}
        tail = _irnuc.read(path, start=frames - k, count=k, **hints)
    else:
        keep = []
        first = None
        for name, values in pairs.items():
            if name in ("--out-dtype", "--display", "--codec", "--state-out"):
                continue
            if name == "--frames":
                first = values[-1].partition(":")[0].strip() or "0"
                continue
            for v in values:
                keep += _tokens(name, v)
        start = int(first or 0) + frames - k
        if _on(pairs, "--start-at-range"):
            # The filter starts at the range's first frame: run the whole range again.
            keep += ["--frames", pairs["--frames"][-1]]
        else:  # the filter learns from frame 0 on, only the tail is written
            keep += ["--frames", f"{start}:{start + k}"]
        tmp = os.path.join(out_dir, tag + "tail.npy")
        try:
            _irnuc._correct_file(src, tmp, **keywords_from_flags(keep + ["--out-dtype", "f32"]))
            tail = np.array(np.load(tmp, mmap_mode="r")[-k:])
        finally:
            if os.path.exists(tmp):
                os.remove(tmp)
    return {name: float(np.mean(getattr(metrics, name)(tail))) for name in TAIL_METRICS}


def _row(job, side, status, warnings=()):
    r = {"path": job["input"], "output": job["output"], "status": status}
    for c in COLUMNS[3:]:
        r[c] = side.get(c, side.get("metrics", {}).get(c)) if side else None
    r["warnings"] = list(warnings)
    return r


def _matches(side, job, fp):
    return (side is not None and side.get("sidecar_version") == _SIDECAR_VERSION
            and side.get("irnuc_version") == _irnuc.__version__
            and side.get("request") == job["request"]
            and side.get("input", {}).get("fingerprint") == fp
            and os.path.exists(job["output"])
            and os.path.getsize(job["output"]) == side.get("output_size"))


def _timeout_marker(job):
    return os.path.join(job["run"], job["id"] + ".timeout")


def _start_watchdog(job):
    """With a task timeout: a timer that, when it expires, records the timeout beside the output
    and kills this worker process (the one way to stop a job stuck in C++ or in storage); the
    nanny restarts the worker and the scheduler reruns the task, which then reports the timeout
    instead of running again. Returns the timer (None without a timeout)."""
    limit = job.get("timeout")
    if not limit:
        return None

    def expire():
        with open(_timeout_marker(job), "w") as f:
            f.write(f"{limit}\n")
        os.kill(os.getpid(), signal.SIGKILL)

    t = threading.Timer(limit, expire)
    t.daemon = True
    t.start()
    return t


def _named(e, tmp, dst):
    """The message of `e` with the temporary's name replaced by the output's it stands for."""
    return str(e).replace(tmp, dst)


def _renamed_os_error(e, tmp, dst):
    """OSError `e` naming the output instead of its temporary (errno kept)."""
    if e.errno is None or not e.strerror:
        return OSError(_named(e, tmp, dst))
    name = e.filename.replace(tmp, dst) if isinstance(e.filename, str) else e.filename
    return OSError(e.errno, e.strerror, name) if name else OSError(e.errno, e.strerror)


def _correct_one(job, hook=None):
    """One sequence, on a worker: skip when done, else correct to a temporary name and rename.

    Deterministic failures (bad data, bad parameters) come back as a "failed: ..." row instead
    of an exception, so Dask does not retry them; OSError (storage) propagates and is retried.
    Messages name the output, not the temporary written in its place.
    """
    src, dst = job["input"], job["output"]
    if job.get("timeout") and os.path.exists(_timeout_marker(job)):
        return _row(job, None, f"failed: timed out after {job['timeout']:g} s (--task-timeout): "
                    "its worker was killed")
    sidecar = dst + ".json"
    try:
        fp = _fingerprint(src)
    except FileNotFoundError as e:
        return _row(job, None, f"failed: {e}")
    side = _read_json(sidecar)
    if _matches(side, job, fp):
        return _row(job, side, "skipped")
    name = os.path.basename(dst)
    run = job["run"]
    tag = f"{uuid.uuid4().hex}-"
    tmp = os.path.join(run, tag + name)  # same extension: the same output format
    meta = os.path.join(run, tag + name + ".meta.json")
    hold = _hold_run(run)
    if hold is None:
        return _row(job, None, f"failed: {dst}: the run's temporary folder {run} is gone (its "
                    "client ended)")
    t0 = time.perf_counter()
    watchdog = _start_watchdog(job)
    try:
        try:
            kw = keywords_from_flags(job["flags"] + ["--meta", meta])
            s = _irnuc._correct_file(src, tmp, **kw)
            m = _tail_metrics(src, tmp, s["frames"], s["width"], s["height"], job["flags"],
                              run, tag)
        except _irnuc.IoError as e:
            raise _irnuc.IoError(_named(e, tmp, dst)) from None
        except OSError as e:
            raise _renamed_os_error(e, tmp, dst) from None
        except (_irnuc.DataError, ValueError) as e:
            return _row(job, None, f"failed: {_named(e, tmp, dst)}")
        if hook is not None:
            hook(tmp)
        run_meta = _read_json(meta) or {}
        # The old sidecar goes first: an output never sits next to a sidecar describing
        # another run, whatever moment the worker is lost at.
        if os.path.exists(sidecar):
            os.remove(sidecar)
        os.replace(tmp, dst)
        seconds = time.perf_counter() - t0
        side = {
            "sidecar_version": _SIDECAR_VERSION,
            "irnuc_version": _irnuc.__version__,
            "request": job["request"],
            "method": run_meta.get("method"),
            "params": run_meta.get("params", {}),
            "input": {"path": src, "fingerprint": fp, **run_meta.get("input", {})},
            "output_size": os.path.getsize(dst),
            "frames": s["frames"], "width": s["width"], "height": s["height"],
            "seconds": seconds, "correct_seconds": s["correct_seconds"],
            "mpix_per_s": s["mpix_per_s"],
            "metrics": m,
            "metrics_note": "means over the last 10 % of the corrected frames (float32 values, "
                            "not the output's integer or display-stretched samples)",
        }
        try:
            _write_atomic(sidecar, json.dumps(side, indent=2) + "\n", job["run"])
        except OSError as e:  # the output is in place: without its sidecar a rerun redoes it
            raise OSError(e.errno, e.strerror, sidecar) from None
        return _row(job, side, "done", s.get("warnings", []))
    finally:
        if watchdog is not None:
            watchdog.cancel()
        for p in (tmp, meta):
            if os.path.exists(p):
                os.remove(p)
        os.close(hold)


def _output_path(src, out_dir, fmt):
    base = os.path.basename(os.path.normpath(src))
    stem = base if os.path.isdir(src) else os.path.splitext(base)[0]
    return os.path.join(out_dir, stem + fmt)


def _jobs(paths, out_dir, fmt, flags):
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    paths = [os.path.abspath(os.fspath(p)) for p in paths]
    if not paths:
        raise ValueError("correct_files: no input sequences")
    if not fmt.startswith(".") or fmt.endswith("/"):
        raise ValueError(f"format must be a file extension such as .npy or .tif, got {fmt!r}")
    pairs = _pairs(flags)
    method = pairs.get("--method", [_irnuc.methods()[0]["name"]])[-1]
    request = {"method": method,
               "flags": {k: v for k, v in sorted(pairs.items()) if k != "--method"},
               "format": fmt}
    seen, jobs = {}, []
    for p in paths:
        if p in seen:
            raise ValueError(f"{p} is listed twice")
        out = _output_path(p, out_dir, fmt)
        # The same file through a symlinked or aliased folder counts too (device and inode).
        if out == p or (os.path.exists(out) and os.path.samefile(out, p)):
            raise ValueError(f"{p} would be overwritten by its own output {out}: choose another "
                             "out_dir or format")
        if out in seen.values():
            other = next(k for k, v in seen.items() if v == out)
            raise ValueError(f"{p} and {other} would both be written to {out}: rename one")
        seen[p] = out
        jobs.append({"input": p, "output": out, "flags": [str(f) for f in flags],
                     "request": request})
    return jobs


def _write_csv(rows, path):
    # Beside the table (which may be outside out_dir) under an unguessable name, removed below.
    tmp = os.path.join(os.path.dirname(path) or ".",
                       f".{os.path.basename(path)}.irnuc-tmp-py.{uuid.uuid4().hex}")
    try:
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=COLUMNS)
            w.writeheader()
            for r in rows:
                w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in COLUMNS})
        os.replace(tmp, path)
    except OSError as e:  # name the table, not its temporary
        raise OSError(e.errno, e.strerror, path) from None
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def _failure(e):
    """The "failed: ..." status of a task that ended in an exception on the cluster."""
    from distributed.scheduler import KilledWorker

    if isinstance(e, KilledWorker):
        return ("failed: every worker that ran it died (killed, or crashed: see the worker "
                "logs)")
    return f"failed: {type(e).__name__}: {e}" if not str(e) else f"failed: {e}"


def _gather(client, futures, jobs, startup):
    """The row of every task: its result, or a "failed: ..." row when it raised or its workers
    died. Never waits on a cluster without workers for more than `startup` seconds."""
    import asyncio

    from distributed import wait

    rows = {}
    pending = dict(enumerate(futures))
    no_worker_since = None
    while pending:
        for i, f in list(pending.items()):
            # Each result is fetched as soon as it is there: a worker lost later takes nothing
            # with it. ("lost" and "pending" are waited on: the scheduler reruns them.)
            if f.status == "finished":
                try:
                    rows[i] = f.result()
                except Exception as e:  # noqa: BLE001 - lost on the way: that task fails
                    rows[i] = _row(jobs[i], None, _failure(e))
            elif f.status == "error":
                rows[i] = _row(jobs[i], None, _failure(f.exception()))
            elif f.status == "cancelled":
                rows[i] = _row(jobs[i], None, "failed: cancelled on the cluster")
            else:
                continue
            del pending[i]
        if not pending:
            break
        try:
            wait(list(pending.values()), timeout=2, return_when="FIRST_COMPLETED")
        except (TimeoutError, asyncio.TimeoutError):
            pass
        if client.scheduler_info().get("workers"):
            no_worker_since = None
        elif no_worker_since is None:
            no_worker_since = time.monotonic()
        elif time.monotonic() - no_worker_since > startup:
            for i, f in pending.items():
                f.cancel()
                rows[i] = _row(jobs[i], None, f"failed: no Dask worker for {startup} s")
            break
    return [rows[i] for i in range(len(futures))]


def correct_files(paths, out_dir, method=None, client=None, *, format=".npy", table=None,
                  flags=(), workers=None, retries=3, task_timeout=None, _hook=None, **params):
    """Corrects every sequence of `paths` into `out_dir`, one Dask task per sequence.

    paths: sequence files or folders any format ``irnuc correct`` reads (not "-"), on storage
        every worker sees at the same path. Output i is out_dir/STEM + format (STEM: the
        input's name without its extension); two inputs with the same STEM are refused.
    method, **params: as irnuc.Corrector (snake_case; None keeps the default), plus correct's
        other flags as keywords (calibration, probe, out_dtype, width/height/dtype... for raw).
        flags: correct's flags as a ready list (["--mask", "21"]), e.g. from ``irnuc batch``.
    client: a dask.distributed.Client; None starts a LocalCluster of `workers` (default: one
        per core) single-threaded worker processes for this call. Those start by spawn, which
        runs the main script again in each: a script must call this under
        ``if __name__ == "__main__":`` (RuntimeError at once when the call is outside it).
    format: the output extension (.npy, .tif, .f32, .mkv ...; not a folder).
    table: the CSV written (default out_dir/batch.csv).
    retries: reruns of a task that raised OSError (a lost worker's tasks are rerun by the
        scheduler in any case, until it has killed 3 workers); bad data or parameters fail
        that sequence only, and so does a task whose workers all died or that outlived
        task_timeout.
    task_timeout: seconds one try of a sequence may take (its correction and metrics) before
        its worker kills itself and the sequence fails; None or 0: no limit.

    Returns one dict per path, in order, with COLUMNS (and "warnings": what --allow-gaps read
    past): status "done", "skipped" (output and sidecar already match: nothing is recomputed)
    or "failed: MESSAGE", messages naming the output, not its temporary. Each output has a
    sidecar OUTPUT.json. Temporaries are written in this run's folder in out_dir (named after
    host, pid and 128 random bits, holding a marker the run's processes keep flock'ed); at the
    end the run removes it, and those of other runs that no live process holds (any host or
    PID namespace sharing the storage and its locks), never anything else. Raises ValueError
    for bad arguments (among them a table that is one of the inputs) before any task runs.
    Cost: one pass of the method over each sequence plus reading its last 10 % for the metrics.
    """
    from dask.distributed import Client, LocalCluster  # the real dask: absolute import

    flags = list(flags) + flags_from_params(method, **params)
    out_dir = os.path.abspath(os.fspath(out_dir))
    jobs = _jobs(paths, out_dir, format, flags)
    # correct's own parser and checks, here and not on a worker: ValueError before any task.
    _irnuc._correct_file("IN", "OUT", dry_run=True, **keywords_from_flags(jobs[0]["flags"]))
    if client is None:
        _check_main_guard()  # before anything is made: no worker of ours could start
    os.makedirs(out_dir, exist_ok=True)
    if task_timeout is not None and not task_timeout >= 0:
        raise ValueError(f"task_timeout must be a number of seconds >= 0, got {task_timeout!r}")
    _check_table(table, paths, jobs)
    _remove_stale_runs(out_dir)
    run, run_lock = _start_run(out_dir)
    for j in jobs:
        j.update(run=run, id=uuid.uuid4().hex, timeout=task_timeout or None)
    own = client is None
    cluster = None
    startup = 120  # seconds a cluster may go without any worker
    try:
        if own:
            # Workers started after the cluster: one killed while starting up would otherwise
            # hang LocalCluster() itself (its nanny waits for the dead process forever).
            cluster = LocalCluster(n_workers=0, threads_per_worker=1, processes=True,
                                   dashboard_address=":0")  # any free port
            client = Client(cluster)
            cluster.scale(workers or os.cpu_count() or 1)
        futures = [client.submit(_correct_one, j, _hook, key=f"irnuc-correct-{j['id']}",
                                 retries=retries, pure=False) for j in jobs]
        rows = _gather(client, futures, jobs, startup)
    finally:
        if own:
            _close(client, cluster)
        # Every task of this run has ended: what its killed workers left is garbage now.
        _remove_run_folder(run)
        os.close(run_lock)
        _remove_stale_runs(out_dir)
    _write_csv(rows, table or os.path.join(out_dir, "batch.csv"))
    return rows


def _check_table(table, paths, jobs):
    """ValueError when the table, an output or its sidecar is one of the inputs (the same file
    by device and inode, whatever the path): it would be overwritten."""
    inputs = []
    for p in paths:
        try:
            inputs.append((os.fspath(p), os.stat(p)))
        except (OSError, TypeError):
            continue
    outs = [(table, "the table")] if table else []
    for j in jobs:
        outs += [(j["output"], "the output"), (j["output"] + ".json", "the sidecar")]
    for out, what in outs:
        try:
            st = os.stat(out)
        except OSError:
            continue  # not there yet: it cannot be an input
        for p, ist in inputs:
            if (st.st_dev, st.st_ino) == (ist.st_dev, ist.st_ino):
                raise ValueError(f"{what} {out} is the input {p} (the same file): it would be "
                                 "overwritten; choose another")


_GUARD_HELP = (
    "put the script's top-level code under `if __name__ == \"__main__\":` (see docs/dask.md), "
    "or pass client= a Client of a cluster started elsewhere")


def _guarded_lines(path):
    """The line spans (first, last) of the `if __name__ == "__main__":` blocks of the file."""
    import ast

    with open(path, "rb") as f:
        tree = ast.parse(f.read(), filename=path)
    spans = []
    for node in tree.body:
        t = node.test if isinstance(node, ast.If) else None
        if (isinstance(t, ast.Compare) and len(t.ops) == 1 and isinstance(t.ops[0], ast.Eq)
                and {type(t.left), type(t.comparators[0])} == {ast.Name, ast.Constant}):
            names = {getattr(t.left, "id", None), getattr(t.comparators[0], "id", None)}
            values = {getattr(t.left, "value", None), getattr(t.comparators[0], "value", None)}
            if "__name__" in names and "__main__" in values:
                spans.append((node.lineno, node.end_lineno))
    return spans


def _check_main_guard():
    """Raises RuntimeError at once when a LocalCluster of ours could not start a worker.

    Its worker processes start by multiprocessing's spawn (Dask's default), which runs the
    main script again in each of them under the name __mp_main__: a call of correct_files on
    the script's top level, outside `if __name__ == "__main__":`, then runs again in the
    worker, whose attempt to start processes while bootstrapping raises RuntimeError there.
    No worker ever comes up and the parent would wait for one, the real cause only in the
    log; so the parent looks for that call in the main script before starting anything.
    """
    import multiprocessing
    import sys

    import dask.config

    if multiprocessing.current_process().name != "MainProcess":
        # The re-run inside a starting worker (the parent has failed already).
        raise RuntimeError("irnuc.dask.correct_files was called while a worker process was "
                           "starting: " + _GUARD_HELP)
    if dask.config.get("distributed.worker.multiprocessing-method", "spawn") == "fork":
        return  # fork copies the parent: the script does not run again
    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    if not path or not os.path.isfile(path):
        return  # interactive, -c, stdin, Jupyter: spawn has no script to re-run
    frame = sys._getframe(1)
    while frame is not None and not (frame.f_code.co_name == "<module>"
                                     and frame.f_globals.get("__name__") == "__main__"):
        frame = frame.f_back
    if frame is None:
        return  # not called from the main script's top level (e.g. a thread of its own)
    try:
        spans = _guarded_lines(path)
    except (OSError, SyntaxError, ValueError):
        return  # cannot read the script: leave it to the cluster
    line = frame.f_lineno
    if not any(a <= line <= b for a, b in spans):
        raise RuntimeError(
            f"{path}, line {line}: correct_files starts worker processes, and each of them runs "
            f"this script again (multiprocessing's spawn): this call is outside "
            f"`if __name__ == \"__main__\":`, so every worker would call it again and none "
            f"would start; " + _GUARD_HELP)


def _close(client, cluster):
    """Closes our own cluster; its worker processes are killed when it cannot close (a nanny
    stuck on a worker that died while starting)."""
    import multiprocessing

    try:
        client.close(timeout=10)
        cluster.close(timeout=5)
    except Exception:  # noqa: BLE001 - whatever went wrong, no worker may outlive the run
        for p in multiprocessing.active_children():
            p.kill()


def _tile_block(block, method, params, calibration=None, block_info=None):
    """Corrects one (frames, h, w) tile, all its frames in order, with explicit parameters."""
    kw = dict(params)
    if calibration is not None:
        (y0, y1), (x0, x1) = block_info[0]["array-location"][1:]
        kw["calibration"] = (calibration[0][y0:y1, x0:x1], calibration[1][y0:y1, x0:x1])
    out, _ = _irnuc.correct(np.ascontiguousarray(block), method, **kw)
    return out


def correct_array(x, method=None, *, out=None, tile=None, calibration=None, **params):
    """Corrects a (frames, height, width) dask array in spatial tiles; returns a dask array.

    x: a dask array (or a zarr path, or anything dask.array.asarray takes), u8/u16/f32. The
        time axis is made one chunk; `tile` = (th, tw) rechunks space, else x's spatial chunks
        are the tiles. Each tile gets a halo of the method's reach (irnuc._method_halo: mask/2
        for kalman, 0 for two-point) on every side that has a neighbour, and all its frames are
        corrected in one task. Memory per task: frames × (th + 2 halo) × (tw + 2 halo) × 8 bytes.
    method, **params: as irnuc.Corrector. The data-derived parameters are computed once on the
        whole first frame (x[0]) and given explicitly to every tile; threads defaults to 1 per
        tile (Dask runs the tiles in parallel).
    calibration: (gain, offset) arrays or an ``irnuc calibrate`` file, for two-point.
    out: a zarr path: the result is written there (under a temporary name, then renamed) and
        the returned array reads it back.

    The result equals irnuc.correct(x.compute(), method, **params)[0] exactly for u8/u16
    input (integer window sums are exact whatever the tile; f32 input sums in double, equal
    up to that rounding). Methods with a whole-frame stage (irnuc.methods()[i]
    ["whole_frame_stage"]: kalman-robust, kalman-dg, cs, highpass, lms, gated-lms) raise
    ValueError naming it: none of them can be tiled, not even in full-height strips, because
    each also uses statistics of the whole frame. A probe is refused (diagnostics are
    whole-frame means).
    """
    import dask.array as da  # the real dask: absolute import

    if method is None:
        method = _irnuc.methods()[0]["name"]
    if params.get("probe") is not None:
        raise ValueError("correct_array: a probe needs whole-frame diagnostics; use irnuc.correct")
    params.pop("probe", None)
    if isinstance(x, (str, os.PathLike)):
        x = da.from_zarr(os.fspath(x))
    x = da.asarray(x)
    if x.ndim != 3:
        raise ValueError(f"correct_array: x must be (frames, height, width), got shape {x.shape}")
    if x.dtype not in (np.uint8, np.uint16, np.float32):
        raise ValueError(f"correct_array: x must be uint8, uint16 or float32, got {x.dtype}")
    _irnuc._method_halo(method, {k: v for k, v in params.items()
                                 if k not in ("threads",)})  # refuses whole-frame methods early
    cal = None
    if calibration is not None:
        cal = (_irnuc.load_calibration(os.fspath(calibration))
               if isinstance(calibration, (str, os.PathLike)) else
               tuple(np.asarray(c, dtype=np.float32) for c in calibration))
    # The derived parameters of the whole first frame, fixed for every tile.
    first = np.asarray(x[0].compute())
    c = _irnuc.Corrector(method, calibration=cal, **params)
    c.process(first)
    eff = {k: v for k, v in c.params.items() if v is not None}
    if "threads" in eff and params.get("threads") is None:
        eff["threads"] = 1
    halo = _irnuc._method_halo(method, eff)
    x = x.rechunk({0: -1} if tile is None else {0: -1, 1: int(tile[0]), 2: int(tile[1])})
    small = min(min(x.chunks[1]), min(x.chunks[2]))
    if halo > small:
        raise ValueError(f"correct_array: tiles must be at least the halo ({halo} px for "
                         f"{method}) on a side; the smallest is {small} px (pass tile=(th, tw))")
    kw = dict(method=method, params=eff, dtype=np.float32, meta=np.empty((0, 0, 0), np.float32))
    if halo == 0:
        y = x.map_blocks(_tile_block, calibration=cal, **kw)
    else:
        y = x.map_overlap(_tile_block, depth={0: 0, 1: halo, 2: halo}, boundary="none",
                          trim=True, **kw)
    if out is None:
        return y
    out = os.fspath(out)
    tmp = os.path.join(os.path.dirname(os.path.abspath(out)),
                       f"{_TMP_PREFIX}{uuid.uuid4().hex}-{os.path.basename(out)}")
    try:
        y.to_zarr(tmp)
        if os.path.isdir(out):
            import shutil
            shutil.rmtree(out)
        os.replace(tmp, out)
    finally:
        if os.path.exists(tmp):
            import shutil
            shutil.rmtree(tmp, ignore_errors=True)
    return da.from_zarr(out)
