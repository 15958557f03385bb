// SPDX-License-Identifier: Apache-2.0
// The one streaming interface of every NUC method, and the registry that makes methods by name.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "irnuc/frame.hpp"
#include "irnuc/params.hpp"
#include "irnuc/state.hpp"

namespace irnuc {

/// Per-frame diagnostics of the last processed frame (the paper's Figs 3, 6, 9) as named values:
/// each method sets the ones it declares (MethodInfo::diagnostics, a DiagnosticSpec each, with
/// unit and meaning), get() of any other name is NaN. Names are kebab-case.
/// Fixed capacity (kMax values), no allocation; copying is O(kMax).
class Diagnostics {
 public:
  static constexpr int kMax = 32;
  struct Value {
    const char* name = nullptr;  ///< a string with static storage (a literal)
    double value = 0;
  };
  /// Sets `name` (static storage) to `v`, replacing a value of that name; beyond kMax names the
  /// value is dropped.
  void set(const char* name, double v) noexcept {
    for (int i = 0; i < n_; ++i)
      if (std::string_view(v_[i].name) == name) {
        v_[i].value = v;
        return;
      }
    if (n_ < kMax) v_[n_++] = {name, v};
  }
  /// The value called `name`, NaN when the method does not report it.
  double get(std::string_view name) const noexcept {
    for (int i = 0; i < n_; ++i)
      if (name == v_[i].name) return v_[i].value;
    return std::numeric_limits<double>::quiet_NaN();
  }
  bool has(std::string_view name) const noexcept {
    for (int i = 0; i < n_; ++i)
      if (name == v_[i].name) return true;
    return false;
  }
  const Value* begin() const noexcept { return v_; }
  const Value* end() const noexcept { return v_ + n_; }
  int size() const noexcept { return n_; }

