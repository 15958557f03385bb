// SPDX-License-Identifier: Apache-2.0
// The GStreamer element `irnuc`: scene-based NUC of video/x-raw GRAY8/GRAY16_LE frames with any
// registered method, its parameters as properties, and a filter state that survives a restart.
#include <glib/gstdio.h>
#include <gst/gst.h>
#include <gst/video/gstvideofilter.h>
#include <gst/video/video.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "irnuc/corrector.hpp"
#include "irnuc/error.hpp"
#include "irnuc/io.hpp"
#include "irnuc/memory_budget.hpp"
#include "irnuc/number_text.hpp"
#include "irnuc/pipeline/run_request.hpp"
#include "method_properties.hpp"

GST_DEBUG_CATEGORY_STATIC(irnuc_debug);
#define GST_CAT_DEFAULT irnuc_debug

/**
 * SECTION:element-irnuc
 * @title: irnuc
 *
 * Scene-based nonuniformity correction of an infrared video, frame by frame, with any method of
 * the irnuc library (`method`, default the Kalman filter of Sobarzo & Torres with the robust
 * gate) and each method parameter as a property. GRAY8 and GRAY16_LE in and out: the corrected
 * values are rounded and clamped to the input's range, after the `display` stretch (the CLI's
 * --display). `state-location` keeps the learnt filter across runs; the `save-state` action
 * signal writes it at any time; `stats-interval` posts `irnuc-stats` element messages.
 *
 * ## Example pipeline
 * |[
 * gst-launch-1.0 filesrc location=car.avi ! decodebin ! videoconvert ! \
 *     video/x-raw,format=GRAY8 ! irnuc method=kalman ! videoconvert ! \
 *     avenc_mpeg4 pass=quant quantizer=2 ! avimux ! filesink location=car-nuc.avi
 * ]| decodes a video (gstreamer1.0-plugins-good demuxes AVI and MP4, gstreamer1.0-libav
 * decodes and encodes), corrects its luma, stretches it for display (`display`, unset: auto
 * for GRAY8) and encodes it again. avimux, or avenc_ffv1 into matroskamux: avenc_mpeg4 into
 * matroskamux loses the timestamps.
 */

namespace {

// The parameter properties, in id order from PROP_FIRST_PARAM (method_properties.hpp).
std::vector<irnuc_gst::ParamProp>& param_props() {
  static std::vector<irnuc_gst::ParamProp> v;
  return v;
}

// The `method` property's enum type, one value per registered method in registry order (value
// = index, nick = the method's name, name = its summary), so gst-inspect lists the methods and
// a misspelt one is refused when the property is set. GLib keeps the table for the process.
GType method_enum_type() {
  static const GType type = [] {
    static std::vector<std::string> texts;
    static std::vector<GEnumValue> values;
    const auto& ms = irnuc::methods();
    for (const auto& m : ms) {
      texts.push_back(m.summary.empty() ? m.name : m.summary);
      texts.push_back(m.name);
    }
    for (std::size_t i = 0; i < ms.size(); ++i)
      values.push_back({static_cast<gint>(i), texts[2 * i].c_str(), texts[2 * i + 1].c_str()});
    values.push_back({0, nullptr, nullptr});
    return g_enum_register_static("GstIrnucMethod", values.data());
  }();
  return type;
}

gint method_index(const std::string& name) {
  const auto& ms = irnuc::methods();
  for (std::size_t i = 0; i < ms.size(); ++i)
    if (ms[i].name == name) return static_cast<gint>(i);
  return 0;
}

enum : guint {
  PROP_0,
  PROP_METHOD,
  PROP_STATE_LOCATION,
  PROP_STATS_INTERVAL,
  PROP_DISPLAY,
  PROP_MAX_MEMORY,
  PROP_FIRST_PARAM
};

// Everything the element owns; `mu` guards the properties and the corrector against the
// streaming thread, property setters and the save-state signal.
struct Private {
  std::mutex mu;
  std::string method = irnuc::default_method_name();
  std::string state_location;
  guint stats_interval = 0;
  std::string display_text;              // "" = the CLI's default for the format (make_mapper)
  std::string max_memory_text = "auto";  // the memory budget (irnuc/memory_budget.hpp)
  irnuc::DisplayStretch display;         // parsed from display_text when the element starts
  std::map<std::string, double> values;  // every parameter's current property value
  std::set<std::string> given;           // the ones set explicitly (passed to the method)
  std::set<std::string> live_changed;    // live parameters set while running, for the next frame
  std::unique_ptr<irnuc::Corrector> corrector;
  irnuc::Frame<float> out;
  std::unique_ptr<irnuc::DisplayMapper> mapper;  // null: the values pass unstretched
  std::vector<float> stretched;
  GstVideoFormat format = GST_VIDEO_FORMAT_UNKNOWN;
  std::unique_ptr<irnuc::ResolvedRun> pending;  // resolved at start, used by the first negotiation
};

}  // namespace

