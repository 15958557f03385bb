// SPDX-License-Identifier: Apache-2.0
// Internal: the bad-pixel stage every Corrector runs in process() (docs/methods.md, "Bad
// pixels").
#pragma once

#include <cstdint>
#include <vector>

#include "framework/corrector_base.hpp"
#include "irnuc/frame.hpp"

namespace irnuc::detail {

/// True when any sample of `in` is NaN or ±Inf. One branch-light pass (an OR of exponent tests
/// per row, vectorised by the compiler), O(W·H).
bool any_nonfinite(ConstView<float> in) noexcept;

/// Replaces each listed sample of `v` (width×height, row stride `stride`) by the mean of the
/// valid samples (bad[i] == 0 and finite) in the smallest window of half-width 1, 2, 4, 8, …
/// around it that holds one; `fallback` where the frame holds none. `isum`/`icnt` are scratch of
/// (width+1)·(height+1) entries. Returns the mean of the frame's valid samples (`fallback` when
/// there are none). O(W·H + bad·log(max(W, H))).
double fill_from_neighbours(float* v, std::ptrdiff_t stride, int width, int height,
                            const std::uint8_t* bad, const std::int32_t* list, std::size_t n,
                            float fallback, double* isum, std::int32_t* icnt) noexcept;

/// The stage's state and scratch, allocated once per corrector (with room to keep `planes`).
class BadPixelStage {
 public:
  BadPixelStage(int width, int height, const LearntPlanes& planes);
  /// What the stage allocates for width×height frames whose learnt planes take `learnt` bytes
  /// (its map, lists, integral images and the copy of those planes).
  static std::uint64_t working_bytes(int width, int height, std::uint64_t learnt) noexcept {
    const std::uint64_t n = static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height);
    const std::uint64_t ni = (static_cast<std::uint64_t>(width) + 1) * (height + 1u);
    return learnt + n * (2 * sizeof(std::uint8_t) + sizeof(std::int32_t) + sizeof(float)) +
           ni * (sizeof(double) + sizeof(std::int32_t)) + sizeof(BadPixelStage);
  }
  /// Sets (or clears, with an empty view) the static map; returns the number of mapped pixels.
  long long set_map(ConstView<std::uint8_t> map);
  long long mapped() const noexcept { return mapped_; }
  /// One frame through the stage and `c`'s step; returns the number of bad samples.
  long long run(CorrectorBase& c, AnyConstView in, FrameView<float> out);

 private:
  int w_, h_;
  long long mapped_ = 0;
  float last_mean_ = 0;  // mean of the last frame's valid samples: the fill of an all-bad frame
  std::vector<std::uint8_t> map_, bad_;
  std::vector<std::int32_t> list_;
  std::vector<float> y_;
  std::vector<double> isum_;
  std::vector<std::int32_t> icnt_;
  std::vector<float> save_f_;
  std::vector<double> save_d_;
};

}  // namespace irnuc::detail
