// SPDX-License-Identifier: Apache-2.0
// irnuc.Corrector and irnuc.correct(): the registry's methods over NumPy frames, GIL released.
#include "irnuc/corrector.hpp"

#include <cmath>
#include <limits>
#include <mutex>
#include <optional>

#include "bindings.hpp"
#include "irnuc/error.hpp"
#include "irnuc/io.hpp"
#include "irnuc/pipeline.hpp"
#include "irnuc/two_point.hpp"
#include "numpy_frames.hpp"

namespace irnuc::python {

namespace {

Calibration calibration_from(py::handle obj) {
  if (is_path(obj)) return load_calibration(path_str(obj));
  py::sequence seq;
  if (!py::isinstance<py::sequence>(obj) || py::len(obj) != 2)
    throw py::value_error(
        "calibration must be a (gain, offset) pair of 2-D arrays or the path "
        "of a file from `irnuc calibrate`");
  seq = py::reinterpret_borrow<py::sequence>(obj);
  FrameStack g(seq[0], "calibration gain", true, false),
      o(seq[1], "calibration offset", true, false);
  if (g.width() != o.width() || g.height() != o.height())
    throw py::value_error("calibration gain and offset have different shapes");
  Calibration c{Frame<float>(g.width(), g.height()), Frame<float>(o.width(), o.height())};
  to_float(g.frame(0), c.gain.view());
  to_float(o.frame(0), c.offset.view());
  return c;
}

// A mask from a 2-D array (any dtype, nonzero or NaN = bad) or a map file (bad_pixel_io's
// formats: PNG, PGM, TIFF, npy).
Frame<std::uint8_t> mask_from(py::handle obj) {
  py::object arr;
  if (is_path(obj)) return read_bad_pixel_map(path_str(obj));
  arr = py::module_::import("numpy").attr("asarray")(obj);
  if (arr.attr("ndim").cast<int>() != 2)
    throw py::value_error("bad_pixels must be a 2-D (height, width) mask, got shape " +
                          py::repr(arr.attr("shape")).cast<std::string>());
  auto nz = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(
      arr.attr("__ne__")(0));
  if (!nz) throw py::value_error("bad_pixels: not a numeric mask");
  const int h = static_cast<int>(nz.shape(0)), w = static_cast<int>(nz.shape(1));
  if (w < 1 || h < 1) throw py::value_error("bad_pixels: empty mask");
  Frame<std::uint8_t> m(w, h);
  const std::uint8_t* src = nz.data();
  for (std::size_t i = 0; i < m.pixels(); ++i) m.data()[i] = src[i] ? 1 : 0;
  return m;
}

}  // namespace

PyCorrector::PyCorrector(const std::string& method_name, const py::kwargs& kw)
    : info_(&method(method_name)) {
  for (auto [k, v] : kw) {
    const std::string key = k.cast<std::string>();
    if (key == "probe") {
      if (v.is_none()) continue;
      if (!py::isinstance<py::sequence>(v) || py::len(v) != 2)
        throw py::value_error("probe must be an (x, y) pixel pair, got " +
                              py::repr(v).cast<std::string>());
      auto s = py::reinterpret_borrow<py::sequence>(v);
      ctx_.probe_x = s[0].cast<int>();
      ctx_.probe_y = s[1].cast<int>();
      if (ctx_.probe_x < 0 || ctx_.probe_y < 0)
        throw py::value_error("probe (x, y) must be non-negative, got " +
                              py::repr(v).cast<std::string>());
    } else if (key == "bad_pixels") {
      if (!v.is_none()) bad_ = mask_from(v);
    } else if (key == "calibration") {
      if (!v.is_none()) cal_ = calibration_from(v);
    } else if (key == "shape") {
      if (v.is_none()) continue;
      if (!py::isinstance<py::sequence>(v) || py::len(v) != 2)
        throw py::value_error("shape must be (height, width), got " +
                              py::repr(v).cast<std::string>());
      auto s = py::reinterpret_borrow<py::sequence>(v);
      shape_ = {s[0].cast<int>(), s[1].cast<int>()};
      if (shape_->first < 1 || shape_->second < 1)
        throw py::value_error("shape (height, width) must be positive, got " +
                              py::repr(v).cast<std::string>());
    } else {
      const std::string kebab = to_kebab(key);
      if (!find_spec(info_->params, kebab))
        throw py::value_error(info_->name + ": unknown parameter '" + key + "' (keywords: " +
                              known_keywords(info_->params) + ", probe, shape, bad_pixels" +
                              (info_->name == "two-point" ? ", calibration" : "") + ")");
      if (v.is_none()) continue;  // None asks for the default / the data-derived value
      given_[kebab] = param_number(info_->name, key, v);
    }
  }
  ctx_.calibration = cal_ ? &*cal_ : nullptr;
  try {
    resolved_ = info_->resolve(given_);
    if (ctx_.probe_x >= 0 && !info_->probe)
      throw InvalidArgument(info_->name +
                            ": has no probe diagnostics (a probe pixel is for the "
                            "Kalman methods)");
  } catch (const InvalidArgument& e) {
    // The C++ message names the kebab-case parameter; add the keyword it came from.
    throw py::value_error(with_keywords(e.what(), given_));
  }
  if (!shape_ && cal_) shape_ = {cal_->gain.height(), cal_->gain.width()};
  if (!shape_ && bad_) shape_ = {bad_->height(), bad_->width()};
  if (shape_) build(shape_->second, shape_->first);
}

void PyCorrector::save(py::handle path) const {
  const std::string p = path_str(path);
  std::lock_guard<std::mutex> lock(mu_);
  if (!c_)
    throw py::value_error(info_->name +
                          ": nothing to save yet (no frame processed and no shape given)");
  const SavedState s = c_->save_state();
  py::gil_scoped_release nogil;
  save_state_file(p, s);
}

std::unique_ptr<PyCorrector> PyCorrector::load(py::handle path, const py::kwargs& kw) {
  for (auto [k, v] : kw) {
    const std::string key = k.cast<std::string>();
    if (key == "shape" || key == "calibration")
      throw py::value_error("Corrector.load: " + key + " comes from the state file");
  }
  RunRequest r;
  r.state_in = path_str(path);
  r.calibration_start = false;
  ResolvedRun run;
  {
    py::gil_scoped_release nogil;
    run = resolve_run(r);  // the state's method: the keywords are checked against it below
  }
  auto c = std::make_unique<PyCorrector>(run.method->name, kw);
  c->shape_ = {run.state->height, run.state->width};
  run.params = c->given_;
  c->c_ = run.make_corrector(run.state->width, run.state->height, c->ctx_);
  return c;
}

void PyCorrector::build(int w, int h) {
  auto c = make_corrector(info_->name, w, h, given_, ctx_);
  if (bad_) c->set_bad_pixels(bad_->view());
  c_ = std::move(c);
}

void PyCorrector::set_bad_pixels(py::handle mask) {
  std::optional<Frame<std::uint8_t>> m;
  if (!mask.is_none()) m = mask_from(mask);
  std::lock_guard<std::mutex> lock(mu_);
  if (c_) {
    try {
      c_->set_bad_pixels(m ? m->view() : ConstView<std::uint8_t>());
    } catch (const InvalidArgument& e) {
      throw py::value_error(e.what());
    }
  }
  bad_ = std::move(m);
}

long long PyCorrector::bad_samples() const {
  std::lock_guard<std::mutex> lock(mu_);
  return c_ ? c_->last_bad_samples() : 0;
}

void PyCorrector::process_view(AnyConstView in, FrameView<float> out) {
  if (!c_) build(in.width, in.height);
  c_->process(in, out);
}

py::object PyCorrector::process(py::handle frame, py::handle out) {
  FrameStack in(frame, "frame", true, false);
  std::optional<FloatStack> dst;
  if (out.is_none())
    dst.emplace(1, in.height(), in.width(), true);
  else
    dst.emplace(out, 1, in.height(), in.width(), true);
  const auto a = in.byte_bounds(), b = dst->byte_bounds();
  if (a.first < b.second && b.first < a.second)
    throw py::value_error("out overlaps the input frame; correct into a separate array");
  {
    py::gil_scoped_release nogil;
    std::lock_guard<std::mutex> lock(mu_);
    process_view(in.frame(0), dst->frame(0));
  }
  return dst->array();
}

py::object PyCorrector::gain() const {
  std::lock_guard<std::mutex> lock(mu_);
  return c_ ? copy_plane(c_->state().gain) : py::none();
}

py::object PyCorrector::bias() const {
  std::lock_guard<std::mutex> lock(mu_);
  return c_ ? copy_plane(c_->state().bias) : py::none();
}

py::object PyCorrector::covariance() const {
  std::lock_guard<std::mutex> lock(mu_);
  py::dict d;
  if (!c_) return py::none();
  const CorrectorState s = c_->state();
  if (!s.p_gain.empty()) d["p_gain"] = copy_plane(s.p_gain);
  if (!s.p_cross.empty()) d["p_cross"] = copy_plane(s.p_cross);
  if (!s.p_bias.empty()) d["p_bias"] = copy_plane(s.p_bias);
  if (d.empty()) return py::none();
  return d;
}

py::dict PyCorrector::diagnostics() const {
  std::lock_guard<std::mutex> lock(mu_);
  Diagnostics g;
  if (c_ && c_->frames() > 0) g = c_->diagnostics();
  // The diagnostics the method declares (NaN before the first frame), in snake_case.
  py::dict d;
  for (const auto& spec : reported()) d[spec.column().c_str()] = g.get(spec.name);
  return d;
}

py::dict PyCorrector::params() const {
  std::lock_guard<std::mutex> lock(mu_);
  const ParamMap eff = c_ ? c_->effective_params() : resolved_;
  py::dict d;
  for (const auto& s : info_->params) {
    auto it = eff.find(s.name);
    d[py::str(to_snake(s.name))] = it == eff.end() ? py::none() : param_value(&s, it->second);
  }
  for (const auto& [k, v] : eff)  // values a method reports beyond its table
    if (!find_spec(info_->params, k)) d[py::str(to_snake(k))] = py::float_(v);
  return d;
}

long long PyCorrector::frames() const {
  std::lock_guard<std::mutex> lock(mu_);
  return c_ ? c_->frames() : 0;
}

py::object PyCorrector::shape() const {
  std::lock_guard<std::mutex> lock(mu_);
  if (!c_) return py::none();
  return py::make_tuple(c_->height(), c_->width());
}

std::string PyCorrector::repr() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::string s = "irnuc.Corrector('" + info_->name + "'";
  if (c_)
    s += ", shape=(" + std::to_string(c_->height()) + ", " + std::to_string(c_->width()) + ")";
  s += ", frames=" + std::to_string(c_ ? c_->frames() : 0) + ")";
  return s;
}

