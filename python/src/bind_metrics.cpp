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

enum class Metric { rmse, rmse_paper, q, uqi, psnr, roughness, colnoise, rownoise, sharpness };

Metric parse_metric(const std::string& s) {
  static const std::pair<const char*, Metric> names[] = {{"rmse", Metric::rmse},
                                                         {"rmse_paper", Metric::rmse_paper},
                                                         {"q", Metric::q},
                                                         {"uqi", Metric::uqi},
                                                         {"psnr", Metric::psnr},
                                                         {"roughness", Metric::roughness},
                                                         {"colnoise", Metric::colnoise},
                                                         {"rownoise", Metric::rownoise},
                                                         {"sharpness", Metric::sharpness}};
  for (const auto& [n, m] : names)
    if (s == n) return m;
  throw py::value_error("unknown metric '" + s + "'");
}

bool paired(Metric m) { return m <= Metric::psnr; }

double one(Metric m, const ConstView<float>* truth, PixelType truth_type, ConstView<float> test,
           std::optional<double> peak, int window) {
  switch (m) {
    case Metric::rmse: return rmse(*truth, test);
    case Metric::rmse_paper: return rmse_paper(*truth, test);
    case Metric::q: return q_index(*truth, test);
    case Metric::uqi: return uqi(*truth, test, window);
    case Metric::psnr: return psnr(*truth, test, peak ? *peak : default_peak(truth_type, *truth));
    case Metric::roughness: return roughness(test);
    case Metric::colnoise: return column_noise(test);
    case Metric::rownoise: return row_noise(test);
    case Metric::sharpness: break;  // needs the previous frame: computed by the caller
  }
  return std::numeric_limits<double>::quiet_NaN();
}

// metric(name, a, b, peak, window): with a pair, a is the truth and b the test. Either may be
// 2-D (one frame, reused for every frame of the other) or 3-D; 2-D with 2-D gives a float.
py::object metric(const std::string& name, py::handle a, py::handle b, py::handle peak_o,
                  int window) {
  const Metric m = parse_metric(name);
  std::optional<double> peak;
  if (!peak_o.is_none()) peak = peak_o.cast<double>();
  std::optional<FrameStack> truth;
  if (paired(m)) {
    if (b.is_none()) throw py::value_error(name + " needs a truth and a test frame");
    truth.emplace(a, "truth", true, true);
  }
  FrameStack test(paired(m) ? b : a, "test", true, true);
  if (truth && (truth->width() != test.width() || truth->height() != test.height()))
    throw py::value_error(name + ": truth frames are " + std::to_string(truth->width()) + "x" +
                          std::to_string(truth->height()) + " but the test frames " +
                          std::to_string(test.width()) + "x" + std::to_string(test.height()));
  if (m == Metric::sharpness && test.is_2d())
    throw py::value_error(
        "sharpness needs a sequence (n, h, w): it measures frame-to-frame change");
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
    std::optional<TemporalSharpness> sharp;
    if (m == Metric::sharpness) sharp.emplace(test.width(), test.height());
    for (std::int64_t i = 0; i < n; ++i) {
      const ConstView<float> c = as_float(test.frame(test.is_2d() ? 0 : i), cs);
      if (sharp) {
        out[i] = sharp->next(c);
      } else if (truth) {
        const ConstView<float> t = as_float(truth->frame(truth->is_2d() ? 0 : i), ts);
        out[i] = one(m, &t, truth->type(), c, peak, window);
      } else {
        out[i] = one(m, nullptr, test.type(), c, peak, window);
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
  auto col = [&](const char* key, double FrameMetrics::*f) {
    py::array_t<double> a(n);
    for (py::ssize_t i = 0; i < n; ++i) a.mutable_data()[i] = rows[i].*f;
    d[key] = a;
  };
  col("rmse", &FrameMetrics::rmse);
  col("rmse_paper", &FrameMetrics::rmse_paper);
  col("q", &FrameMetrics::q);
  col("uqi", &FrameMetrics::uqi);
  col("psnr", &FrameMetrics::psnr);
  col("roughness", &FrameMetrics::roughness);
  col("colnoise", &FrameMetrics::colnoise);
  col("rownoise", &FrameMetrics::rownoise);
  col("sharpness", &FrameMetrics::sharpness);
  return d;
}

}  // namespace

void bind_metrics(py::module_& m) {
  m.def("_metric", &metric, py::arg("name"), py::arg("a"), py::arg("b") = py::none(),
        py::arg("peak") = py::none(), py::arg("window") = 8,
        "One metric per frame (used by irnuc.metrics; see there).");
  m.def("_evaluate", &evaluate, py::arg("test"), py::arg("truth") = py::none(),
        py::arg("peak") = py::none(), "Every metric per frame (used by irnuc.metrics.evaluate).");
}

}  // namespace irnuc::python
