// SPDX-License-Identifier: Apache-2.0
// Test-only synthetic 14-bit sequences: a smooth translating scene through per-pixel gain and bias.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "irnuc/kalman.hpp"
#include "irnuc/simulate.hpp"

namespace irnuc::test {

// A smooth scene translating at (vx, vy) pixels per frame, seen through per-pixel gain (σ 5%)
// and bias (σ 300 DN), with 3 DN temporal noise, rounded and clipped to 14 bits. `fine` is the
// amplitude (DN) of a third, finer scene term (0: none). `truth` is the scene of the last
// generated frame. The random draws depend only on the seed and the call order.
struct Seq14 {
  int w, h;
  double vx, vy, fine;
  std::vector<double> gain, bias, truth;
  std::mt19937 rng;
  Seq14(int w_, int h_, unsigned seed, double vx_, double vy_, double fine_)
      : w(w_),
        h(h_),
        vx(vx_),
        vy(vy_),
        fine(fine_),
        gain(static_cast<std::size_t>(w_) * h_),
        bias(gain.size()),
        truth(gain.size()),
        rng(seed) {
    std::normal_distribution<double> g(1.0, 0.05), b(0.0, 300.0);
    for (auto& v : gain) v = g(rng);
    for (auto& v : bias) v = b(rng);
  }
  std::vector<std::uint16_t> frame(int k) {
    std::normal_distribution<double> noise(0.0, 3.0);
    std::vector<std::uint16_t> f(gain.size());
    const double dx = vx * k, dy = vy * k;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        // With fine = 0 the last term adds ±0.0, which leaves t bit-for-bit unchanged.
        const double t = 8000 + 2500 * std::sin(0.11 * (x + dx)) * std::cos(0.07 * (y + dy)) +
                         800 * std::sin(0.031 * (x + y + dx)) +
                         fine * std::cos(0.05 * (x - 0.6 * y - dy));
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        truth[i] = t;
        f[i] = static_cast<std::uint16_t>(
            std::clamp(std::round(gain[i] * t + bias[i] + noise(rng)), 0.0, 16383.0));
      }
    return f;
  }
};

// A simulation of w×h pixels, `frames` frames and `bits` bits; everything else at the defaults.
inline SimulationParams sim_shape(int w, int h, long long frames, int bits) {
  SimulationParams p;
  p.width = w;
  p.height = h;
  p.frames = frames;
  p.bits = bits;
  return p;
}

// A 14-bit simulation of w×h pixels and `frames` frames with the given per-pixel gain σ,
// bias σ (DN) and temporal noise σ (DN); everything else at the simulator's defaults.
inline SimulationParams sim14(int w, int h, long long frames, double gain_sigma, double bias_sigma,
                              double noise_sigma) {
  SimulationParams p = sim_shape(w, h, frames, 14);
  p.gain_sigma = gain_sigma;
  p.bias_sigma = bias_sigma;
  p.noise_sigma = noise_sigma;
  return p;
}

/// `kalman` with its model given: window side, drifts α and β, priors σ_A (unitless) and σ_B
/// (DN), R (DN²); Q derived, threads at their defaults.
inline KalmanParams kalman_model(int mask, double alpha, double beta, double gain_sigma,
                                 double bias_sigma, double noise_var) {
  KalmanParams p;
  p.mask = mask;
  p.alpha = alpha;
  p.beta = beta;
  p.gain_sigma = gain_sigma;
  p.bias_sigma = bias_sigma;
  p.noise_var = noise_var;
  return p;
}

}  // namespace irnuc::test