py::tuple correct(py::handle frames, const std::string& method_name, py::handle out,
                  const py::kwargs& kw) {
  PyCorrector c(method_name, kw);
  FrameStack in(frames, "frames", true, true);  // a 2-D (h, w) array is one frame
  if (in.count() == 0) throw py::value_error("frames holds no frames (shape (0, h, w))");
  std::optional<FloatStack> dst;
  if (out.is_none())
    dst.emplace(in.count(), in.height(), in.width(), in.is_2d());
  else
    dst.emplace(out, in.count(), in.height(), in.width(), in.is_2d());
  const auto a = in.byte_bounds(), b = dst->byte_bounds();
  if (a.first < b.second && b.first < a.second)
    throw py::value_error("out overlaps the input frames; correct into a separate array");
  const auto n = static_cast<py::ssize_t>(in.count());
  const std::vector<DiagnosticSpec> specs = c.reported();
  py::array_t<std::int64_t> idx(n);
  std::vector<py::array_t<double>> cols;
  for (std::size_t k = 0; k < specs.size(); ++k) cols.emplace_back(n);
  std::vector<double*> col;
  for (auto& a2 : cols) col.push_back(a2.mutable_data());
  std::int64_t* ip = idx.mutable_data();
  {
    py::gil_scoped_release nogil;
    std::lock_guard<std::mutex> lock(c.mutex());
    for (std::int64_t i = 0; i < in.count(); ++i) {
      try {
        c.process_view(in.frame(i), dst->frame(i));
      } catch (const InvalidArgument& e) {
        if (e.context().frame >= 0) throw;
        throw InvalidArgument(e.message(), {"", i});
      }
      const Diagnostics d = c.corrector().diagnostics();
      ip[i] = i;
      for (std::size_t k = 0; k < col.size(); ++k) col[k][i] = d.get(specs[k].name);
    }
  }
  py::dict stats;
  stats["frame"] = idx;
  for (std::size_t k = 0; k < cols.size(); ++k) stats[specs[k].column().c_str()] = cols[k];
  return py::make_tuple(dst->array(), stats);
}

