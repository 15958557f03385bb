// SPDX-License-Identifier: Apache-2.0
// Internal: the inner loops of the separable Gaussian and of the box mean's quotients
// (rival_filters), in Highway SIMD.
#pragma once

namespace irnuc::detail {

/// t[x] = (Σ_k taps[k]·row[x + k − r]) / all for x in [ia, ib), the taps summed in order k =
/// 0..2r for each x (a multiply then an add, no fused multiply-add), bit for bit the scalar
/// loop. row[ia − r .. ib + r) must exist. O((ib − ia)·r).
void gaussian_row_interior(const float* row, float* t, int ia, int ib, const float* taps, int r,
                           float all) noexcept;

/// o[x] += g·t[x] for x in [0, n) (a multiply then an add). O(n).
void add_scaled(float* o, const float* t, float g, int n) noexcept;

/// o[x] −= float(s[x] / (rows·cols[x])) for x in [0, n): the division in double, correctly
/// rounded on every target, then rounded to float. rows·cols[x] must be exact. O(n).
void subtract_quotients(float* o, const double* s, const double* cols, double rows, int n) noexcept;

}  // namespace irnuc::detail
