# SPDX-License-Identifier: Apache-2.0
"""irnuc.dask on a two-worker LocalCluster of processes: correct_files equals `irnuc correct` bit
for bit, survives a worker killed mid-task, and a rerun does nothing; correct_array on 4x4 tiles
equals the whole-frame correction; `irnuc batch` runs the same. Dying and stuck workers, two runs
in one folder and a full disk fail one sequence each, never hang, and leave no temporary."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

irnuc = pytest.importorskip(
    "irnuc", reason="the irnuc extension is not built (build _irnuc; PYTHONPATH=build/python)")
pytest.importorskip("dask.distributed", reason="python3-distributed is not installed")
import dask.array as da  # noqa: E402
import irnuc.dask as idask  # noqa: E402

SIZE = (40, 32)  # (width, height) of the small sequences


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster

    # The workers import irnuc from the same PYTHONPATH as this process.
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=":0")
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    d = tmp_path_factory.mktemp("in")
    paths = []
    for i in range(4):
        raw, _ = irnuc.simulate(frames=30 + 5 * i, size=SIZE, seed=10 + i)
        p = d / f"seq{i}.npy"
        np.save(p, raw)
        paths.append(str(p))
    return paths


def cli_correct(cli, src, dst, flags):
    r = subprocess.run([cli, "correct", src, "-o", str(dst), *map(str, flags)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return irnuc.read(dst)


def listing(d):
    return sorted(os.listdir(d))


def expected_listing(inputs, fmt=".npy"):
    stems = [os.path.splitext(os.path.basename(p))[0] for p in inputs]
    return sorted([s + fmt for s in stems] + [s + fmt + ".json" for s in stems] + ["batch.csv"])


@pytest.mark.parametrize("method, kw, flags", [
    ("kalman", {"mask": 7}, ["--method", "kalman", "--mask", "7"]),
    (None, {"threads": 1, "destripe_rows": True},
     ["--threads", "1", "--destripe-rows", "1"]),
])
def test_correct_files_equal_cli(cli, client, inputs, tmp_path, method, kw, flags):
    out = tmp_path / "out"
    rows = idask.correct_files(inputs, out, method=method, client=client, **kw)
    assert [r["path"] for r in rows] == inputs
    assert all(r["status"] == "done" for r in rows), rows
    assert listing(out) == expected_listing(inputs)
    for r, src in zip(rows, inputs):
        ref = cli_correct(cli, src, tmp_path / "ref.npy", flags)
        got = np.load(r["output"])
        assert got.dtype == ref.dtype and np.array_equal(got, ref), src
        assert r["frames"] == ref.shape[0]
        k = max(1, ref.shape[0] // 10)
        assert r["roughness"] == pytest.approx(np.mean(irnuc.metrics.roughness(ref[-k:])))
        assert r["colnoise"] == pytest.approx(np.mean(irnuc.metrics.colnoise(ref[-k:])))
        side = json.loads(open(r["output"] + ".json").read())
        assert side["method"] == (method or "kalman-robust")
        assert side["input"]["fingerprint"]["size"] == os.path.getsize(src)
    with open(out / "batch.csv") as f:
        lines = f.read().splitlines()
    assert lines[0].split(",") == list(idask.COLUMNS) and len(lines) == 5


@pytest.mark.parametrize("fmt, flags", [(".mp4", []), (".tif", ["--out-dtype", "u16"])])
def test_table_metrics_are_of_the_corrected_values(cli, client, inputs, tmp_path, fmt, flags):
    # An AGC-stretched 8-bit video or a rounded u16 output does not hold the corrected values:
    # the table's metrics are still those of the float32 correction.
    if fmt == ".mp4" and not irnuc.has_video:
        pytest.skip("built without video")
    out = tmp_path / "out"
    rows = idask.correct_files(inputs[:2], out, method="kalman", client=client, format=fmt,
                               flags=flags)
    assert all(r["status"] == "done" for r in rows), rows
    for r, src in zip(rows, inputs[:2]):
        ref = cli_correct(cli, src, tmp_path / "ref.npy", ["--method", "kalman"])
        k = max(1, ref.shape[0] // 10)
        for name in ("roughness", "colnoise", "rownoise"):
            want = np.mean(getattr(irnuc.metrics, name)(ref[-k:]))
            assert r[name] == pytest.approx(want, rel=1e-6), (fmt, name)


def test_rerun_does_nothing_and_changes_redo(client, inputs, tmp_path):
    out = tmp_path / "out"
    idask.correct_files(inputs, out, method="kalman", client=client, mask=5)
    before = {n: os.stat(out / n).st_mtime_ns for n in listing(out) if n != "batch.csv"}
    rows = idask.correct_files(inputs, out, method="kalman", client=client, mask=5)
    assert [r["status"] for r in rows] == ["skipped"] * 4
    assert {n: os.stat(out / n).st_mtime_ns for n in listing(out) if n != "batch.csv"} == before
    assert all(r["frames"] > 0 and r["roughness"] > 0 for r in rows)  # from the sidecars
    # Other parameters: every sequence is redone; a changed input: that one only.
    rows = idask.correct_files(inputs, out, method="kalman", client=client, mask=7)
    assert [r["status"] for r in rows] == ["done"] * 4
    changed = tmp_path / "seq_changed.npy"
    raw = np.load(inputs[0])
    np.save(changed, raw)
    paths = [str(changed)] + inputs[1:]
    idask.correct_files(paths, out, method="kalman", client=client, mask=7)
    np.save(changed, raw[::-1].copy())  # same size, other content
    rows = idask.correct_files(paths, out, method="kalman", client=client, mask=7)
    assert [r["status"] for r in rows] == ["done", "skipped", "skipped", "skipped"]


class PauseOnce:
    """Hook run after a task wrote its temporary output: the first call (over all workers, by a
    marker file) records its pid and hangs, to be killed there."""

    def __init__(self, marker):
        self.marker = marker

    def __call__(self, tmp):
        try:
            fd = os.open(self.marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            return
        os.write(fd, f"{os.getpid()} {tmp}".encode())
        os.close(fd)
        time.sleep(300)


def test_worker_killed_mid_task(cli, client, inputs, tmp_path):
    import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers cannot import tests
    out = tmp_path / "out"
    marker = tmp_path / "paused"
    import threading

    result = {}
    t = threading.Thread(target=lambda: result.setdefault("rows", idask.correct_files(
        inputs, out, method="kalman", client=client, mask=7, _hook=PauseOnce(str(marker)))))
    t.start()
    deadline = time.time() + 120
    while not marker.exists() or not marker.read_text():
        assert time.time() < deadline, "no task reached the hook"
        time.sleep(0.05)
    pid, tmp = marker.read_text().split(" ", 1)
    assert os.path.exists(tmp)  # mid-task: the temporary output is written, not yet renamed
    os.kill(int(pid), signal.SIGKILL)
    t.join(240)
    assert not t.is_alive()
    rows = result["rows"]
    # "skipped": a finished task whose result lived on the killed worker is rerun, finds its
    # output and sidecar complete, and leaves them.
    assert all(r["status"] in ("done", "skipped") for r in rows), rows
    assert listing(out) == expected_listing(inputs)  # no temporary left, one output each
    for r, src in zip(rows, inputs):
        ref = cli_correct(cli, src, tmp_path / "ref.npy", ["--method", "kalman", "--mask", 7])
        assert np.array_equal(np.load(r["output"]), ref), src
    client.wait_for_workers(2, timeout=60)  # the nanny restarted the killed worker


def test_bad_arguments_fail_before_tasks(client, inputs, tmp_path):
    with pytest.raises(ValueError, match="mask"):
        idask.correct_files(inputs, tmp_path / "o", method="kalman", client=client, mask=8)
    with pytest.raises(ValueError, match="both be written"):
        idask.correct_files([inputs[0], os.path.join(os.path.dirname(inputs[0]), "x",
                                                     "seq0.tif")], tmp_path / "o", client=client)
    with pytest.raises(ValueError, match="overwritten by its own output"):
        idask.correct_files(inputs[:1], os.path.dirname(inputs[0]), client=client)
    assert not (tmp_path / "o").exists()


def test_bad_data_fails_that_sequence_only(client, inputs, tmp_path):
    bad = tmp_path / "bad.npy"
    bad.write_bytes(b"\x93NUMPY garbage")
    rows = idask.correct_files([str(bad), inputs[0], str(tmp_path / "missing.npy")],
                               tmp_path / "o", method="kalman", client=client)
    assert rows[0]["status"].startswith("failed: ") and "bad.npy" in rows[0]["status"]
    assert rows[1]["status"] == "done"
    assert rows[2]["status"].startswith("failed: ") and "missing.npy" in rows[2]["status"]
    assert listing(tmp_path / "o") == ["batch.csv", "seq0.npy", "seq0.npy.json"]


@pytest.fixture(scope="module")
def big():
    raw, _ = irnuc.simulate(frames=25, size=(64, 64), seed=5)
    return raw


@pytest.mark.parametrize("kw", [{}, {"mask": 7, "alpha": 0.99}])
def test_correct_array_tiled_equals_whole(client, big, kw):
    x = da.from_array(big, chunks=(5, 16, 16))  # 4x4 tiles; time rechunked to one chunk
    assert x.numblocks[1:] == (4, 4)
    y = idask.correct_array(x, "kalman", **kw)
    assert y.numblocks == (1, 4, 4)
    got = y.compute()
    ref, _ = irnuc.correct(big, "kalman", **kw)
    assert got.dtype == np.float32 and np.array_equal(got, ref)


def test_correct_array_zarr_and_two_point(client, big, tmp_path):
    gain = np.linspace(0.9, 1.1, 64 * 64, dtype=np.float32).reshape(64, 64)
    offset = np.linspace(-5, 5, 64 * 64, dtype=np.float32).reshape(64, 64)[::-1].copy()
    x = da.from_array(big, chunks=(25, 16, 32))
    y = idask.correct_array(x, "two-point", calibration=(gain, offset), out=tmp_path / "y.zarr")
    ref, _ = irnuc.correct(big, "two-point", calibration=(gain, offset))
    assert np.array_equal(y.compute(), ref)
    assert (tmp_path / "y.zarr").is_dir()
    assert [n for n in os.listdir(tmp_path) if n.startswith(".irnuc-tmp")] == []


def test_correct_array_refuses(big):
    x = da.from_array(big, chunks=(25, 16, 16))
    for m in irnuc.methods():
        assert m["spatially_local"] == (m["whole_frame_stage"] is None), m["name"]
        if not m["spatially_local"]:
            with pytest.raises(ValueError, match="cannot be split into spatial tiles"):
                idask.correct_array(x, m["name"])
    assert {m["name"] for m in irnuc.methods() if m["spatially_local"]} == {"kalman", "two-point"}
    with pytest.raises(ValueError, match="at least the halo"):
        idask.correct_array(da.from_array(big, chunks=(25, 8, 8)), "kalman", mask=21)


def test_batch_cli(cli, client, inputs, tmp_path):
    out = tmp_path / "b"
    cmd = [cli, "batch", *inputs[:2], "-o", str(out), "--workers", "2", "--method", "kalman",
           "--mask", "7", "--format", ".tif"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert listing(out) == expected_listing(inputs[:2], ".tif")
    for src in inputs[:2]:
        stem = os.path.splitext(os.path.basename(src))[0]
        ref = cli_correct(cli, src, tmp_path / "ref.tif", ["--method", "kalman", "--mask", 7])
        assert np.array_equal(irnuc.read(out / f"{stem}.tif"), ref)
    # Again, on a running scheduler (this module's cluster) instead of a local one: all done.
    again = [c for c in cmd if c not in ("--workers", "2")]
    again += ["--scheduler", client.scheduler.address]
    r = subprocess.run(again, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and "0 corrected, 2 skipped" in r.stderr, r.stderr
    bad = subprocess.run(cmd[:-4] + ["--mask", "8"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 1 and "mask" in bad.stderr


def _batch_killing_first_worker(cmd, delay, limit=120):
    """Runs `irnuc batch` CMD and SIGKILLs its first worker process `delay` s after it appears
    (while the cluster starts); returns (returncode or None if it hung past `limit`, stderr)."""
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)
    t0 = time.time()
    while p.poll() is None and time.time() - t0 < 60:
        ps = subprocess.run(["ps", "-eo", "pid,pgid,args"], capture_output=True, text=True)
        workers = [int(line.split()[0]) for line in ps.stdout.splitlines()[1:]
                   if line.split()[1] == str(p.pid) and "spawn_main" in line]
        if workers:
            time.sleep(delay)
            os.kill(workers[0], signal.SIGKILL)
            break
        time.sleep(0.01)
    try:
        _, err = p.communicate(timeout=limit)
        return p.returncode, err
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        _, err = p.communicate()
        return None, err


@pytest.mark.parametrize("delay", [0, 0.3])
def test_batch_never_hangs_when_a_worker_dies_starting(cli, inputs, tmp_path, delay):
    out = tmp_path / "b"
    rc, err = _batch_killing_first_worker(
        [cli, "batch", *inputs, "-o", str(out), "--workers", "2", "--method", "kalman",
         "--mask", "7"], delay)
    assert rc is not None, "irnuc batch hung after its worker was killed:\n" + err[-3000:]
    assert rc == 0, err[-3000:]
    assert "4 corrected, 0 skipped, 0 failed" in err
    assert listing(out) == expected_listing(inputs)


class KillSelf:
    """Hook that kills the worker running the sequence named `stem`, every time."""

    def __init__(self, stem):
        self.stem = stem

    def __call__(self, tmp):
        if os.path.basename(tmp).endswith("-" + self.stem + ".npy"):
            os.kill(os.getpid(), signal.SIGKILL)


class PauseFirst:
    """Hook that holds the first task reaching it until `release` exists (at most 120 s), then
    records in `marker` whether its temporary output is still there."""

    def __init__(self, marker, release):
        self.marker, self.release = marker, release

    def __call__(self, tmp):
        try:
            fd = os.open(self.marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            return
        os.close(fd)
        t0 = time.time()
        while not os.path.exists(self.release) and time.time() - t0 < 120:
            time.sleep(0.05)
        with open(self.marker, "w") as f:
            f.write("kept" if os.path.exists(tmp) else "deleted")


@pytest.fixture
def own_client():
    """A cluster of its own for a test that kills workers (a nanny may not recover from it)."""
    from dask.distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=":0")
    c = Client(cluster)
    yield c
    idask._close(c, cluster)


def test_a_sequence_killing_its_workers_fails_alone(own_client, inputs, tmp_path):
    import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers cannot import tests
    out = tmp_path / "o"
    rows = idask.correct_files(inputs[:3], out, method="kalman", client=own_client, mask=7,
                               _hook=KillSelf("seq1"))
    # "skipped": finished, its result lost with a killed worker, rerun (as in the test above).
    assert all(r["status"] in ("done", "skipped") for r in rows[0::2]), rows
    assert rows[1]["status"].startswith("failed: every worker that ran it died"), rows[1]
    assert listing(out) == ["batch.csv", "seq0.npy", "seq0.npy.json", "seq2.npy",
                            "seq2.npy.json"]


def test_task_timeout_kills_a_stuck_worker_and_fails_that_sequence(cli, own_client, inputs,
                                                                    tmp_path):
    import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    out = tmp_path / "o"
    t0 = time.time()
    rows = idask.correct_files(inputs[:3], out, method="kalman", client=own_client, mask=7,
                               task_timeout=5, _hook=PauseOnce(str(tmp_path / "paused")))
    assert time.time() - t0 < 100
    failed = [r for r in rows if r["status"].startswith("failed")]
    assert len(failed) == 1, rows
    assert "timed out after 5 s" in failed[0]["status"]
    assert sum(r["status"] in ("done", "skipped") for r in rows) == 2
    assert not [n for n in listing(out) if n.startswith(".")]  # no temporary, no marker
    r = subprocess.run([cli, "batch", "--help"], capture_output=True, text=True)
    assert "--task-timeout" in r.stdout


def test_two_runs_in_one_folder_keep_each_others_temporaries(client, inputs, tmp_path):
    import socket
    import threading

    import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    out = tmp_path / "o"
    out.mkdir()
    host = socket.gethostname()
    gone = subprocess.Popen(["true"])
    gone.wait()
    dead = out / f".irnuc-tmp-{host}.{gone.pid}.0badcafe-1234-x.npy"  # an ended run's
    foreign = out / ".irnuc-tmp-elsewhere.1.12345678-1234-x.npy"  # another host's: unknown
    for p in (dead, foreign):
        p.write_bytes(b"x")
    marker, release = tmp_path / "held", tmp_path / "release"
    result = {}
    a = threading.Thread(target=lambda: result.setdefault("a", idask.correct_files(
        inputs[:1], out, method="kalman", client=client, mask=7,
        _hook=PauseFirst(str(marker), str(release)))))
    a.start()
    deadline = time.time() + 120
    while not marker.exists():  # run A holds its temporary output
        assert time.time() < deadline, "run A never reached its hook"
        time.sleep(0.05)
    rows_b = idask.correct_files(inputs[1:2], out, method="kalman", client=client, mask=7)
    release.write_text("")
    a.join(120)
    assert not a.is_alive()
    assert marker.read_text() == "kept", "run B deleted run A's temporary output"
    assert result["a"][0]["status"] == "done" and rows_b[0]["status"] == "done"
    # Named like old temporaries, with a dead PID or another host: a name proves nothing, so
    # neither is removed (nor was either run's folder left behind).
    assert dead.exists() and foreign.exists()
    names = set(listing(out))
    assert {"seq0.npy", "seq0.npy.json", "seq1.npy", "seq1.npy.json"} <= names
    assert names - {"seq0.npy", "seq0.npy.json", "seq1.npy", "seq1.npy.json", "batch.csv"} == {
        dead.name, foreign.name}


def test_full_disk_message_names_the_output(cli, inputs, tmp_path):
    import resource

    def small_files():  # a full disk: EFBIG past 64 KiB (SIGXFSZ ignored)
        resource.setrlimit(resource.RLIMIT_FSIZE, (64 << 10, 64 << 10))
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)

    out = tmp_path / "o"
    r = subprocess.run([cli, "batch", *inputs[:2], "-o", str(out), "--workers", "1",
                        "--retries", "0", "--method", "kalman", "--mask", "7"],
                       capture_output=True, text=True, timeout=300, preexec_fn=small_files)
    assert r.returncode == 2, r.stderr[-3000:]
    assert "0 corrected, 0 skipped, 2 failed" in r.stderr, r.stderr[-3000:]
    for stem in ("seq0", "seq1"):
        line = next(ln for ln in r.stderr.splitlines() if f"{stem}.npy: failed" in ln)
        assert str(out / f"{stem}.npy") + ":" in line and ".irnuc-tmp" not in line, line
    assert not [n for n in listing(out) if n.startswith(".")]


def test_batch_passes_switches_through(cli, inputs, tmp_path):
    # --start-at-range and --allow-gaps take no value: batch used to pass "true" after them,
    # which correct then read as a second input.
    out = tmp_path / "s"
    r = subprocess.run([cli, "batch", inputs[0], "-o", str(out), "--workers", "1", "--method",
                        "kalman", "--mask", "7", "--frames", "5:", "--start-at-range",
                        "--allow-gaps"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "1 corrected" in r.stderr and "(25 frames" in r.stderr, r.stderr[-3000:]
    assert irnuc.read(out / "seq0.npy").shape[0] == 25


def test_table_over_an_input_is_refused(client, inputs, tmp_path):
    src = tmp_path / "seq9.npy"
    src.write_bytes(open(inputs[0], "rb").read())
    before = src.read_bytes()
    with pytest.raises(ValueError, match="the table .*seq9.npy is the input"):
        idask.correct_files([str(src)], tmp_path / "o", method="kalman", client=client,
                            table=str(src))
    assert src.read_bytes() == before


def test_batch_cli_table_over_an_input_fails_naming_it(cli, inputs, tmp_path):
    src = tmp_path / "seq9.npy"
    src.write_bytes(open(inputs[0], "rb").read())
    before = src.read_bytes()
    r = subprocess.run([cli, "batch", str(src), "-o", str(tmp_path / "o"), "--workers", "1",
                        "--table", str(src)], capture_output=True, text=True, timeout=300)
    assert r.returncode != 0
    assert "seq9.npy is the input" in r.stderr, r.stderr
    assert src.read_bytes() == before


# A process in a PID namespace of its own (as on another host: its PIDs mean nothing here),
# sharing this network, reachable on 127.0.0.1 only.
def _in_namespace(args, log, **kw):
    return subprocess.Popen(["unshare", "--pid", "--fork", "--mount-proc", "--kill-child",
                             *args], stdout=log, stderr=subprocess.STDOUT, **kw)


_CLIENT = """
import sys, json
import irnuc.dask as idask
from dask.distributed import Client
sf, out, table, *paths = sys.argv[1:]
with Client(scheduler_file=sf, timeout=60) as c:
    rows = idask.correct_files(paths, out, method="kalman", client=c, mask=7, table=table)
