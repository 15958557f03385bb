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

/// The values a state block may hold, checked when a state is loaded (a state file is
/// untrusted input: its CRC is no authenticity check): every value finite and in [lo, hi], or
/// in (lo, hi] with `open_lo`. `source`, when set, names where the bound comes from (for the
/// refusal's message). The default admits any finite value.
struct Bounds {
  double lo = -std::numeric_limits<double>::max();
  double hi = std::numeric_limits<double>::max();
  bool open_lo = false;
  const char* source = nullptr;
  /// Exactly `v` (a value fixed by `source`, e.g. a kernel constant taken from a parameter).
  static constexpr Bounds equal(double v, const char* source = nullptr) noexcept {
    return {v, v, false, source};
  }
  bool admits(double x) const noexcept { return (open_lo ? x > lo : x >= lo) && x <= hi; }
};

/// What a method's state visit calls for each part of its mutable state. The same
/// calls serve saving (the visitor reads the memory) and loading (it writes it), so the two
/// directions cannot drift apart. Each block is declared with the values a real run of the
/// method can leave in it (Bounds), whatever the state's flags: a loading visitor refuses
/// anything else with a DataError naming the block, and a load that is refused changes nothing.
/// Bounds are evaluated when the visit reaches the block, so they may use blocks visited
/// before it (on load those already hold the loaded values).
class StateVisitor {
 public:
  virtual ~StateVisitor() = default;
  virtual void f32(const char* name, float* data, std::size_t n, const Bounds& b) = 0;
  virtual void f64(const char* name, double* data, std::size_t n, const Bounds& b) = 0;
  /// One float64 that must be a whole number in [lo, hi] (a counter, flag or size). Default:
  /// f64(name, v, 1, {lo, hi}).
  virtual void f64_whole(const char* name, double* v, double lo, double hi) {
    f64(name, v, 1, Bounds{lo, hi});
  }
  /// A per-pixel plane of what the method learns (width×height, row-major): saved and loaded
  /// as f32/f64, and kept unchanged at bad pixels by the bad-pixel stage (Corrector). Default:
  /// f32 / f64.
  virtual void learnt_f32(const char* name, float* data, std::size_t n, const Bounds& b) {
    f32(name, data, n, b);
  }
  virtual void learnt_f64(const char* name, double* data, std::size_t n, const Bounds& b) {
    f64(name, data, n, b);
  }
  /// A data-derived parameter as [present, value], the block named as the method's parameter:
  /// on load `present` must be 0 or 1, the value within the parameter's range, and the block
  /// must agree with the state's header (present exactly when the header gives the parameter,
  /// with the same value). Default: f64(name, t, 2, {}).
  virtual void optional_param(const char* name, double* t) { f64(name, t, 2, Bounds{}); }
  /// The flag that the first frame sets: on load it must be 1 exactly when the state has seen
  /// a frame. Default: a whole float64 in [0, 1].
  virtual void started_flag(const char* name, double* v) { f64_whole(name, v, 0, 1); }
  /// The per-pixel 2×2 covariances [[aa, ab], [ab, bb]] of n pixels, whose planes were visited
  /// before (the cross term as block `ab_name`): on load each must be positive semi-definite,
  /// |ab| ≤ 2·sqrt(aa·bb) (a factor of two for float rounding of a nearly singular P). O(n).
  /// Default: nothing.
  virtual void covariance(const char* ab_name, const float* aa, const float* ab, const float* bb,
                          std::size_t n) {
    (void)ab_name;
    (void)aa;
    (void)ab;
    (void)bb;
    (void)n;
  }

  void learnt(const char* name, Frame<float>& f, const Bounds& b) {
    learnt_f32(name, f.data(), f.pixels(), b);
  }
  void learnt(const char* name, std::vector<double>& v, const Bounds& b) {
    learnt_f64(name, v.data(), v.size(), b);
  }
  void learnt(const char* name, std::vector<float>& v, const Bounds& b) {
    learnt_f32(name, v.data(), v.size(), b);
  }
  /// Other blocks: line profiles, fixed planes (not restored at bad pixels).
  void plane(const char* name, Frame<float>& f, const Bounds& b) {
    f32(name, f.data(), f.pixels(), b);
  }
  void plane(const char* name, std::vector<double>& v, const Bounds& b) {
    f64(name, v.data(), v.size(), b);
  }
  void plane(const char* name, std::vector<float>& v, const Bounds& b) {
    f32(name, v.data(), v.size(), b);
  }
  /// A number kept as one float64 (or float32 for a float).
  void scalar(const char* name, double& v, const Bounds& b) { f64(name, &v, 1, b); }
  void scalar(const char* name, float& v, const Bounds& b) { f32(name, &v, 1, b); }
  /// A counter or flag kept as one float64: refused on load unless whole and within [lo, hi]
  /// (by default its type's range), so the conversion back is exact.
  template <class T>
  requires std::is_integral_v<T>
  void whole(const char* name, T& v, double lo = static_cast<double>(std::numeric_limits<T>::min()),
             double hi = static_cast<double>(std::numeric_limits<T>::max())) {
    double t = static_cast<double>(v);
    f64_whole(name, &t, lo, hi);
    v = static_cast<T>(t);
  }
  /// The flag the first frame sets (started_flag).
  void started(const char* name, bool& v) {
    double t = v ? 1.0 : 0.0;
    started_flag(name, &t);
    v = t != 0;
  }
  /// A value fixed from the parameters (or the fresh corrector's value before the first
  /// frame): on load it must equal `want` exactly, `source` naming where `want` comes from.
  /// A float is kept as float32, a counter or flag as a whole float64.
  void derived(const char* name, float& v, double want, const char* source) {
    f32(name, &v, 1, Bounds::equal(want, source));
  }
  template <class T>
  requires std::is_integral_v<T>
  void derived(const char* name, T& v, double want, const char* source) {
    double t = static_cast<double>(v);
    f64(name, &t, 1, Bounds::equal(want, source));
    v = static_cast<T>(t);
  }
  /// A data-derived parameter (optional_param).
  void scalar(const char* name, std::optional<double>& v) {
    double t[2] = {v ? 1.0 : 0.0, v.value_or(0.0)};
    optional_param(name, t);
    if (t[0] != 0)
      v = t[1];
    else
      v.reset();
  }
};

}  // namespace irnuc
