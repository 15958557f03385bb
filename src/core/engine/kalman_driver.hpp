// SPDX-License-Identifier: Apache-2.0
// Internal: the `kalman` kernel's whole state for one band over the frame, to drive the kernels
// without a corrector (the SIMD-vs-scalar tests and the kernel benchmarks).
#pragma once

#include <cstddef>
#include <vector>

#include "engine/kalman_kernel.hpp"
#include "engine/kalman_params_common.hpp"
#include "irnuc/frame.hpp"

namespace irnuc::detail {

/// The five state planes of a w×h frame at the cold start x0 = [1, 0], P0 = diag(σ_A², σ_B²),
/// one workspace for `radius` and one row-sums entry per row: 5 float planes plus O(w).
struct KalmanDriver {
  int w, h;
  Frame<float> a, b, paa, pab, pbb;
  KalmanWorkspace ws;
  std::vector<KalmanRowSums> rows;

  KalmanDriver(int w_, int h_, int radius, double sigma_a, double sigma_b)
      : w(w_),
        h(h_),
        a(w_, h_),
        b(w_, h_),
        paa(w_, h_),
        pab(w_, h_),
        pbb(w_, h_),
        ws(w_, radius),
        rows(static_cast<std::size_t>(h_)) {
    reset_kalman_state(a.data(), b.data(), paa.data(), pab.data(), pbb.data(), a.pixels(), sigma_a,
                       sigma_b);
  }
  KalmanPlanes planes() noexcept {
    return {a.data(), b.data(), paa.data(), pab.data(), pbb.data(), w, h};
  }
};

}  // namespace irnuc::detail
