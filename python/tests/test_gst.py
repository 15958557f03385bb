# SPDX-License-Identifier: Apache-2.0
"""The GStreamer element from Python (GObject introspection): the save-state action signal
writes a state that irnuc.Corrector.load continues from, and stats-interval posts messages.
Skipped without python3-gi / gir1.2-gstreamer-1.0 or without the built plugin."""
import os
import pathlib
import subprocess

import numpy as np
import pytest

import irnuc

gi = pytest.importorskip("gi")
try:
    gi.require_version("Gst", "1.0")
    from gi.repository import Gst  # noqa: E402
except (ValueError, ImportError):
    pytest.skip("GStreamer introspection (gir1.2-gstreamer-1.0) is not installed",
                allow_module_level=True)

PLUGIN_DIR = pathlib.Path(irnuc.__file__).resolve().parent.parent.parent / "gst"


@pytest.fixture(scope="module")
def gst(tmp_path_factory):
    if not (PLUGIN_DIR / "libgstirnuc.so").exists():
        pytest.skip(f"the GStreamer element was not built ({PLUGIN_DIR})")
    os.environ["GST_PLUGIN_PATH"] = str(PLUGIN_DIR)
    os.environ["GST_REGISTRY"] = str(tmp_path_factory.mktemp("gst") / "registry.bin")
    Gst.init(None)
    return Gst


def test_save_state_signal_and_stats(gst, tmp_path):
    w, h, n = 32, 24, 20
    rng = np.random.default_rng(5)
    frames = [np.clip(3000 + 200 * np.sin((np.arange(w)[None, :] + k) / 3.0)
                      + rng.normal(0, 20, (h, w)), 0, 65535).astype(np.uint16) for k in range(n)]
    state = tmp_path / "s.irnuc"
    pipe = gst.parse_launch(
        f"appsrc name=src format=time caps=video/x-raw,format=GRAY16_LE,width={w},height={h},"
        f"framerate=30/1 ! irnuc name=nuc method=kalman stats-interval=5 "
        f"state-location={state} ! appsink name=sink sync=false emit-signals=false max-buffers=100")
    src, nuc, sink = (pipe.get_by_name(x) for x in ("src", "nuc", "sink"))
    pipe.set_state(gst.State.PLAYING)
    outs = []
    for k, f in enumerate(frames):
        buf = gst.Buffer.new_wrapped(f.tobytes())
        buf.pts = k * gst.SECOND // 30
        assert src.emit("push-buffer", buf) == gst.FlowReturn.OK
        sample = sink.emit("pull-sample")
        ok, info = sample.get_buffer().map(gst.MapFlags.READ)
        outs.append(np.frombuffer(info.data, np.uint16).reshape(h, w).copy())
        sample.get_buffer().unmap(info)
    nuc.emit("save-state")  # mid-stream, before any EOS
    assert state.exists()
    resumed = irnuc.Corrector.load(state)
    assert resumed.frames == n and resumed.method == "kalman"
    # The element's output is the library's, rounded half away from zero (as the CLI's
    # --out-dtype u16; np.round would round half to even) and clamped to u16.
    ref = irnuc.Corrector("kalman")
    for f, o in zip(frames, outs):
        x = ref.process(f).astype(np.float32)
        exp = np.clip(np.floor(x + np.float32(0.5)), 0, 65535).astype(np.uint16)
        np.testing.assert_array_equal(o, exp)
    bus = pipe.get_bus()
    stats = []
    while True:
        msg = bus.pop_filtered(gst.MessageType.ELEMENT)
        if msg is None:
            break
        s = msg.get_structure()
        if s.get_name() == "irnuc-stats":
            stats.append((s.get_value("frame"), s.get_value("mean-p-gain")))
    pipe.set_state(gst.State.NULL)
    assert [f for f, _ in stats] == [5, 10, 15, 20]
    assert all(p > 0 for _, p in stats)


