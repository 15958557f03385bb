// SPDX-License-Identifier: Apache-2.0
// Internal: the per-row passes of the structured method's pair update, in Highway SIMD.
#pragma once

#include <cstddef>

namespace irnuc::detail {

/// The scene's slopes along one row of a smoothed plane, from its rows above (u), at (c) and
/// below (d): for x in [x0, x1), with sx = c[x + 1] − c[x − 1] and sy = d[x] − u[x],
/// qx[x] = 0.5·sx, qy[x] = 0.5·sy and r[x] = hx·sx + hy·sy (multiplies then adds, no fused
/// multiply-add): bit for bit the scalar loop on every target. c[x0 − 1 .. x1] must exist; the
/// outputs may not overlap the inputs. O(x1 − x0).
void pair_slopes_row(const float* u, const float* c, const float* d, float hx, float hy, float* r,
                     float* qx, float* qy, int x0, int x1) noexcept;

/// One row of a pair's residual under a learner's estimate: for x in [x0, x1),
/// e[x] = ((((yc[x] − yp[x]) − sp[x]) − (g1[x] − g2[x])) − (c1[x] − c2[x])) − dr − (h1[x] − h2[x])
/// (this frame's and the paired frame's input, the sub-pixel term, grains, column offsets, the
/// rows' offset difference and shadings; the paired frame's pointers already at x + d), and
/// q[x] = qx[x]² + qy[x]² (the paired place's squared slope). With a gain (a1 non-null),
/// e[x] −= (a1[x] − a2[x])·(u[x] − lvl) after. Bit for bit the scalar expressions on every
/// target. O(x1 − x0).
void pair_residual_row(const float* yc, const float* yp, const float* sp, const float* g1,
                       const float* g2, const float* c1, const float* c2, float dr, const float* h1,
                       const float* h2, const float* qx, const float* qy, const float* a1,
                       const float* a2, const float* u, float lvl, float* e, float* q, int x0,
                       int x1) noexcept;

/// The weighing of one pair-residual row of w pixels: q[x] (a squared slope) becomes the
/// pixel's weight v = 1/(1 + kq·q[x]); a residual with |e[x]| ≤ lim adds v·e[x] to cs[x] and
/// to ps[x mod 8], and v to cc[x] and to pc[x mod 8] (the pixels past the last multiple of 8 to
/// ps[0] and pc[0]); any other (an outlier, NaN) adds 0 and becomes NaN. Each partial sum
/// takes its pixels in increasing x: bit for bit the scalar loop on every target. O(w).
void pair_weigh_row(float* e, float* q, float lim, float kq, float* cs, float* cc, float* ps,
                    float* pc, int w) noexcept;

/// One row of a pair's update of a per-pixel plane: for x in [x0, x1),
/// o[x] = (g·wt[x])·((e[x] − r) − cf[x]) where e[x] is a number and 0 where it is NaN; with a
/// scene level u (u[x] the paired pixel's), that times (u[x] − lvl). Bit for bit the scalar
/// expression on every target. O(x1 − x0).
void pair_update_row(const float* e, const float* wt, const float* cf, float r, float g,
                     const float* u, float lvl, float* o, int x0, int x1) noexcept;

/// The residual-shift fit's sums over one residual row: for x in [x0, x1) where
/// |e[x]| ≤ lim (not NaN), with gx = qx[x], gy = qy[x], v = e[x] in double, adds gx², gy²,
/// gx·gy, gx·v and gy·v to acc[4k + (x − x0) mod 4] for k = 0..4 (20 doubles: four partial
/// sums of each, in increasing x). The same sums on every target. O(x1 − x0).
void residual_shift_row_sums(const float* e, const float* qx, const float* qy, float lim, int x0,
                             int x1, double* acc) noexcept;

/// One row of the applied correction: a[x] = ((r + cx[x]) + wg·(ga[x] + gb[x])) +
/// ws·(sa[x] + sb[x]) for x in [0, n) (the two estimates' grains and shadings, weighted, on the
/// row's and column's offsets). Bit for bit the scalar expression on every target. O(n).
void applied_row(float r, const float* cx, float wg, const float* ga, const float* gb, float ws,
                 const float* sa, const float* sb, float* a, int n) noexcept;

/// The applied gain: g[i] = 1 + clamp(wa·(aa[i] + ab[i]), lo, hi) for i in [0, n), bit for bit
/// the scalar expression for finite values. O(n).
void applied_gain(float wa, const float* aa, const float* ab, float lo, float hi, float* g,
                  std::size_t n) noexcept;

/// Σ v[i] over [0, n) in double through four partial sums (i mod 4, the values past the last
/// multiple of 4 in the first), combined as (s0 + s1) + (s2 + s3): the same bits on every
/// target. O(n).
double sum_floats(const float* v, std::size_t n) noexcept;

/// One row of a plane's pair update: g[x] = (g[x] − b[x]) + a[x] when sub_first, else
/// (g[x] + a[x]) − b[x], with b[x] = bs[x] for x in [lo, hi) and 0 elsewhere, for x in [0, w);
/// returns sum_floats of the new row. Bit for bit the scalar loops on every target. O(w).
double plane_update_row(float* g, const float* a, const float* bs, int lo, int hi, bool sub_first,
                        int w) noexcept;

}  // namespace irnuc::detail
