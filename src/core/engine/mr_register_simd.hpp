// SPDX-License-Identifier: Apache-2.0
// Internal: the per-pixel sums of the translation registration (mr_register), in Highway SIMD,
// bit for bit its scalar loops.
#pragma once

namespace irnuc::detail {

/// Mean absolute difference of cur(x) and prev(x + (ix, iy)) over the common interior `m`
/// pixels in from the border, for the 7 shifts ix = gx − 3 .. gx + 3 at one iy, into cost[0..7)
/// (infinite where the interior is under 4 pixels across). Each shift's sum runs over the rows
/// then the columns in order, as one scalar loop per shift does. O(w·h).
void integer_costs(const float* p, const float* c, int w, int h, int gx, int iy, int m,
                   double* cost) noexcept;

/// The Gauss-Newton sums of one iteration over rows [gy0, gy1) and columns [gx0, gx1): at each
/// pixel the residual res = c(x) − (bilinear prev at x + (nx, ny) with weights w00, w10, w01,
/// w11) and the central gradients gx, gy of c; a pixel whose |res| exceeds clip is left out.
/// s[0..6) = Σ gx², Σ gx·gy, Σ gy², Σ gx·res, Σ gy·res, Σ |res| (each in 8 chains of the
/// columns x − gx0 mod 8 combined in a fixed tree, the same on every SIMD target); `used`
/// counts the pixels kept. O(pixels).
void lk_sums(const float* p, const float* c, int w, int gx0, int gx1, int gy0, int gy1, int nx,
             int ny, const double* weights, double clip, double* s, long long& used) noexcept;

}  // namespace irnuc::detail