def saved_threads(cli, state):
    # The threads the state was saved with, from `irnuc info`'s params line (Corrector.load
    # would apply its own threads).
    out = subprocess.run([cli, "info", str(state)], capture_output=True, text=True, check=True)
    line = next(x for x in out.stdout.splitlines() if x.startswith("params:"))
    return int(dict(kv.split("=") for kv in line.split()[1:])["threads"])


def test_threads_change_while_playing_applies_at_the_next_frame(gst, cli, tmp_path):
    # threads is live (shared by every method that has it): set while PLAYING, the element
    # continues from the corrector's own state with the new value, so the saved state says it
    # and the output stays the library's frame for frame.
    w, h, n = 32, 24, 12
    rng = np.random.default_rng(7)
    frames = [np.clip(3000 + 200 * np.cos((np.arange(w)[None, :] - k) / 4.0)
                      + rng.normal(0, 20, (h, w)), 0, 65535).astype(np.uint16) for k in range(n)]
    state = tmp_path / "s.irnuc"
    pipe = gst.parse_launch(
        f"appsrc name=src format=time caps=video/x-raw,format=GRAY16_LE,width={w},height={h},"
        f"framerate=30/1 ! irnuc name=nuc method=kalman threads=1 state-location={state} ! "
        f"appsink name=sink sync=false emit-signals=false max-buffers=100")
    src, nuc, sink = (pipe.get_by_name(x) for x in ("src", "nuc", "sink"))
    pipe.set_state(gst.State.PLAYING)
    outs, threads_saved = [], []
    for k, f in enumerate(frames):
        if k == n // 2:
            nuc.set_property("threads", 2)
        buf = gst.Buffer.new_wrapped(f.tobytes())
        buf.pts = k * gst.SECOND // 30
        assert src.emit("push-buffer", buf) == gst.FlowReturn.OK
        sample = sink.emit("pull-sample")
        ok, info = sample.get_buffer().map(gst.MapFlags.READ)
        outs.append(np.frombuffer(info.data, np.uint16).reshape(h, w).copy())
        sample.get_buffer().unmap(info)
        if k in (n // 2 - 1, n - 1):
            nuc.emit("save-state")
            threads_saved.append(saved_threads(cli, state))
    pipe.set_state(gst.State.NULL)
    assert threads_saved == [1, 2]
    ref = irnuc.Corrector("kalman")
    for f, o in zip(frames, outs):
        x = ref.process(f).astype(np.float32)
        np.testing.assert_array_equal(o, np.clip(np.floor(x + np.float32(0.5)), 0, 65535))


def test_parameter_properties_carry_the_tables_ranges_and_flags(gst):
    # Each property's GLib range is the union of the methods' ranges (plus -1 for "auto"), its
    # blurb each method's help; only the live ones (threads) and stats-interval are controllable.
    nuc = gst.ElementFactory.make("irnuc", None)
    props = {p.name: p for p in nuc.list_properties()}
    specs = {}
    for m in irnuc.methods():
        for p in m["params"]:
            specs.setdefault(p["flag"][2:], []).append((m["name"], p))
    for name, owners in specs.items():
        ps = props[name]
        for method, p in owners:
            assert method in ps.blurb and p["help"] in ps.blurb, (name, method)
        controllable = bool(ps.flags & gst.PARAM_CONTROLLABLE)
        assert controllable == (name == "threads"), name
        assert bool(ps.flags & gst.PARAM_MUTABLE_READY), name
        if owners[0][1]["kind"] != "boolean":
            lo = min(p["min"] for _, p in owners)
            hi = max(p["max"] for _, p in owners)
            if any(p["default"] is None for _, p in owners):
                lo = min(lo, -1)
            assert (ps.minimum, ps.maximum) == (lo, hi), name
    beta = props["beta"].blurb
    assert "kalman-mr: Gauss-Markov memory" in beta and "kalman, " in beta
    assert props["stats-interval"].flags & gst.PARAM_CONTROLLABLE
    assert not props["method"].flags & gst.PARAM_CONTROLLABLE
