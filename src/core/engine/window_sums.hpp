// SPDX-License-Identifier: Apache-2.0
// Internal: entry points of the clipped window-sum engine (window_sums-inl.hpp) as a whole, for
// tests and benchmarks; the kernels call the engine inline.
#pragma once

#include "engine/kalman_kernel.hpp"
#include "irnuc/frame.hpp"

namespace irnuc::detail {

/// For rows [y0, y1) of `in`: sum[i] = Σ in and (when `sq` is not null) sq[i] = Σ in² over the
/// (2r+1)² window around pixel i clipped to the frame, i = y·width + x, dense width×height
/// planes. Integer samples: exact (radius ≤ 63); f32: double sums in the Kalman kernel's
/// order for this target. `ws` is KalmanWorkspace(width, r, squares = sq != nullptr).
/// SIMD with runtime dispatch; noexcept, no allocation.
void window_sums(AnyConstView in, int r, int y0, int y1, KalmanWorkspace& ws, double* sum,
                 double* sq) noexcept;
/// window_sums on one lane (the scalar reference's engine): bit for bit window_sums for u8/u16.
void window_sums_scalar(AnyConstView in, int r, int y0, int y1, KalmanWorkspace& ws, double* sum,
                        double* sq) noexcept;

}  // namespace irnuc::detail
