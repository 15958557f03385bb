// SPDX-License-Identifier: Apache-2.0
// Internal: the inner loops of the separable Gaussian and of the box mean's column sums and
// quotients (rival_filters), in Highway SIMD.
#pragma once

namespace irnuc::detail {

/// t[x] = (Σ_k taps[k]·row[x + k − r]) / all for x in [ia, ib), the taps summed in order k =
/// 0..2r for each x (a multiply then an add, no fused multiply-add), bit for bit the scalar
/// loop. row[ia − r .. ib + r) must exist. O((ib − ia)·r).
void gaussian_row_interior(const float* row, float* t, int ia, int ib, const float* taps, int r,
                           float all) noexcept;

/// o[x] = Σ_yy (taps[yy − lo]·inv)·tmp[yy·w + x] over yy = lo..hi, summed in that order
/// from 0 (a multiply then an add): bit for bit o filled with 0, then o += g·row for each row.
/// O(w·(hi − lo)).
void gaussian_column(const float* tmp, float* o, int w, int lo, int hi, const float* taps,
                     float inv) noexcept;

/// o[x] = in[x] − float(s[x] / (rows·cols[x])) for x in [0, n): the division in double,
/// correctly rounded on every target, then rounded to float. rows·cols[x] must be exact; o may
/// be in. O(n).
void subtract_quotients(float* o, const float* in, const double* s, const double* cols, double rows,
                        int n) noexcept;

/// One row's step of a box mean's column running sums: o[x] = (p[x] + a[x]) − s[x] for x in
/// [0, n), in double, with a missing (null) row left out of the sum; o may be p. Bit for bit
/// the scalar loop on every target. O(n).
void column_sum_step(const double* p, const float* a, const float* s, double* o, int n) noexcept;

}  // namespace irnuc::detail