print("STATUSES", json.dumps([r["status"] for r in rows]), flush=True)
"""

_HOLD = """
import sys, time
import irnuc.dask as idask
path, fd = idask._start_run(sys.argv[1])
print(path, flush=True)
if sys.argv[2] == "hold":
    time.sleep(600)
"""


def test_hosts_in_their_own_pid_namespaces_share_one_folder(cli, inputs, tmp_path):
    """A scheduler, two workers and two concurrent batches, each in its own PID namespace, one
    shared output folder; a worker is killed mid-batch. Every output is whole, nothing of
    anyone's is deleted, a dead run's folder is removed and a live one's kept."""
    if subprocess.run(["unshare", "--pid", "--fork", "--mount-proc", "true"],
                      capture_output=True).returncode != 0:
        pytest.skip("unshare --pid is not permitted here")
    out = tmp_path / "shared"
    out.mkdir()
    mine = {".mydata.tmp.2024.txt": "mine", ".vim.tmp.12.swp": "swap",
            ".irnuc-tmp-elsewhere.1.12345678-1234-x.npy": "old-style name"}
    for n, t in mine.items():
        (out / n).write_text(t)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    logs = tmp_path / "logs"
    logs.mkdir()
    # A run killed on another "host" (its lock is gone with it), and one still live there.
    dead = subprocess.run(["unshare", "--pid", "--fork", "--mount-proc", sys.executable, "-c",
                           _HOLD, str(out), "exit"], capture_output=True, text=True, env=env)
    dead_run = dead.stdout.strip()
    live_log = open(logs / "live.txt", "w")
    live = _in_namespace([sys.executable, "-c", _HOLD, str(out), "hold"], live_log, env=env)
    sf = tmp_path / "scheduler.json"
    procs = []
    try:
        procs.append(_in_namespace([sys.executable, "-m", "distributed.cli.dask_scheduler",
                                    "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                    "--scheduler-file", str(sf)],
                                   open(logs / "scheduler.txt", "w"), env=env))
        deadline = time.time() + 60
        while not sf.exists() or not (logs / "live.txt").read_text().strip():
            assert time.time() < deadline, "the scheduler never started"
            time.sleep(0.2)
        live_run = (logs / "live.txt").read_text().strip()
        workers = [_in_namespace([sys.executable, "-m", "distributed.cli.dask_worker",
                                  "--scheduler-file", str(sf), "--host", "127.0.0.1",
                                  "--nthreads", "1", "--no-dashboard", "--no-nanny"],
                                 open(logs / f"worker{i}.txt", "w"), env=env)
                   for i in range(2)]
        procs += workers
        batches = [[inputs[0], inputs[1]], [inputs[2], inputs[3]]]
        clients = [_in_namespace([sys.executable, "-c", _CLIENT, str(sf), str(out),
                                  str(tmp_path / f"table{i}.csv"), *b],
                                 open(logs / f"client{i}.txt", "w"), env=env)
                   for i, b in enumerate(batches)]
        procs += clients
        deadline = time.time() + 120
        while not any(n.endswith(".npy.json") for n in os.listdir(out)):
            assert time.time() < deadline, "no output appeared"
            time.sleep(0.05)
        workers[0].kill()  # with --kill-child: the worker in that namespace dies at once
        for c in clients:
            c.wait(timeout=300)
        for i, c in enumerate(clients):
            text = (logs / f"client{i}.txt").read_text()
            assert c.returncode == 0, text
            # Dask may log after it (stderr shares the file): find the line.
            line = [x for x in text.splitlines() if x.startswith("STATUSES ")]
            assert line, text
            statuses = json.loads(line[-1][len("STATUSES "):])
            assert all(st in ("done", "skipped") for st in statuses), text
    finally:
        for p in procs + [live]:
            p.kill()
            p.wait()
    for n, t in mine.items():
        assert (out / n).read_text() == t, n
    names = set(listing(out))
    assert live_run and os.path.basename(live_run) in names, "a live run's folder was removed"
    assert dead_run and os.path.basename(dead_run) not in names, "a dead run's folder stayed"
    assert names == set(expected_listing(inputs)) - {"batch.csv"} | set(mine) | {
        os.path.basename(live_run)}
    for src in inputs:
        stem = os.path.splitext(os.path.basename(src))[0]
        ref = cli_correct(cli, src, tmp_path / "ref.npy", ["--method", "kalman", "--mask", 7])
        np.testing.assert_array_equal(irnuc.read(out / (stem + ".npy")), ref)


def test_script_without_main_guard_fails_at_once(inputs, tmp_path):
    """Without `if __name__ == "__main__":` every spawned worker re-runs the script and none
    starts: correct_files says so at once instead of waiting 120 s for a worker."""
    out = tmp_path / "out"
    call = f"irnuc.dask.correct_files({inputs[:1]!r}, {str(out)!r}, workers=1)"
    bare = tmp_path / "bare.py"
    bare.write_text(f"import irnuc.dask\nrows = {call}\nprint(rows[0]['status'])\n")
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, str(bare)], capture_output=True, text=True, timeout=60)
    assert time.monotonic() - t0 < 30, "waited for a worker that cannot start"
    assert r.returncode != 0
    assert f"{bare}, line 2: correct_files starts worker processes" in r.stderr, r.stderr
    assert 'if __name__ == "__main__":' in r.stderr
    assert not out.exists(), "nothing is made before the refusal"
    # The same call under the guard (either spelling) runs.
    guarded = tmp_path / "guarded.py"
    guarded.write_text(f"import irnuc.dask\nif '__main__' == __name__:\n    rows = {call}\n"
                       f"    print(rows[0]['status'])\n")
    r = subprocess.run([sys.executable, str(guarded)], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "done", r.stdout