py::list methods_list() {
  py::list out;
  for (const auto& m : methods()) {
    py::dict d;
    d["name"] = m.name;
    d["summary"] = m.summary;
    d["citation"] = m.citation;
    py::list ps;
    for (const auto& s : m.params) {
      py::dict p;
      p["name"] = to_snake(s.name);
      p["flag"] = "--" + s.name;
      p["kind"] = s.kind == ParamSpec::Kind::real      ? "real"
                  : s.kind == ParamSpec::Kind::integer ? "integer"
                                                       : "boolean";
      p["default"] = s.default_value ? param_value(&s, *s.default_value) : py::none();
      p["min"] = param_value(&s, s.min);
      p["max"] = param_value(&s, s.max);
      p["odd"] = s.odd;
      p["help"] = s.help;
      p["auto_rule"] = s.auto_rule.empty() ? py::object(py::none()) : py::str(s.auto_rule);
      ps.append(p);
    }
    d["params"] = ps;
    py::list ds;
    auto text = [](std::string_view v) {
      return v.empty() ? py::object(py::none()) : py::str(std::string(v));
    };
    for (const auto& s : m.diagnostics) {
      py::dict g;
      g["name"] = s.column();
      g["unit"] = std::string(s.unit);
      g["meaning"] = std::string(s.meaning);
      g["figure"] = text(s.figure);
      g["figure_title"] = text(s.figure_title);
      g["probe"] =
          s.probe.empty() ? py::object(py::none()) : py::str(DiagnosticSpec{s.probe}.column());
      g["probe_only"] = s.probe_only;
      if (s.rule.text.empty()) {
        g["note"] = py::none();
      } else {
        py::dict r;
        r["text"] = std::string(s.rule.text);
        r["below"] = s.rule.below;
        r["share"] = s.rule.share;
        r["first_frame"] = s.rule.first_frame;
        g["note"] = r;
      }
      ds.append(g);
    }
    d["diagnostics"] = ds;
    d["spatially_local"] = static_cast<bool>(m.halo);
    d["whole_frame_stage"] =
        m.whole_frame_stage.empty() ? py::object(py::none()) : py::str(m.whole_frame_stage);
    out.append(d);
  }
  return out;
}