G_BEGIN_DECLS
#define GST_TYPE_IRNUC (gst_irnuc_get_type())
G_DECLARE_FINAL_TYPE(GstIrnuc, gst_irnuc, GST, IRNUC, GstVideoFilter)
G_END_DECLS

struct _GstIrnuc {
  GstVideoFilter parent;
  Private* p;
};

G_DEFINE_TYPE(GstIrnuc, gst_irnuc, GST_TYPE_VIDEO_FILTER)

enum { SIGNAL_SAVE_STATE, N_SIGNALS };
static guint irnuc_signals[N_SIGNALS];

namespace {

// What the properties ask for: the method, the parameters set explicitly (one set to "auto" is
// named but not passed) and the state file `state` ("" = none). The resolver refuses another
// method's parameter set explicitly, as the CLI refuses a flag the method lacks.
irnuc::RunRequest request_for(const Private& p, const std::string& state = "") {
  irnuc::RunRequest r;
  r.method = p.method;
  r.method_given = true;
  for (const auto& name : p.given) {
    const double v = p.values.at(name);
    if (v == -1.0)
      r.defaulted.push_back(name);  // "auto"
    else
      r.params[name] = v;
  }
  r.state_in = state;
  r.calibration_start = false;
  r.wording.param = [](const std::string& n) { return "property '" + n + "'"; };
  r.wording.method = "the element runs";
  r.wording.input = "the stream";
  return r;
}

// The display stretch for a negotiated format. Unset, it is the CLI's default for the same
// output: GRAY8 is what `irnuc correct -o x.mp4` encodes as 8-bit video, stretched (auto);
// GRAY16_LE keeps the numbers, as the CLI's 16-bit outputs do (none).
std::unique_ptr<irnuc::DisplayMapper> make_mapper(const irnuc::DisplayStretch& s,
                                                  GstVideoFormat format) {
  irnuc::DisplayStretch d = s;
  if (d.mode == irnuc::DisplayStretch::Mode::preset)
    d.mode = format == GST_VIDEO_FORMAT_GRAY8 ? irnuc::DisplayStretch::Mode::agc
                                              : irnuc::DisplayStretch::Mode::none;
  if (d.mode == irnuc::DisplayStretch::Mode::none) return nullptr;
  return std::make_unique<irnuc::DisplayMapper>(d,
                                                format == GST_VIDEO_FORMAT_GRAY8 ? 255.0 : 65535.0);
}

// At end of stream a state that cannot be saved is an error (gst-launch exits non-zero: the
// learnt pattern would be lost without notice); the save-state signal mid-stream only warns,
// as the stream goes on and the next save may succeed. Returns false when the save failed.
bool save_state_locked(GstIrnuc* self, Private& p, bool at_eos) {
  if (p.state_location.empty() || !p.corrector) return true;
  try {
    irnuc::save_state_file(p.state_location, p.corrector->save_state());
    GST_INFO_OBJECT(self, "saved the filter state to %s", p.state_location.c_str());
    return true;
  } catch (const std::exception& e) {
    if (at_eos)
      GST_ELEMENT_ERROR(self, RESOURCE, WRITE, ("irnuc: cannot save the state at end of stream"),
                        ("%s", e.what()));
    else
      GST_ELEMENT_WARNING(self, RESOURCE, WRITE, ("irnuc: cannot save the state"),
                          ("%s", e.what()));
    return false;
  }
}

void post_stats(GstIrnuc* self, const irnuc::Corrector& c) {
  const irnuc::Diagnostics d = c.diagnostics();
  GstStructure* s =
      gst_structure_new("irnuc-stats", "frame", G_TYPE_INT64, static_cast<gint64>(c.frames()),
                        "method", G_TYPE_STRING, c.name().c_str(), nullptr);
  // The diagnostics the method declares (irnuc::MethodInfo::diagnostics), by their kebab-case
  // names; the element has no probe pixel, so the probe-only ones are left out.
  for (const auto& spec : irnuc::reported_diagnostics(irnuc::method(c.name()), false)) {
    const std::string name(spec.name);
    gst_structure_set(s, name.c_str(), G_TYPE_DOUBLE, d.get(spec.name), nullptr);
  }
  gst_element_post_message(GST_ELEMENT(self), gst_message_new_element(GST_OBJECT(self), s));
}

}  // namespace

