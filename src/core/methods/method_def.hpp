// SPDX-License-Identifier: Apache-2.0
// Internal: the shape of a method — one value type M — and the corrector and registry entry the
// generic code makes from it (docs/methods.md, "Adding a method").
//
// A method is a struct M with
//   static constexpr MethodMeta meta{name, summary, citation, ..., diagnostics};
//   using Params = ...;   // fields with their defaults + static const ParamTable<Params>& table()
//   struct State { ...; void visit(StateVisitor& v, Params& p); };  // the complete mutable state
//   State state;
//   void init(const MethodSetup<Params>& s);   // allocates everything, once
//   void step(MethodStep<Params>& s);          // one frame, allocation-free
//   static WorkingBytes working_bytes(int width, int height, const Params& p);  // what init and
//                                              // the steps allocate (an upper bound)
// and optionally
//   static int halo(const ParamMap& resolved);      // spatial reach (else meta.whole_frame_stage)
//   CorrectorState view() const;                    // the readable state
//   void loaded(Params& p);                         // after load_state() wrote the blocks
//   void effective(const Params& p, ParamMap& m) const;  // derived values kept outside Params
//   void settle() const;                            // waits for work a step left running
// State::visit lists every block once, in a fixed order: save, load and the bad-pixel stage
// (which keeps the blocks listed with v.learnt(...) unchanged at bad pixels) all walk it. Each
// block is declared with the values a real run can leave in it (Bounds, v.derived(...),
// v.covariance(...), v.started(...)), which a load checks: a state file is untrusted input. The
// method's file ends with IRNUC_REGISTER_METHOD(M, id) and methods_internal.hpp lists X(id).
#pragma once

#include <algorithm>
#include <concepts>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "badpix/bad_pixels.hpp"
#include "framework/corrector_base.hpp"
#include "irnuc/corrector.hpp"
#include "irnuc/error.hpp"
#include "irnuc/two_point.hpp"
#include "methods/methods_internal.hpp"

namespace irnuc::detail {

/// What the registry shows of a method, and the capabilities the generic corrector gives it.
struct MethodMeta {
  const char* name;
  const char* summary;
  const char* citation;
  /// The stage that needs the whole frame (one phrase, for errors and docs); null when M::halo
  /// gives the method's spatial reach.
  const char* whole_frame_stage = nullptr;
  /// Accepts a calibration warm start (Corrector::warm_start), handed to its first step.
  bool warm_start = false;
  /// Needs MethodContext::calibration (two-point).
  bool needs_calibration = false;
  /// The per-frame diagnostics step() sets in MethodStep::diag, each declared once (a static
  /// table of the method's file); the stats columns, Python's stats, the report and the
  /// GStreamer messages are made from it.
  std::span<const DiagnosticSpec> diagnostics = {};
};

/// What a method allocates for width×height frames, in bytes (M::working_bytes): `total` is its
/// peak over construction, the first frame (with the scratch of data-derived defaults) and every
/// later frame; `learnt` is the part of it in the planes State::visit lists as learnt, of which
/// the bad-pixel stage keeps a copy. An upper bound of the real allocation within a small factor
/// (tests/memory checks both for every registered method), so a run can be refused before it
/// allocates; O(1) to compute.
struct WorkingBytes {
  std::uint64_t total = 0;
  std::uint64_t learnt = 0;
};

/// Bytes of `per_pixel`-byte samples over a width×height frame.
constexpr std::uint64_t plane_bytes(int width, int height, std::uint64_t per_pixel) noexcept {
  return static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height) * per_pixel;
}

/// A bound of what a method allocates besides its frame-sized planes: per worker thread a row
/// workspace of 128 bytes a column of the frame and its halo (window, prefix and row sums), 128
/// bytes a row (per-row sums) and 64 KiB for the pool and small tables.
constexpr std::uint64_t row_buffer_bytes(int width, int height, int threads, int halo) noexcept {
  const std::uint64_t t = threads > 1 ? static_cast<std::uint64_t>(threads) : 1;
  return t * (static_cast<std::uint64_t>(width) + 2u * static_cast<std::uint64_t>(halo) + 64u) *
             128u +
         static_cast<std::uint64_t>(height) * 128u + 65536u;
}

/// What M::init gets: the frame shape, the validated parameters (a probe pixel, when Params has
/// one, already checked against the shape) and the caller's context.
template <class P>
struct MethodSetup {
  int width, height;
  const P& params;
  const MethodContext& ctx;
};

