// SPDX-License-Identifier: Apache-2.0
// Declarations shared by the binding sources of the irnuc._irnuc extension module.
#pragma once

#include <pybind11/pybind11.h>

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "irnuc/corrector.hpp"
#include "irnuc/two_point.hpp"

namespace irnuc::python {

namespace py = pybind11;

/// The spec called `kebab` in `specs`, or null.
const ParamSpec* find_spec(const std::vector<ParamSpec>& specs, const std::string& kebab);
/// A parameter value as Python shows it: int for integers, bool for booleans, else float.
py::object param_value(const ParamSpec* s, double v);
/// A keyword's number (bool, int, float, NumPy scalar; strings refused with ValueError naming
/// `owner` and `key`).
double param_number(const std::string& owner, const std::string& key, py::handle v);
/// "a_b, c_d, ...": the snake_case keywords of `specs` ("none" when empty).
std::string known_keywords(const std::vector<ParamSpec>& specs);
/// `msg` (a C++ message naming kebab-case parameters) with the keywords they came from added.
std::string with_keywords(std::string msg, const ParamMap& given);

/// irnuc.Corrector: a registry method plus the Python-side options. Parameters are validated
/// at construction; the C++ corrector is built when the frame shape becomes known. A mutex
/// serialises process() (run without the GIL) against the state accessors, so two Python
/// threads sharing one Corrector cannot race.
class PyCorrector {
 public:
  PyCorrector(const std::string& method_name, const py::kwargs& kw);
  py::object process(py::handle frame, py::handle out);
  py::object gain() const;
  py::object bias() const;
  py::object covariance() const;
  py::dict diagnostics() const;
  py::dict params() const;
  long long frames() const;
  py::object shape() const;
  std::string method_name() const { return info_->name; }
  std::string repr() const;
  /// Saves the complete filter state (an .irnuc file, temporary + rename).
  void save(py::handle path) const;
  /// A corrector continuing from a saved state; `kw` may change shared parameters (threads).
  static std::unique_ptr<PyCorrector> load(py::handle path, const py::kwargs& kw);
  /// Sets (a 2-D array or a map file; nonzero = bad) or clears (None) the static bad-pixel map.
  void set_bad_pixels(py::handle mask);
  /// Bad samples (non-finite or mapped) in the last frame.
  long long bad_samples() const;

  bool has_probe() const noexcept { return ctx_.probe_x >= 0; }
  /// The method's diagnostics this corrector reports (its columns), in order.
  std::vector<DiagnosticSpec> reported() const { return reported_diagnostics(*info_, has_probe()); }
  /// Builds the corrector on first use and corrects one frame; caller holds mutex(), no GIL.
  void process_view(AnyConstView in, FrameView<float> out);
  std::mutex& mutex() const noexcept { return mu_; }
  /// The built corrector (after process_view).
  const Corrector& corrector() const noexcept { return *c_; }

 private:
  void build(int w, int h);
  const MethodInfo* info_;
  ParamMap given_, resolved_;
  MethodContext ctx_;
  std::optional<Calibration> cal_;
  std::optional<std::pair<int, int>> shape_;  // (h, w)
  std::optional<Frame<std::uint8_t>> bad_;    // static bad-pixel map, applied at build
  std::unique_ptr<Corrector> c_;
  mutable std::mutex mu_;
};

void bind_corrector(py::module_& m);
void bind_io(py::module_& m);
void bind_simulate(py::module_& m);
void bind_metrics(py::module_& m);
void bind_correct_file(py::module_& m);

}  // namespace irnuc::python