static void gst_irnuc_save_state(GstIrnuc* self) {
  std::lock_guard<std::mutex> l(self->p->mu);
  save_state_locked(self, *self->p, false);
}

static void gst_irnuc_set_property(GObject* obj, guint id, const GValue* value, GParamSpec* ps) {
  GstIrnuc* self = GST_IRNUC(obj);
  Private& p = *self->p;
  std::lock_guard<std::mutex> l(p.mu);
  switch (id) {
    case PROP_METHOD: {
      const auto& ms = irnuc::methods();
      const gint i = g_value_get_enum(value);
      p.method = i >= 0 && static_cast<std::size_t>(i) < ms.size() ? ms[i].name
                                                                   : irnuc::default_method_name();
      return;
    }
    case PROP_STATE_LOCATION: {
      const char* s = g_value_get_string(value);
      p.state_location = s ? s : "";
      return;
    }
    case PROP_STATS_INTERVAL: p.stats_interval = g_value_get_uint(value); return;
    case PROP_DISPLAY: {
      const char* s = g_value_get_string(value);
      p.display_text = s ? s : "";
      return;
    }
    case PROP_MAX_MEMORY: {
      const char* s = g_value_get_string(value);
      p.max_memory_text = s && *s ? s : "auto";
      return;
    }
    default: break;
  }
  if (id >= PROP_FIRST_PARAM && id - PROP_FIRST_PARAM < param_props().size()) {
    const irnuc_gst::ParamProp& pp = param_props()[id - PROP_FIRST_PARAM];
    const double v = irnuc_gst::param_value(pp, value);
    if (pp.live && p.corrector && (!p.given.count(pp.name) || p.values[pp.name] != v))
      p.live_changed.insert(pp.name);
    p.values[pp.name] = v;
    p.given.insert(pp.name);
    return;
  }
  G_OBJECT_WARN_INVALID_PROPERTY_ID(obj, id, ps);
}

static void gst_irnuc_get_property(GObject* obj, guint id, GValue* value, GParamSpec* ps) {
  GstIrnuc* self = GST_IRNUC(obj);
  Private& p = *self->p;
  std::lock_guard<std::mutex> l(p.mu);
  switch (id) {
    case PROP_METHOD: g_value_set_enum(value, method_index(p.method)); return;
    case PROP_STATE_LOCATION: g_value_set_string(value, p.state_location.c_str()); return;
    case PROP_STATS_INTERVAL: g_value_set_uint(value, p.stats_interval); return;
    case PROP_DISPLAY: g_value_set_string(value, p.display_text.c_str()); return;
    case PROP_MAX_MEMORY: g_value_set_string(value, p.max_memory_text.c_str()); return;
    default: break;
  }
  if (id >= PROP_FIRST_PARAM && id - PROP_FIRST_PARAM < param_props().size()) {
    const irnuc_gst::ParamProp& pp = param_props()[id - PROP_FIRST_PARAM];
    irnuc_gst::set_param_value(pp, p.values[pp.name], value);
    return;
  }
  G_OBJECT_WARN_INVALID_PROPERTY_ID(obj, id, ps);
}

