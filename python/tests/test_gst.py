# SPDX-License-Identifier: Apache-2.0
"""The GStreamer element from Python (GObject introspection): the save-state action signal
writes a state that irnuc.Corrector.load continues from, and stats-interval posts messages.
Skipped without python3-gi / gir1.2-gstreamer-1.0 or without the built plugin."""
import os
import pathlib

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
