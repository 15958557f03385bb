// SPDX-License-Identifier: Apache-2.0
// The one streaming interface every NUC method implements, and the registry that makes methods
// by name.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "irnuc/frame.hpp"
#include "irnuc/params.hpp"
#include "irnuc/state.hpp"

namespace irnuc {

namespace detail {
class BadPixelStage;
}

/// Per-frame diagnostics of the last processed frame (the paper's Figs 3, 6, 9). Values a method
/// does not have are NaN. Means are over all pixels.
struct Diagnostics {
  double mean_p_gain;  ///< mean over pixels of P_AA (gain variance, gain units²)
  double mean_p_bias;  ///< mean of P_BB (bias variance, DN²)
  double mean_k_gain;  ///< mean of K_A (gain update per DN of innovation)
  double mean_k_bias;  ///< mean of K_B (dimensionless)
  double probe_p_gain, probe_p_bias, probe_k_gain, probe_k_bias;  ///< at the probe pixel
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

/// A scene-based NUC method for a fixed frame shape. Built once (parameters validated in the
/// constructor, all memory allocated there); then process() per frame, in order, allocating
/// nothing.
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
  void process(AnyConstView in, FrameView<float> out);
  /// Static bad-pixel map of the corrector's shape: nonzero marks a bad pixel (dead, hot,
  /// blinking), treated on every later frame as a non-finite sample is. An empty view clears
  /// the map. Throws InvalidArgument on a shape mismatch. O(W·H); allocates the stage once.
  void set_bad_pixels(ConstView<std::uint8_t> map);
  /// Number of pixels in the static map (0 when none is set).
  long long static_bad_pixels() const noexcept;
  /// Bad samples (non-finite or mapped) in the last processed frame.
  long long last_bad_samples() const noexcept { return last_bad_; }
  /// Diagnostics of the last processed frame.
  virtual Diagnostics diagnostics() const;
  /// The current state.
  virtual CorrectorState state() const { return {}; }
  /// Method name as registered.
  virtual std::string name() const = 0;
  /// The parameters actually in use (defaults and derived "auto" values resolved; derived values
  /// appear after the first frame).
  virtual ParamMap effective_params() const = 0;
  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  /// Frames processed so far.
  long long frames() const noexcept { return frames_; }
  /// A copy of the complete mutable state (everything the next frames depend on), so that a
  /// corrector given it by load_state() continues bit for bit. Cost O(W·H) copies.
  SavedState save_state() const;
  /// Continues from `s` (from save_state() of a corrector of the same method, shape and
  /// parameters; data-derived parameters are taken from `s`, shared ones such as threads may
  /// differ). Throws DataError naming what differs (method, shape, a parameter, a block's name
  /// or size, a non-finite value) before anything changes.
  void load_state(const SavedState& s);
  /// Warm start from a two-point calibration (corrected = gain·Y + offset), Kalman methods
  /// only: the filter starts at A = 1/gain, B = −offset/gain with P = kWarmStartVariance × the
  /// prior variances (σ_A², σ_B², derived from the first frame as usual) instead of x0 = [1, 0];
  /// pixels with gain ≤ 0 (dead) keep the cold start. Call before the first frame. Throws
  /// InvalidArgument for another method, a started corrector or another shape.
  virtual void warm_start(const Calibration& cal);

 protected:
  /// Throws InvalidArgument for an empty shape.
  Corrector(int width, int height);
  /// One frame of the method, shapes already checked; frames() counts the frames before it.
  /// `in` holds finite samples only (the bad-pixel stage replaced the others).
  virtual void step(AnyConstView in, FrameView<float> out) = 0;
  /// Lists every block of the mutable state to `v`, in a fixed order (save and load share it).
  /// The default refuses (InvalidArgument): a method without it cannot be saved.
  virtual void visit_state(StateVisitor& v);
  /// Called after load_state() wrote the blocks (rebuilds pointers or values derived from them).
  virtual void state_loaded() {}

  /// The per-pixel planes of what the method learns (width×height, contiguous, row-major):
  /// the bad-pixel stage saves them at bad pixels before step() and restores them after.
  struct LearntPlanes {
    static constexpr int kMax = 12;
    float* f[kMax] = {};
    double* d[kMax] = {};
    int nf = 0, nd = 0;
    void add(float* p) noexcept {
      if (p && nf < kMax) f[nf++] = p;
    }
    void add(double* p) noexcept {
      if (p && nd < kMax) d[nd++] = p;
    }
  };
  /// Lists the method's learnt per-pixel planes (default: none, a stateless method). Called by
  /// the bad-pixel stage once per frame with bad samples; the pointers must stay valid for the
  /// corrector's life.
  virtual void learnt_planes(LearntPlanes& planes) { (void)planes; }
  int width_, height_;

 private:
  friend class detail::BadPixelStage;
  std::unique_ptr<detail::BadPixelStage> bad_;
  long long frames_ = 0;
  long long last_bad_ = 0;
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
  /// Builds the method for width×height from the parameters a caller gave (validated as by
  /// resolve).
  std::function<std::unique_ptr<Corrector>(int width, int height, const ParamMap& given,
                                           const MethodContext& ctx)>
      make;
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

/// The fraction of the prior variance a warm start keeps (P0 = 0.01·diag(σ_A², σ_B²)).
inline constexpr double kWarmStartVariance = 0.01;

/// Validates `params` against the method's table and builds it for width×height. A probe in
/// `ctx` for a method without probe diagnostics is refused (InvalidArgument).
std::unique_ptr<Corrector> make_corrector(const std::string& name, int width, int height,
                                          const ParamMap& params = {},
                                          const MethodContext& ctx = {});

}  // namespace irnuc