// Runs a configuration step: a bad state file or stream (DataError) fails as a read error, any
// other refusal (method, parameter) as a settings error, both naming the cause.
template <class F>
static gboolean configure(GstIrnuc* self, F&& f) {
  try {
    f();
  } catch (const irnuc::DataError& e) {
    GST_ELEMENT_ERROR(self, RESOURCE, READ, ("irnuc: %s", e.what()), (nullptr));
    return FALSE;
  } catch (const std::exception& e) {
    GST_ELEMENT_ERROR(self, LIBRARY, SETTINGS, ("irnuc: %s", e.what()), (nullptr));
    return FALSE;
  }
  return TRUE;
}

// Builds (or keeps) the corrector for the negotiated shape: a resolution change restarts the
// filter with a warning; an unknown method, a bad parameter or a refused state fails here.
static gboolean gst_irnuc_set_info(GstVideoFilter* filter, GstCaps*, GstVideoInfo* in_info,
                                   GstCaps*, GstVideoInfo*) {
  GstIrnuc* self = GST_IRNUC(filter);
  Private& p = *self->p;
  std::lock_guard<std::mutex> l(p.mu);
  const int w = GST_VIDEO_INFO_WIDTH(in_info), h = GST_VIDEO_INFO_HEIGHT(in_info);
  const GstVideoFormat format = GST_VIDEO_INFO_FORMAT(in_info);
  // A new format or size starts the stretch afresh (its AGC limits are of the old frames).
  if (format != p.format || !p.corrector || p.corrector->width() != w || p.corrector->height() != h)
    p.mapper = make_mapper(p.display, format);
  p.format = format;
  if (p.corrector && p.corrector->width() == w && p.corrector->height() == h) return TRUE;
  if (p.corrector) {
    const std::string msg = "resolution changed from " + std::to_string(p.corrector->width()) +
                            "x" + std::to_string(p.corrector->height()) + " to " +
                            std::to_string(w) + "x" + std::to_string(h) +
                            ": the irnuc filter restarts";
    GST_ELEMENT_WARNING(self, STREAM, FORMAT, ("%s", msg.c_str()), (nullptr));
    p.corrector.reset();
  }
  return configure(self, [&] {
    // The run resolved at start, on the first negotiation only (a later size change starts
    // afresh).
    std::unique_ptr<irnuc::ResolvedRun> run = std::move(p.pending);
    if (!run) run = std::make_unique<irnuc::ResolvedRun>(irnuc::resolve_run(request_for(p)));
    if (run->method->needs_calibration)
      throw irnuc::InvalidArgument(run->method->name +
                                   ": needs a calibration, which the element cannot take");
    // Before anything of the negotiated size is allocated: the method's declared bytes, the
    // float output frame and the display stretch's.
    irnuc::MemoryNeed need;
    need.add("method " + run->method->name, run->method->working_bytes(w, h, run->params));
    need.add("output frames", static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h) * 8);
    check_memory_budget(need, irnuc::parse_byte_size(p.max_memory_text), "the stream", w, h);
    p.corrector = run->make_corrector(w, h);
    if (run->state)
      GST_INFO_OBJECT(self, "continuing from %s (%lld frames seen)", run->state_path.c_str(),
                      run->frames_seen());
    p.live_changed.clear();  // the new corrector was made with the current values
    p.out = irnuc::Frame<float>(w, h);
  });
}

// The corrected frame (stretched first when a display is set), rounded and clamped as the CLI's
// writers store it.
template <class T>
static void write_out(Private& p, GstVideoFrame* out) {
  const int w = p.out.width(), h = p.out.height();
  const float* data = p.out.data();
  if (p.mapper) {
    const irnuc::AnyConstView v =
        p.mapper->apply(irnuc::AnyConstView(irnuc::PixelType::f32, data, w, h, w), p.stretched);
    data = static_cast<const float*>(v.data);
  }
  auto* base = static_cast<guint8*>(GST_VIDEO_FRAME_PLANE_DATA(out, 0));
  const int stride = GST_VIDEO_FRAME_PLANE_STRIDE(out, 0);
  for (int y = 0; y < h; ++y) {
    T* o = reinterpret_cast<T*>(base + static_cast<std::ptrdiff_t>(y) * stride);
    const float* r = data + static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) o[x] = irnuc::round_sample<T>(r[x]);
  }
}

