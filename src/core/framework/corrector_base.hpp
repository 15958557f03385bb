// SPDX-License-Identifier: Apache-2.0
// Internal: the subclass protocol behind irnuc::Corrector — the shared process() with its
// bad-pixel stage, save/load over one state visit, and the hooks a method fills in.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "irnuc/corrector.hpp"

namespace irnuc::detail {

class BadPixelStage;

/// The per-pixel planes of what a method learns (width×height, contiguous, row-major): the
/// bad-pixel stage saves them at bad pixels before the step and restores them after.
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

/// Everything of a Corrector that does not depend on the method. Methods derive through
/// MethodCorrector<M> (method_def.hpp), never directly.
class CorrectorBase : public Corrector {
 public:
  ~CorrectorBase() override;
  void process(AnyConstView in, FrameView<float> out) final;
  void set_bad_pixels(ConstView<std::uint8_t> map) final;
  long long static_bad_pixels() const noexcept final;
  long long last_bad_samples() const noexcept final { return last_bad_; }
  Diagnostics diagnostics() const final { return diag_; }
  int width() const noexcept final { return width_; }
  int height() const noexcept final { return height_; }
  long long frames() const noexcept final { return frames_; }
  SavedState save_state() const final;
  void load_state(const SavedState& s) final;

 protected:
  /// Throws InvalidArgument for an empty shape.
  CorrectorBase(int width, int height);
  /// One frame of the method, shapes already checked; frames() counts the frames before it.
  /// `in` holds finite samples only (the bad-pixel stage replaced the others).
  virtual void step(AnyConstView in, FrameView<float> out) = 0;
  /// Lists every block of the mutable state to `v`, in a fixed order (save and load share it).
  /// The default refuses (InvalidArgument): a method without it cannot be saved.
  virtual void visit_state(StateVisitor& v);
  /// Called after load_state() wrote the blocks (rebuilds pointers or values derived from them).
  virtual void state_loaded() {}
  /// Lists the learnt per-pixel planes (default: none). Called by the bad-pixel stage when it is
  /// built and once per frame with bad samples; the pointers stay valid for the corrector's life.
  virtual void learnt_planes(LearntPlanes& planes) { (void)planes; }
  /// Returns when the method's state holds everything of the frames stepped so far (a method
  /// may go on learning from a frame after its step returned; default: nothing runs behind).
  /// The bad-pixel stage calls it before it puts the bad pixels' learnt values back.
  virtual void settle() {}
  int width_, height_;
  Diagnostics diag_;

 private:
  friend class BadPixelStage;
  void make_stage();
  std::unique_ptr<BadPixelStage> bad_;
  long long frames_ = 0;
  long long last_bad_ = 0;
};

}  // namespace irnuc::detail