 private:
  Value v_[kMax];
  int n_ = 0;
};

/// A rule that turns one diagnostic into a note at the end of a run (DiagnosticNotes): the
/// frames from `first_frame` on whose value is below `below` are counted, and when they are at
/// least `share` of those frames the note `text` is given, "{share}" in it replaced by the
/// share counted in percent ("93 %"). An empty text: no rule.
struct DiagnosticRule {
  std::string_view text = {};
  double below = 0;
  double share = 1;           ///< in (0, 1]
  long long first_frame = 0;  ///< frames before it are not counted (e.g. frame 0 learns nothing)
};

/// One diagnostic a method declares: what its value means, in which unit, and how the report
/// draws it. Methods declare a static table of these (the strings have static storage).
struct DiagnosticSpec {
  std::string_view name = {};     ///< kebab-case, as Diagnostics::get and the GStreamer messages
  std::string_view unit = {};     ///< e.g. "DN^2", "px", "1" (dimensionless), "0 or 1" (a flag)
  std::string_view meaning = {};  ///< one line
  /// The report figure that plots it (its file is "<figure>.png"): the diagnostics of one
  /// figure are its panels, side by side; empty: a figure of its own named by column().
  std::string_view figure = {};
  std::string_view figure_title = {};  ///< the figure's title (the first panel's is used)
  /// The diagnostic that is the same quantity at the probe pixel, drawn in this one's panel.
  std::string_view probe = {};
  /// Reported only when the corrector has a probe pixel (MethodContext::probe_x/y).
  bool probe_only = false;
  DiagnosticRule rule{};
  /// The snake_case name: the column of `irnuc correct --stats` and the key in Python.
  std::string column() const {
    std::string s(name);
    for (char& c : s)
      if (c == '-') c = '_';
    return s;
  }
};

/// The readable state of a corrector, as views into its own memory (valid until the next
/// process() call or destruction). Views a method does not have are empty.
struct CorrectorState {
  ConstView<float> gain;     ///< estimated per-pixel gain A (unitless, ≈1)
  ConstView<float> bias;     ///< estimated per-pixel bias B (DN)
  ConstView<float> p_gain;   ///< covariance P_AA
  ConstView<float> p_cross;  ///< covariance P_AB
  ConstView<float> p_bias;   ///< covariance P_BB
};

struct Calibration;

/// A scene-based NUC method for a fixed frame shape, made by make_corrector() or
/// restore_corrector(). Built once (parameters validated, all memory allocated); then process()
/// per frame, in order, allocating nothing.
///
/// Bad pixels (docs/methods.md, "Bad pixels"): every method shares one stage in process(). A
/// sample is bad when it is not finite (NaN, ±Inf in f32 input) or its pixel is marked in the
/// static map (set_bad_pixels). A bad sample is replaced by the mean of the valid samples in the
/// smallest window around it (3×3, 5×5, 9×9, … up to the frame) before the method sees the
/// frame, so it does not pollute local means; the method's per-pixel state at bad pixels is
/// restored after the step (they learn nothing); and their output is the mean of the valid
/// outputs around them. Other pixels are untouched. Frames without bad samples cost one
/// finite-check pass (f32 only); the stage's scratch (about 22 bytes per pixel plus one copy of
/// the per-pixel state) is allocated once, by set_bad_pixels or the first frame with a bad
/// sample.
class Corrector {
 public:
  virtual ~Corrector();
  /// Corrects one frame. `in` is u8, u16 or f32 with the corrector's shape; `out` has the same
  /// shape and may not alias `in`. Throws irnuc::InvalidArgument on a shape mismatch (before
  /// anything changes). Non-finite samples and mapped pixels go through the bad-pixel stage;
  /// the output is finite wherever the method's is on finite data. Cost: the method's step,
  /// O(W·H) for every method here, plus O(W·H) for a frame with bad samples.
  virtual void process(AnyConstView in, FrameView<float> out) = 0;
  /// Static bad-pixel map of the corrector's shape: nonzero marks a bad pixel (dead, hot,
  /// blinking), treated on every later frame as a non-finite sample is. An empty view clears
  /// the map. Throws InvalidArgument on a shape mismatch. O(W·H); allocates the stage once.
  virtual void set_bad_pixels(ConstView<std::uint8_t> map) = 0;
  /// Number of pixels in the static map (0 when none is set).
  virtual long long static_bad_pixels() const noexcept = 0;
  /// Bad samples (non-finite or mapped) in the last processed frame.
  virtual long long last_bad_samples() const noexcept = 0;
  /// Diagnostics of the last processed frame (none before the first).
  virtual Diagnostics diagnostics() const = 0;
  /// The current state.
  virtual CorrectorState state() const = 0;
  /// Method name as registered.
  virtual std::string name() const = 0;
  /// The parameters actually in use (defaults and derived "auto" values resolved; derived values
  /// appear after the first frame).
  virtual ParamMap effective_params() const = 0;
  virtual int width() const noexcept = 0;
  virtual int height() const noexcept = 0;
  /// Frames processed so far.
  virtual long long frames() const noexcept = 0;
  /// A copy of the complete mutable state (everything the next frames depend on), so that a
  /// corrector given it by load_state() continues bit for bit. Cost O(W·H) copies.
  virtual SavedState save_state() const = 0;
  /// Continues from `s` (from save_state() of a corrector of the same method, shape and
  /// parameters; data-derived parameters are taken from `s`, shared ones such as threads may
  /// differ). Throws DataError naming what differs (method, shape, a parameter, a block's name
  /// or size, a non-finite value) before anything changes.
  virtual void load_state(const SavedState& s) = 0;
  /// Warm start from a two-point calibration (corrected = gain·Y + offset), Kalman methods
  /// only: the filter starts at A = 1/gain, B = −offset/gain with P = kWarmStartVariance × the
  /// prior variances (σ_A², σ_B², derived from the first frame as usual) instead of x0 = [1, 0];
  /// pixels with gain ≤ 0 (dead) keep the cold start. Call before the first frame. Throws
  /// InvalidArgument for another method, a started corrector or another shape.
  virtual void warm_start(const Calibration& cal) = 0;