// Live parameters (threads) set while running: the corrector continues from its own state with
// the new values (restore_corrector lets the shared parameters differ), so the next frame runs
// with them and the output continues as it would have. A value the method refuses, or a
// parameter it does not take, is a warning and changes nothing. O(W·H) copies, once per change.
// (Only the shared parameters are live: a restore keeps every other one from the state.)
static void apply_live_params(GstIrnuc* self, Private& p) {
  const irnuc::MethodInfo& m = irnuc::method(p.corrector->name());
  irnuc::ParamMap changes;
  for (const auto& name : p.live_changed) {
    const bool takes = std::any_of(m.params.begin(), m.params.end(),
                                   [&](const irnuc::ParamSpec& s) { return s.name == name; });
    if (takes) {
      changes[name] = p.values.at(name);
    } else {
      const std::string msg = m.name + " has no parameter " + name + ": the change is ignored";
      GST_ELEMENT_WARNING(self, LIBRARY, SETTINGS, ("irnuc: %s", msg.c_str()), (nullptr));
    }
  }
  p.live_changed.clear();
  if (changes.empty()) return;
  try {
    m.resolve(changes);
    p.corrector = irnuc::restore_corrector(p.corrector->save_state(), changes);
    GST_INFO_OBJECT(self, "live parameters applied from frame %lld", p.corrector->frames());
  } catch (const std::exception& e) {
    GST_ELEMENT_WARNING(self, LIBRARY, SETTINGS,
                        ("irnuc: a parameter change while playing was refused: %s", e.what()),
                        (nullptr));
    // The properties read back what the corrector runs with.
    const irnuc::ParamMap in_use = p.corrector->effective_params();
    for (const auto& kv : changes)
      if (auto v = irnuc::find_param(in_use, kv.first)) p.values[kv.first] = *v;
  }
}

// Controlled properties (GST_PARAM_CONTROLLABLE: the live parameters, stats-interval) take
// their control sources' values at the buffer's stream time, before the frame is corrected.
static void gst_irnuc_before_transform(GstBaseTransform* trans, GstBuffer* buf) {
  const GstClockTime t =
      gst_segment_to_stream_time(&trans->segment, GST_FORMAT_TIME, GST_BUFFER_PTS(buf));
  if (GST_CLOCK_TIME_IS_VALID(t)) gst_object_sync_values(GST_OBJECT(trans), t);
}

static GstFlowReturn gst_irnuc_transform_frame(GstVideoFilter* filter, GstVideoFrame* in,
                                               GstVideoFrame* out) {
  GstIrnuc* self = GST_IRNUC(filter);
  Private& p = *self->p;
  std::lock_guard<std::mutex> l(p.mu);
  if (!p.corrector) return GST_FLOW_NOT_NEGOTIATED;
  if (!p.live_changed.empty()) apply_live_params(self, p);
  const int w = GST_VIDEO_FRAME_WIDTH(in), h = GST_VIDEO_FRAME_HEIGHT(in);
  const int stride = GST_VIDEO_FRAME_PLANE_STRIDE(in, 0);
  const void* data = GST_VIDEO_FRAME_PLANE_DATA(in, 0);
  try {
    if (p.format == GST_VIDEO_FORMAT_GRAY8) {
      p.corrector->process(
          irnuc::ConstView<std::uint8_t>(static_cast<const std::uint8_t*>(data), w, h, stride),
          p.out.view());
      write_out<std::uint8_t>(p, out);
    } else {
      if (stride % 2)
        throw irnuc::DataError("GRAY16_LE rows at an odd stride of " + std::to_string(stride));
      p.corrector->process(irnuc::ConstView<std::uint16_t>(static_cast<const std::uint16_t*>(data),
                                                           w, h, stride / 2),
                           p.out.view());
      write_out<std::uint16_t>(p, out);
    }
  } catch (const std::exception& e) {
    GST_ELEMENT_ERROR(self, STREAM, FAILED, ("irnuc: %s", e.what()), (nullptr));
    return GST_FLOW_ERROR;
  }
  if (p.stats_interval > 0 && p.corrector->frames() % p.stats_interval == 0)
    post_stats(self, *p.corrector);
  return GST_FLOW_OK;
}

