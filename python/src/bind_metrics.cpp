// SPDX-License-Identifier: Apache-2.0
// irnuc.metrics in C++: per-frame quality measures of frames, stacks and files, GIL released.
#include "irnuc/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "bindings.hpp"
#include "irnuc/error.hpp"
#include "irnuc/pipeline/evaluate.hpp"
#include "numpy_frames.hpp"

namespace irnuc::python {

namespace {

// A frame as float: float32 frames are used in place, others converted into `scratch`.
ConstView<float> as_float(const AnyConstView& v, Frame<float>& scratch) {
  if (v.type == PixelType::f32) return v.as<float>();
  if (scratch.width() != v.width || scratch.height() != v.height)
    scratch = Frame<float>(v.width, v.height);
  to_float(v, scratch.view());
  return scratch.view();
}

// The pipeline's default PSNR peak (irnuc::default_peak, as `irnuc evaluate`) of the largest
// value of `ref` (NaN skipped).
double default_peak(PixelType t, ConstView<float> ref) {
  float mx = -std::numeric_limits<float>::infinity();
  for (int y = 0; y < ref.height; ++y) {
    const float* r = ref.row(y);
    for (int x = 0; x < ref.width; ++x) mx = std::max(mx, r[x]);
  }
  return irnuc::default_peak(t, mx);
}

// The table entry `name` that a frame or sequence alone can give (no raw), else ValueError.
const MetricSpec& parse_metric(const std::string& s) {
  const MetricSpec* m = find_metric(s);
  if (!m) throw py::value_error("unknown metric '" + s + "'");
  if (m->needs == MetricNeeds::raw)
    throw py::value_error(s + " needs the raw frames: use irnuc.metrics." + s + "(raw, corrected)");
  return *m;
}

// metric(name, a, b, peak, window): with a pair, a is the truth and b the test. Either may be
// 2-D (one frame, reused for every frame of the other) or 3-D; 2-D with 2-D gives a float.
py::object metric(const std::string& name, py::handle a, py::handle b, py::handle peak_o,
                  int window) {
  const MetricSpec& m = parse_metric(name);
  const bool paired = m.needs == MetricNeeds::truth;
  std::optional<double> peak;
  if (!peak_o.is_none()) peak = peak_o.cast<double>();
  std::optional<FrameStack> truth;
  if (paired) {
    if (b.is_none()) throw py::value_error(name + " needs a truth and a test frame");
    truth.emplace(a, "truth", true, true);
  }
  FrameStack test(paired ? b : a, "test", true, true);
  if (truth && (truth->width() != test.width() || truth->height() != test.height()))
    throw py::value_error(name + ": truth frames are " + std::to_string(truth->width()) + "x" +
                          std::to_string(truth->height()) + " but the test frames " +
                          std::to_string(test.width()) + "x" + std::to_string(test.height()));
  if (m.temporal && test.is_2d())
    throw py::value_error(name + " needs a sequence (n, h, w): it measures frame-to-frame change");
  const bool scalar = test.is_2d() && (!truth || truth->is_2d());
  std::int64_t n = test.count();
  if (truth && !truth->is_2d()) {
    if (!test.is_2d() && truth->count() != n)
      throw py::value_error(name + ": truth has " + std::to_string(truth->count()) +
                            " frames, test " + std::to_string(n));
    n = truth->count();
  }
  std::vector<double> out(static_cast<std::size_t>(n));
  {
    py::gil_scoped_release nogil;
    Frame<float> ts, cs;
    std::optional<SequenceMetrics> seq;
    if (m.temporal) seq.emplace(test.width(), test.height());
    for (std::int64_t i = 0; i < n; ++i) {
      const ConstView<float> c = as_float(test.frame(test.is_2d() ? 0 : i), cs);
      if (seq) {
        out[i] = seq->next_temporal(c).*m.field;
      } else if (truth) {
        const ConstView<float> t = as_float(truth->frame(truth->is_2d() ? 0 : i), ts);
        const double pk = !m.uses_peak ? 1 : peak ? *peak : default_peak(truth->type(), t);
        out[i] = m.with_truth(t, c, MetricArgs{pk, window, true});
      } else {
        out[i] = m.alone(c);
      }
    }
  }
  if (scalar) return py::float_(out[0]);
  return py::array_t<double>(static_cast<py::ssize_t>(n), out.data());
}

py::dict evaluate(py::handle test_o, py::handle truth_o, py::handle peak_o, const py::kwargs& kw) {
  const RawHints hints = hints_from(kw, "evaluate");
  std::optional<double> peak;
  if (!peak_o.is_none()) {
    peak = peak_o.cast<double>();
    if (!(std::isfinite(*peak) && *peak > 0))
      throw py::value_error("evaluate: peak must be finite and > 0");
  }
  FrameSource test(test_o, "test", hints);
  std::unique_ptr<FrameSource> truth;
  if (!truth_o.is_none()) {
    truth = std::make_unique<FrameSource>(truth_o, "truth", hints);
    if (truth->width() != test.width() || truth->height() != test.height())
      throw DataError("test is " + std::to_string(test.width()) + "x" +
                          std::to_string(test.height()) + " but the truth " + truth->name() +
                          " is " + std::to_string(truth->width()) + "x" +
                          std::to_string(truth->height()),
                      {test.name(), -1});
  }
  std::vector<FrameMetrics> rows;
  {
    py::gil_scoped_release nogil;
    SequenceMetrics seq(test.width(), test.height());
    Frame<float> ts, cs;
    AnyConstView tv, cv;
    for (std::int64_t i = 0;; ++i) {
      const bool have_c = test.next(cv);
      const bool have_t = truth ? truth->next(tv) : have_c;
      if (have_c != have_t)
        throw DataError("the sequences differ in length: this one ends at frame " +
                            std::to_string(i) + " while the other goes on",
                        {have_c ? truth->name() : test.name(), i});
      if (!have_c) break;
      const ConstView<float> c = as_float(cv, cs);
      ConstView<float> t;
      if (truth) t = as_float(tv, ts);
      const double pk = peak    ? *peak
                        : truth ? default_peak(truth->type(), t)
                                : default_peak(test.type(), c);
      rows.push_back(seq.next(truth ? &t : nullptr, c, pk));
    }
  }
  if (rows.empty()) throw DataError("the sequence holds no frames", {test.name(), -1});
  const auto n = static_cast<py::ssize_t>(rows.size());
  py::array_t<std::int64_t> frame(n);
  for (py::ssize_t i = 0; i < n; ++i) frame.mutable_data()[i] = i;
  py::dict d;
  d["frame"] = frame;
  for (const MetricSpec& s : metric_table()) {
    if (s.needs == MetricNeeds::raw) continue;
    py::array_t<double> a(n);
    for (py::ssize_t i = 0; i < n; ++i) a.mutable_data()[i] = rows[i].*s.field;
    d[s.name] = a;
  }
  return d;
}

// The metric table as a list of dicts (keys as the MetricSpec fields, enums as their names).
py::list table() {
  static const char* const needs[] = {"truth", "none", "raw"};
  static const char* const better[] = {"lower", "higher", "near_raw"};
  static const char* const role[] = {"none",    "truth_error", "truth_match", "texture",
                                     "stripes", "detail",      "leak"};
  py::list l;
  for (const MetricSpec& s : metric_table()) {
    py::dict d;
    d["name"] = s.name;
    d["unit"] = s.unit;
    d["better"] = better[static_cast<int>(s.better)];
    d["needs"] = needs[static_cast<int>(s.needs)];
    d["temporal"] = s.temporal;
    d["term"] = s.term;
    d["role"] = role[static_cast<int>(s.role)];
    d["meaning"] = s.meaning;
    d["computed"] = s.computed;
    d["uses_peak"] = s.uses_peak;
    d["label"] = s.label;
    d["figure"] = s.figure;
    d["caption"] = s.caption;
    d["log_axis"] = s.log_axis;
    d["in_compare"] = s.in_compare;
    d["compare"] = s.compare;
    d["over"] = s.over ? py::object(py::str(s.over)) : py::object(py::none());
    d["demo"] = s.demo;
    l.append(d);
  }
  return l;
}

}  // namespace

void bind_metrics(py::module_& m) {
  m.def("metric_table", &table,
        "Every metric, in the order of the CSV columns: a list of dicts (name, unit, better "
        "'lower'/'higher'/'near_raw', needs 'truth'/'none'/'raw', temporal, term, role "
        "'none'/'truth_error'/'truth_match'/'texture'/'stripes'/'detail'/'leak', meaning, "
        "computed, uses_peak, label, figure, caption, log_axis, in_compare, compare, over, "
        "demo).");
  m.def("_metric", &metric, py::arg("name"), py::arg("a"), py::arg("b") = py::none(),
        py::arg("peak") = py::none(), py::arg("window") = 8,
        "One metric per frame (used by irnuc.metrics; see there).");
  m.def("_evaluate", &evaluate, py::arg("test"), py::arg("truth") = py::none(),
        py::arg("peak") = py::none(), "Every metric per frame (used by irnuc.metrics.evaluate).");
}

}  // namespace irnuc::python