void bind_corrector(py::module_& m) {
  py::class_<PyCorrector>(m, "Corrector", R"doc(
A scene-based NUC method for one frame shape, fed frame by frame.

Corrector(method="kalman-robust", *, probe=None, shape=None, calibration=None,
          bad_pixels=None, **params)

params are the method's parameters in snake_case (see irnuc.methods()); None keeps the
default or the value derived from the first frame. probe=(x, y) adds that pixel's P and K
to the diagnostics. shape=(h, w) fixes the frame shape now, otherwise the first process()
call does. calibration=(gain, offset) arrays, or the path of an `irnuc calibrate` file, is
required by "two-point". bad_pixels is a static bad-pixel map: a 2-D (h, w) array, nonzero
= bad, or a map file from `irnuc badpixels` (see set_bad_pixels). NaN/Inf samples are bad
pixels of their frame whatever the map. Unknown or out-of-range parameters raise
ValueError.)doc")
      .def(py::init([](const std::string& method, const py::kwargs& kw) {
             return std::make_unique<PyCorrector>(method, kw);
           }),
           py::arg("method") = default_method_name())
      .def("process", &PyCorrector::process, py::arg("frame"), py::arg("out") = py::none(),
           R"doc(Corrects one frame and returns it as float32 (h, w).

frame: 2-D array of any real dtype, or a nested sequence numpy.asarray accepts.
uint8, uint16 and float32 are read in place (any row stride, not copied); every other real
dtype (bool, int8..int64, uint32/64, float16/64) is converted once to float32: integers up to
2^24 in magnitude exactly, the rest rounded to the nearest float32 (relative error <= 2^-24),
which is the precision the methods compute in anyway.
out: optional float32 (h, w) array to write into (returned); must not overlap frame.
Frames must come in order; the GIL is released while correcting.)doc")
      .def_property_readonly(
          "gain", &PyCorrector::gain,
          "estimated per-pixel gain, float32 (h, w) copy; None before the shape is known")
      .def_property_readonly("bias", &PyCorrector::bias,
                             "estimated per-pixel bias (DN), float32 (h, w) copy")
      .def_property_readonly("covariance", &PyCorrector::covariance,
                             "dict of float32 (h, w) copies p_gain, p_cross, p_bias (the methods "
                             "that have them), or None")
      .def_property_readonly("diagnostics", &PyCorrector::diagnostics,
                             "dict of the last frame's diagnostics the method declares "
                             "(methods()[i]['diagnostics']; the probe ones with probe=), NaN "
                             "before the first frame")
      .def_property_readonly("params", &PyCorrector::params,
                             "effective parameters (snake_case); data-derived ones appear after "
                             "the first frame, None before")
      .def_property_readonly("frames", &PyCorrector::frames, "frames processed so far")
      .def_property_readonly("shape", &PyCorrector::shape, "(h, w), or None before the first frame")
      .def_property_readonly("method", &PyCorrector::method_name, "method name")
      .def("save", &PyCorrector::save, py::arg("path"),
           R"doc(Saves the complete filter state to `path` (an .irnuc file: method, parameters,
shape, frames seen, every state plane and a CRC-32), written to a temporary and renamed.
Corrector.load(path) continues bit for bit; `irnuc correct --state-in` and the GStreamer
element's state-location read the same file.)doc")
      .def_static("load", &PyCorrector::load, py::arg("path"),
                  R"doc(Corrector.load(path, **params): a Corrector continuing from a state saved by
save() or `irnuc correct --state-out`. params may only change shared ones (threads); others
must match the state. Raises ValueError (irnuc.DataError) for a truncated or corrupt file, a
bad checksum, non-finite values or parameters that differ from the state's.)doc")
      .def("set_bad_pixels", &PyCorrector::set_bad_pixels, py::arg("mask"),
           "Sets the static bad-pixel map: a 2-D (h, w) array (nonzero = bad) or a map file "
           "from `irnuc badpixels`; None clears it. Those pixels, like NaN/Inf samples, are "
           "filled from valid neighbours before the method, learn nothing, and output the mean "
           "of their valid neighbours' outputs.")
      .def_property_readonly("bad_samples", &PyCorrector::bad_samples,
                             "bad samples (non-finite or mapped) in the last frame")
      .def("__repr__", &PyCorrector::repr);

  m.def("correct", &correct, py::arg("frames"), py::arg("method") = default_method_name(),
        py::arg("out") = py::none(), R"doc(
Corrects a whole (n, h, w) sequence: returns (corrected float32 (n, h, w), stats).

frames: a 3-D array of any real dtype, or any sequence (list, tuple, generator) of
equal-shape 2-D frames, stacked once by numpy.asarray. A single 2-D (h, w) frame is a
sequence of one frame and returns a corrected (h, w) array (out, if given, is then (h, w) too);
the stats columns still hold one row. uint8/uint16/float32 arrays are read in
place; other real dtypes are converted once to float32 as in Corrector.process.

stats is a dict of 1-D arrays with the columns of `irnuc correct --stats`: frame, then the
diagnostics the method declares (methods()[i]["diagnostics"]; the probe ones when
probe=(x, y)). Keyword arguments as for Corrector.)doc");
  m.def("methods", &methods_list,
        "The registered methods: list of dicts {name, summary, citation, params, diagnostics, "
        "spatially_local, whole_frame_stage}; a diagnostic is {name, unit, meaning, figure, "
        "figure_title, probe, probe_only, note}; note is None or the end-of-run rule {text, "
        "below, share, first_frame} (`irnuc correct` prints text, {share} filled in, when at "
        "least `share` of the frames from first_frame on are below `below`).");
}

}  // namespace irnuc::python