static gboolean gst_irnuc_sink_event(GstBaseTransform* trans, GstEvent* event) {
  if (GST_EVENT_TYPE(event) == GST_EVENT_EOS) {
    GstIrnuc* self = GST_IRNUC(trans);
    std::lock_guard<std::mutex> l(self->p->mu);
    if (!save_state_locked(self, *self->p, true)) {
      gst_event_unref(event);
      return FALSE;
    }
  }
  return GST_BASE_TRANSFORM_CLASS(gst_irnuc_parent_class)->sink_event(trans, event);
}

// The method and its parameters are checked when the element starts, so a bad one fails the
// state change at once with a message naming it (set_info checks again at negotiation).
static gboolean gst_irnuc_start(GstBaseTransform* trans) {
  GstIrnuc* self = GST_IRNUC(trans);
  Private& p = *self->p;
  std::lock_guard<std::mutex> l(p.mu);
  return configure(self, [&] {
    p.display =
        p.display_text.empty() ? irnuc::DisplayStretch{} : irnuc::parse_display(p.display_text);
    irnuc::parse_byte_size(p.max_memory_text);
    p.pending.reset();
    const std::string& path = p.state_location;
    if (!path.empty()) {
      // The state is saved at end of stream, maybe hours later: a folder it cannot be saved
      // into fails now, not after the whole stream was learnt.
      gchar* dir = g_path_get_dirname(path.c_str());
      const std::string folder = dir;
      g_free(dir);
      if (!g_file_test(folder.c_str(), G_FILE_TEST_IS_DIR))
        throw irnuc::InvalidArgument(
            "cannot save the state there: the folder '" + folder + "' does not exist", {path});
      if (g_file_test(path.c_str(), G_FILE_TEST_IS_DIR))
        throw irnuc::InvalidArgument("is a folder, not a state file", {path});
      if (g_access(folder.c_str(), W_OK) != 0)
        throw irnuc::InvalidArgument(
            "cannot save the state there: the folder '" + folder + "' is not writable", {path});
    }
    const bool load = !path.empty() && g_file_test(path.c_str(), G_FILE_TEST_EXISTS);
    auto run = std::make_unique<irnuc::ResolvedRun>(
        irnuc::resolve_run(request_for(p, load ? path : std::string())));
    if (run->method->needs_calibration)
      throw irnuc::InvalidArgument(run->method->name +
                                   ": needs a calibration, which the element cannot take");
    if (run->state) p.pending = std::move(run);
  });
}

static gboolean gst_irnuc_stop(GstBaseTransform* trans) {
  GstIrnuc* self = GST_IRNUC(trans);
  std::lock_guard<std::mutex> l(self->p->mu);
  self->p->corrector.reset();
  self->p->mapper.reset();
  self->p->format = GST_VIDEO_FORMAT_UNKNOWN;
  self->p->pending.reset();
  self->p->live_changed.clear();
  return TRUE;
}

static void gst_irnuc_finalize(GObject* obj) {
  delete GST_IRNUC(obj)->p;
  G_OBJECT_CLASS(gst_irnuc_parent_class)->finalize(obj);
}

static void gst_irnuc_init(GstIrnuc* self) {
  self->p = new Private();
  // Every parameter property starts at its default (the first method's, in registry order).
  for (const auto& pp : param_props()) self->p->values[pp.name] = pp.default_value;
}

