// SPDX-License-Identifier: Apache-2.0
// A corrector's complete mutable state as named planes (saved, restored, inspected), and the
// visitor through which each method lists that state once for both directions.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "irnuc/frame.hpp"
#include "irnuc/params.hpp"

namespace irnuc {

/// One named block of a saved state: float32 (per-pixel planes) or float64 (line sums, scalars,
/// counters and flags; integers are stored exactly up to 2^53).
struct StatePlane {
  std::string name;
  bool is_f64 = false;
  std::vector<float> f32;   ///< the values when !is_f64
  std::vector<double> f64;  ///< the values when is_f64
  std::size_t size() const noexcept { return is_f64 ? f64.size() : f32.size(); }
};

/// Everything needed to continue a corrector exactly where it stopped: the method, its
/// effective parameters (data-derived values included), the frame shape, the count of frames
/// seen and the state blocks in the method's own order. Built by Corrector::save_state(), used
/// by Corrector::load_state() and restore_corrector(); written to disk by save_state_file()
/// (irnuc/io.hpp).
struct SavedState {
  std::string method;
  ParamMap params;
  int width = 0, height = 0;
  long long frames = 0;
  std::vector<StatePlane> planes;
  /// The block called `name`, or null.
  const StatePlane* find(const std::string& name) const noexcept;
};

/// What a method's state visit calls for each part of its mutable state. The same
/// calls serve saving (the visitor reads the memory) and loading (it writes it), so the two
/// directions cannot drift apart.
class StateVisitor {
 public:
  virtual ~StateVisitor() = default;
  virtual void f32(const char* name, float* data, std::size_t n) = 0;
  virtual void f64(const char* name, double* data, std::size_t n) = 0;
  /// One float64 that must be a whole number in [lo, hi] (a counter, flag or size): a loading
  /// visitor refuses any other stored value before anything changes. Default: f64(name, v, 1).
  virtual void f64_whole(const char* name, double* v, double lo, double hi) {
    (void)lo;
    (void)hi;
    f64(name, v, 1);
  }
  /// A per-pixel plane of what the method learns (width×height, row-major): saved and loaded
  /// as f32/f64, and kept unchanged at bad pixels by the bad-pixel stage (Corrector). Default:
  /// f32 / f64.
  virtual void learnt_f32(const char* name, float* data, std::size_t n) { f32(name, data, n); }
  virtual void learnt_f64(const char* name, double* data, std::size_t n) { f64(name, data, n); }
  void learnt(const char* name, Frame<float>& f) { learnt_f32(name, f.data(), f.pixels()); }
  void learnt(const char* name, std::vector<double>& v) { learnt_f64(name, v.data(), v.size()); }
  void learnt(const char* name, std::vector<float>& v) { learnt_f32(name, v.data(), v.size()); }
  /// Other blocks: line profiles, fixed planes (not restored at bad pixels).
  void plane(const char* name, Frame<float>& f) { f32(name, f.data(), f.pixels()); }
  void plane(const char* name, std::vector<double>& v) { f64(name, v.data(), v.size()); }
  void plane(const char* name, std::vector<float>& v) { f32(name, v.data(), v.size()); }
  /// A scalar (number, counter or flag) kept as one float64. Integers and flags are refused
  /// on load unless whole and within their type's range.
  template <class T>
  void scalar(const char* name, T& v) {
    double t = static_cast<double>(v);
    if constexpr (std::is_same_v<T, bool>)
      f64_whole(name, &t, 0, 1);
    else if constexpr (std::is_integral_v<T>)
      f64_whole(name, &t, static_cast<double>(std::numeric_limits<T>::min()),
                static_cast<double>(std::numeric_limits<T>::max()));
    else
      f64(name, &t, 1);
    v = static_cast<T>(t);
  }
  void scalar(const char* name, float& v) { f32(name, &v, 1); }
  /// An optional scalar (a data-derived parameter): [present, value].
  void scalar(const char* name, std::optional<double>& v) {
    double t[2] = {v ? 1.0 : 0.0, v.value_or(0.0)};
    f64(name, t, 2);
    if (t[0] != 0)
      v = t[1];
    else
      v.reset();
  }
};

}  // namespace irnuc
