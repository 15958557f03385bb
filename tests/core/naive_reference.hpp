// SPDX-License-Identifier: Apache-2.0
// Test-only naive references: the clipped box mean and the paper's eqs 5–7 in double precision,
// written as plainly as the equations, to compare the fast implementations against.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace irnuc::test {

/// Mean of f over the (2r+1)² window clipped to the image, by direct summation.
template <class T>
std::vector<double> naive_box_mean(const std::vector<T>& f, int w, int h, int r) {
  std::vector<double> out(static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0;
      int n = 0;
      for (int yy = std::max(0, y - r); yy <= std::min(h - 1, y + r); ++yy)
        for (int xx = std::max(0, x - r); xx <= std::min(w - 1, x + r); ++xx) {
          s += static_cast<double>(f[static_cast<std::size_t>(yy) * w + xx]);
          ++n;
        }
      out[static_cast<std::size_t>(y) * w + x] = s / n;
    }
  return out;
}

/// The paper's filter, per pixel, in double: F = H P Hᵀ + R, K = Φ P Hᵀ / F,
/// x ← Φx + K(Y − Hx), P ← Φ(P − P Hᵀ H P / F)Φᵀ + Q; output (Y − B)/A.
struct NaiveKalman {
  int w, h, r;
  double alpha, beta, R, qa, qb;
  std::vector<double> A, B, Paa, Pab, Pbb;

  NaiveKalman(int w_, int h_, int mask, double alpha_, double beta_, double sa, double sb,
              double R_, double qa_, double qb_)
      : w(w_),
        h(h_),
        r(mask / 2),
        alpha(alpha_),
        beta(beta_),
        R(R_),
        qa(qa_),
        qb(qb_),
        A(static_cast<std::size_t>(w_) * h_, 1.0),
        B(A.size(), 0.0),
        Paa(A.size(), sa * sa),
        Pab(A.size(), 0.0),
        Pbb(A.size(), sb * sb) {}

  template <class T>
  std::vector<double> step(const std::vector<T>& y) {
    const std::vector<double> t = naive_box_mean(y, w, h, r);
    std::vector<double> out(y.size());
    for (std::size_t i = 0; i < y.size(); ++i) {
      const double H0 = t[i], H1 = 1.0;
      const double ph0 = Paa[i] * H0 + Pab[i] * H1;  // P Hᵀ
      const double ph1 = Pab[i] * H0 + Pbb[i] * H1;
      const double F = H0 * ph0 + H1 * ph1 + R;
      const double K0 = alpha * ph0 / F, K1 = beta * ph1 / F;
      const double innov = static_cast<double>(y[i]) - (H0 * A[i] + H1 * B[i]);
      A[i] = alpha * A[i] + K0 * innov;
      B[i] = beta * B[i] + K1 * innov;
      const double m00 = Paa[i] - ph0 * ph0 / F, m01 = Pab[i] - ph0 * ph1 / F,
                   m11 = Pbb[i] - ph1 * ph1 / F;
      Paa[i] = alpha * alpha * m00 + qa;
      Pab[i] = alpha * beta * m01;
      Pbb[i] = beta * beta * m11 + qb;
      out[i] = (static_cast<double>(y[i]) - B[i]) / A[i];
    }
    return out;
  }
};

}  // namespace irnuc::test