static void gst_irnuc_class_init(GstIrnucClass* klass) {
  GObjectClass* gobject = G_OBJECT_CLASS(klass);
  GstElementClass* element = GST_ELEMENT_CLASS(klass);
  GstBaseTransformClass* trans = GST_BASE_TRANSFORM_CLASS(klass);
  GstVideoFilterClass* video = GST_VIDEO_FILTER_CLASS(klass);
  gobject->set_property = GST_DEBUG_FUNCPTR(gst_irnuc_set_property);
  gobject->get_property = GST_DEBUG_FUNCPTR(gst_irnuc_get_property);
  gobject->finalize = GST_DEBUG_FUNCPTR(gst_irnuc_finalize);

  g_object_class_install_property(
      gobject, PROP_METHOD,
      g_param_spec_enum("method", "Method", "NUC method (irnuc methods describes each)",
                        method_enum_type(), method_index(irnuc::default_method_name()),
                        static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS)));
  gst_type_mark_as_plugin_api(method_enum_type(), static_cast<GstPluginAPIFlags>(0));
  g_object_class_install_property(
      gobject, PROP_STATE_LOCATION,
      g_param_spec_string(
          "state-location", "State location",
          "filter state file (.irnuc): loaded when the stream starts if it exists (same method, "
          "shape and parameters), saved at end of stream and on the save-state signal",
          nullptr, static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject, PROP_DISPLAY,
      g_param_spec_string(
          "display", "Display stretch",
          "display stretch of the output, as irnuc correct --display: auto (percentile AGC: "
          "0.5 %..99.5 % smoothed over ~30 frames), fixed:LO:HI (DN), or none; unset: auto for "
          "GRAY8 (as the CLI's 8-bit video), none for GRAY16_LE",
          nullptr, static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject, PROP_MAX_MEMORY,
      g_param_spec_string(
          "max-memory", "Memory budget",
          "memory budget, as irnuc correct --max-memory (e.g. 4G, 512M): caps whose frame size "
          "would make the method and the element need more fail negotiation with a message "
          "saying what they need; auto: half the memory available",
          "auto", static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject, PROP_STATS_INTERVAL,
      g_param_spec_uint(
          "stats-interval", "Stats interval",
          "post an irnuc-stats element message (frame, method and the "
          "diagnostics the method declares: `irnuc methods`) every N frames; "
          "0 = never",
          0, G_MAXUINT, 0,
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                   GST_PARAM_MUTABLE_PLAYING | GST_PARAM_CONTROLLABLE)));

  // One property per parameter name, generated from the methods' tables: same names, ranges
  // and help as `irnuc methods`, per method where methods that share a name differ.
  param_props() = irnuc_gst::install_param_properties(gobject, PROP_FIRST_PARAM);

  irnuc_signals[SIGNAL_SAVE_STATE] =
      g_signal_new_class_handler("save-state", G_TYPE_FROM_CLASS(klass),
                                 static_cast<GSignalFlags>(G_SIGNAL_RUN_LAST | G_SIGNAL_ACTION),
                                 G_CALLBACK(GST_DEBUG_FUNCPTR(gst_irnuc_save_state)), nullptr,
                                 nullptr, nullptr, G_TYPE_NONE, 0);

  gst_element_class_set_static_metadata(
      element, "Infrared nonuniformity correction", "Filter/Effect/Video",
      "Scene-based nonuniformity correction of infrared video (Kalman filter of Sobarzo & "
      "Torres and rivals), frame by frame",
      "irnuc project");
  GstCaps* caps = gst_caps_from_string(
      "video/x-raw, format=(string){ GRAY16_LE, GRAY8 }, "
      "width=(int)[1, 1048576], height=(int)[1, 1048576], "
      "framerate=(fraction)[0/1, 2147483647/1]");
  gst_element_class_add_pad_template(
      element, gst_pad_template_new("sink", GST_PAD_SINK, GST_PAD_ALWAYS, caps));
  gst_element_class_add_pad_template(
      element, gst_pad_template_new("src", GST_PAD_SRC, GST_PAD_ALWAYS, caps));
  gst_caps_unref(caps);
  trans->sink_event = GST_DEBUG_FUNCPTR(gst_irnuc_sink_event);
  trans->before_transform = GST_DEBUG_FUNCPTR(gst_irnuc_before_transform);
  trans->start = GST_DEBUG_FUNCPTR(gst_irnuc_start);
  trans->stop = GST_DEBUG_FUNCPTR(gst_irnuc_stop);
  video->set_info = GST_DEBUG_FUNCPTR(gst_irnuc_set_info);
  video->transform_frame = GST_DEBUG_FUNCPTR(gst_irnuc_transform_frame);
}

static gboolean plugin_init(GstPlugin* plugin) {
  GST_DEBUG_CATEGORY_INIT(irnuc_debug, "irnuc", 0, "irnuc nonuniformity correction");
  return gst_element_register(plugin, "irnuc", GST_RANK_NONE, GST_TYPE_IRNUC);
}

#define PACKAGE "irnuc"
GST_PLUGIN_DEFINE(GST_VERSION_MAJOR, GST_VERSION_MINOR, irnuc,
                  "Scene-based nonuniformity correction for infrared video", plugin_init,
                  IRNUC_VERSION, "Apache 2.0", "irnuc", "https://github.com/irnuc/irnuc")