 protected:
  Corrector() = default;
  Corrector(const Corrector&) = delete;
  Corrector& operator=(const Corrector&) = delete;
};

/// Extra inputs some methods need that are not numbers (the core does no file I/O).
struct MethodContext {
  const Calibration* calibration = nullptr;  ///< required by "two-point"
  int probe_x = -1, probe_y = -1;            ///< probe pixel for Diagnostics (-1: none)
};

/// A registered method: name, one-line summary, citation, parameter table and factory. Each
/// method declares its own in its source file; methods() lists them.
struct MethodInfo {
  std::string name;
  std::string summary;
  std::string citation;
  std::vector<ParamSpec> params;
  /// The method reports probe-pixel diagnostics (MethodContext::probe_x/y); others refuse a
  /// probe.
  bool probe = false;
  /// The per-frame diagnostics the method reports, in their column order (probe_only ones
  /// only with a probe pixel).
  std::vector<DiagnosticSpec> diagnostics;
  /// The method needs MethodContext::calibration (two-point); lists of methods to try on a
  /// sequence (compare's default) leave it out unless a calibration is given.
  bool needs_calibration = false;
  /// Validates the parameters a caller gave (unknown, out of range, or without effect in the
  /// configuration they make: InvalidArgument) and returns them with the defaults filled in
  /// ("auto" ones left absent).
  std::function<ParamMap(const ParamMap& given)> resolve;
  /// Spatial reach, for splitting a frame into tiles: from the resolved parameters (defaults
  /// and data-derived values filled in), the half-width in pixels of the input neighbourhood
  /// that decides one output pixel over the whole sequence. A tile corrected with this halo
  /// around it, and the derived ("auto") parameters of the whole first frame given explicitly,
  /// equals the whole-frame correction. Empty when a stage needs the whole frame.
  std::function<int(const ParamMap& resolved)> halo;
  /// With an empty halo: the stage that needs the whole frame (one phrase, for error messages
  /// and docs); empty otherwise.
  std::string whole_frame_stage;
  /// An upper bound of the bytes a corrector of the method allocates for width×height frames
  /// with the parameters a caller gave (validated as by resolve): its construction, the peak of
  /// any frame (the first one's scratch included) and the bad-pixel stage (built on the first
  /// bad sample). Declared by the method itself; within a small factor of the real allocation
  /// (tests/memory checks both). Lets a front end refuse a frame size before allocating. O(1).
  std::function<std::uint64_t(int width, int height, const ParamMap& given)> working_bytes;
  /// Builds the method for width×height from the parameters a caller gave (validated as by
  /// resolve).
  std::function<std::unique_ptr<Corrector>(int width, int height, const ParamMap& given,
                                           const MethodContext& ctx)>
      make;
  /// For a method whose state is its calibration (two-point): fills `cal` from the blocks of
  /// saved state `s` of it (DataError when it lacks them), so that restore_corrector() needs
  /// no calibration; empty for the others. O(pixels).
  std::function<void(const SavedState& s, Calibration& cal)> calibration_of_state;
};

/// All registered methods, in a stable order; the first is the default.
const std::vector<MethodInfo>& methods();
/// The method used when none is named ("kalman-robust"): the first of methods().
const std::string& default_method_name();
/// The method called `name`; throws irnuc::InvalidArgument listing the known names otherwise.
const MethodInfo& method(const std::string& name);
/// A corrector built from a saved state: its method, shape and parameters (`overrides` may
/// change the shared ones, e.g. threads), then load_state(). A two-point state carries its own
/// calibration. Throws DataError (unknown method, inconsistent state) or InvalidArgument.
std::unique_ptr<Corrector> restore_corrector(const SavedState& s, const ParamMap& overrides = {},
                                             const MethodContext& ctx = {});

/// The diagnostics of `m` a corrector reports, in column order: all declared ones, the
/// probe_only ones only `with_probe`. These are the columns of `irnuc correct --stats` after
/// "frame", Python's stats and the GStreamer element's messages.
std::vector<DiagnosticSpec> reported_diagnostics(const MethodInfo& m, bool with_probe);

/// The end-of-run notes of a method's diagnostic rules (DiagnosticRule): add() every frame's
/// diagnostics, then notes(). O(number of rules) per frame, no allocation after construction.
class DiagnosticNotes {
 public:
  explicit DiagnosticNotes(const MethodInfo& m);
  /// Counts the diagnostics `d` of input frame `frame` (0-based, frames processed before it).
  void add(long long frame, const Diagnostics& d) noexcept;
  /// One line per rule that fired, "<method>: <text>", e.g. "kalman-mr: no usable shift in 93 %
  /// of frames: ...".
  std::vector<std::string> notes() const;

 private:
  struct Count {
    DiagnosticSpec spec;
    long long seen = 0, counted = 0;
  };
  std::string method_;
  std::vector<Count> counts_;
};

/// The fraction of the prior variance a warm start keeps (P0 = 0.01·diag(σ_A², σ_B²)).
inline constexpr double kWarmStartVariance = 0.01;

/// Validates `params` against the method's table and builds it for width×height. A probe in
/// `ctx` for a method without probe diagnostics is refused (InvalidArgument).
std::unique_ptr<Corrector> make_corrector(const std::string& name, int width, int height,
                                          const ParamMap& params = {},
                                          const MethodContext& ctx = {});

/// make_corrector() from a method's parameter struct P (KalmanParams, CsParams, …): the fields
/// that differ from a default-constructed P are given; P's probe_x/probe_y, when it has them
/// and they are set, become the context's probe pixel.
template <class P>
requires requires { P::table(); }
std::unique_ptr<Corrector> make_corrector(const std::string& name, int width, int height,
                                          const P& params, MethodContext ctx = {}) {
  if constexpr (requires { params.probe_x; }) {
    if (params.probe_x >= 0 || params.probe_y >= 0) {
      ctx.probe_x = params.probe_x;
      ctx.probe_y = params.probe_y;
    }
  }
  return make_corrector(name, width, height, P::table().changed(params), ctx);
}

}  // namespace irnuc