/// What M::step gets for one frame.
template <class P>
struct MethodStep {
  AnyConstView in;          ///< finite samples of the corrector's shape (bad ones already replaced)
  FrameView<float> out;     ///< same shape; every sample must be written
  P& params;                ///< the effective parameters: the first frame fills the derived ones
  long long frame;          ///< frames processed before this one
  const Calibration* warm;  ///< a warm start to apply when the state starts (first frame), or null
  Diagnostics& diag;        ///< the named values of this frame
  int width, height;
};

/// Refuses a window side the caller gave (parameter `param` of `method`, pixels) that is wider
/// than the width×height frame: its local statistics would be the frame's own (issue 11: `kalman`
/// with mask 127 on 64×64 diverged). Defaults are not checked: on a frame smaller than the
/// default window the clipped window is the paper's rule and stays.
inline void check_window(const std::string& method, const std::string& param, double side,
                         int width, int height) {
  if (side > width || side > height)
    throw InvalidArgument(method + ": " + param + " " + std::to_string(static_cast<int>(side)) +
                          " is wider than the " + std::to_string(width) + "x" +
                          std::to_string(height) + " frame (at most " +
                          std::to_string(std::min(width, height)) + " for it)");
}

/// Refuses a probe pixel outside the width×height frame (InvalidArgument naming `method`);
/// (-1, -1) means no probe.
inline void check_probe(const std::string& method, int x, int y, int width, int height) {
  if (x < 0 && y < 0) return;
  if (x < 0 || x >= width || y < 0 || y >= height)
    throw InvalidArgument(method + ": probe pixel (" + std::to_string(x) + "," + std::to_string(y) +
                          ") is outside the " + std::to_string(width) + "x" +
                          std::to_string(height) + " frame");
}

/// Refuses a warm start on a started corrector or of another shape.
inline void check_warm_start(const std::string& method, long long frames, int w, int h,
                             const Calibration& cal) {
  if (frames > 0) throw InvalidArgument(method + ": a warm start must come before the first frame");
  if (cal.gain.width() != w || cal.gain.height() != h || cal.offset.width() != w ||
      cal.offset.height() != h)
    throw InvalidArgument(method + ": the calibration is " + std::to_string(cal.gain.width()) +
                          "x" + std::to_string(cal.gain.height()) + ", frames are " +
                          std::to_string(w) + "x" + std::to_string(h));
  check_calibration(cal, "");
}

/// Collects the blocks a state visit lists as learnt (the bad-pixel stage's planes); touches
/// nothing.
class LearntCollector final : public StateVisitor {
 public:
  explicit LearntCollector(LearntPlanes& p) : p_(p) {}
  void f32(const char*, float*, std::size_t, const Bounds&) override {}
  void f64(const char*, double*, std::size_t, const Bounds&) override {}
  void learnt_f32(const char*, float* data, std::size_t, const Bounds&) override { p_.add(data); }
  void learnt_f64(const char*, double* data, std::size_t, const Bounds&) override { p_.add(data); }

 private:
  LearntPlanes& p_;
};

/// The corrector of method M: everything but the method's own init, step and state.
template <class M>
class MethodCorrector final : public CorrectorBase {
 public:
  using P = typename M::Params;
  MethodCorrector(int width, int height, const P& params, const MethodContext& ctx)
      : CorrectorBase(width, height), p_(params) {
    P::table().validate(M::meta.name, p_);
    if constexpr (requires { p_.probe_x; })
      check_probe(M::meta.name, p_.probe_x, p_.probe_y, width, height);
    m_.init(MethodSetup<P>{width, height, p_, ctx});
  }
  std::string name() const override { return M::meta.name; }
  ParamMap effective_params() const override {
    ParamMap m = P::table().write(p_);
    if constexpr (requires(const M& c, ParamMap& e) { c.effective(p_, e); }) m_.effective(p_, m);
    return m;
  }
  CorrectorState state() const override {
    settle_method();
    if constexpr (requires(const M& c) { c.view(); })
      return m_.view();
    else
      return {};
  }
  void warm_start(const Calibration& cal) override {
    if constexpr (M::meta.warm_start) {
      check_warm_start(M::meta.name, frames(), width_, height_, cal);
      warm_ = std::make_unique<Calibration>(Calibration{cal.gain.clone(), cal.offset.clone()});
    } else {
      throw InvalidArgument(std::string(M::meta.name) +
                            ": a calibration warm start is for the Kalman methods (kalman, "
                            "kalman-dg, kalman-robust)");
    }
  }

 private:
  void step(AnyConstView in, FrameView<float> out) override {
    MethodStep<P> s{in, out, p_, frames(), warm_.get(), diag_, width_, height_};
    m_.step(s);
    warm_.reset();  // used by the first frame only
  }
  void settle() override { settle_method(); }
  void settle_method() const {
    if constexpr (requires(const M& c) { c.settle(); }) m_.settle();
  }
  void visit_state(StateVisitor& v) override {
    settle_method();
    m_.state.visit(v, p_);
  }
  void state_loaded() override {
    settle_method();
    if constexpr (requires { m_.loaded(p_); }) m_.loaded(p_);
  }
  void learnt_planes(LearntPlanes& planes) override {
    settle_method();
    LearntCollector c(planes);
    m_.state.visit(c, p_);
  }
  P p_;
  M m_;
  std::unique_ptr<Calibration> warm_;
};

/// Method M for w×h from the parameters a caller gave (validated by its table); with
/// `check_windows`, window sides given wider than the frame are refused (check_window).
template <class M>
std::unique_ptr<Corrector> make_method(int w, int h, const ParamMap& given,
                                       const MethodContext& ctx, bool check_windows) {
  using P = typename M::Params;
  P p = P::table().read(M::meta.name, given);
  if (check_windows)
    for (const char* win : {"mask", "var-mask"})
      if (auto it = given.find(win); it != given.end())
        check_window(M::meta.name, win, it->second, w, h);
  if constexpr (requires { p.probe_x; }) {
    p.probe_x = ctx.probe_x;
    p.probe_y = ctx.probe_y;
  }
  return std::make_unique<MethodCorrector<M>>(w, h, p, ctx);
}

/// The registry entry of method M. Params' probe_x/probe_y, when present, take the context's
/// probe pixel, and the entry then reports probe diagnostics.
template <class M>
MethodInfo define_method() {
  using P = typename M::Params;
  static_assert(M::meta.diagnostics.size() <= static_cast<std::size_t>(Diagnostics::kMax),
                "a method declares more diagnostics than a Diagnostics holds");
  static_assert(
      requires(const P& p) {
        { M::working_bytes(1, 1, p) } -> std::same_as<WorkingBytes>;
      },
      "a method declares static WorkingBytes working_bytes(int width, int height, const Params&)");
  MethodInfo m;
  m.name = M::meta.name;
  m.summary = M::meta.summary;
  m.citation = M::meta.citation;
  if (M::meta.whole_frame_stage) m.whole_frame_stage = M::meta.whole_frame_stage;
  m.needs_calibration = M::meta.needs_calibration;
  m.params = P::table().specs();
  m.probe = requires(P p) { p.probe_x; };
  m.diagnostics.assign(M::meta.diagnostics.begin(), M::meta.diagnostics.end());
  if constexpr (requires(const ParamMap& r) { M::halo(r); })
    m.halo = [](const ParamMap& r) { return M::halo(r); };
  m.resolve = [n = m.name](const ParamMap& given) {
    P::table().read(n, given);
    return resolve_params(n, P::table().specs(), given);
  };
  m.working_bytes = [n = m.name](int w, int h, const ParamMap& given) {
    const WorkingBytes b = M::working_bytes(w, h, P::table().read(n, given));
    return b.total + BadPixelStage::working_bytes(w, h, b.learnt);
  };
  m.make = [](int w, int h, const ParamMap& given, const MethodContext& ctx) {
    return make_method<M>(w, h, given, ctx, true);
  };
  if constexpr (requires(const SavedState& s, Calibration& c) { M::calibration_of_state(s, c); })
    m.calibration_of_state = [](const SavedState& s, Calibration& c) {
      M::calibration_of_state(s, c);
    };
  return m;
}

}  // namespace irnuc::detail

/// Registers method type M under `id` (listed as X(id) in methods_internal.hpp): one line at the
/// end of the method's file, inside namespace irnuc::detail.
#define IRNUC_REGISTER_METHOD(M, id)                                              \
  MethodInfo id##_method() { return define_method<M>(); }                         \
  std::unique_ptr<Corrector> id##_any_window(int w, int h, const ParamMap& given, \
                                             const MethodContext& ctx) {          \
    return make_method<M>(w, h, given, ctx, false);                               \
  }
