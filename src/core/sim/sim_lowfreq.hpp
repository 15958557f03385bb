// SPDX-License-Identifier: Apache-2.0
// Internal: the simulator's low-frequency pattern (smooth offset shading, column and row bands).
#pragma once

#include <vector>

#include "sim/sim_random.hpp"

namespace irnuc::detail {

// A smooth random profile of n samples: independent normals on knots `cell` samples apart
// (with a random phase), joined by a uniform cubic B-spline, then shifted to mean 0 and scaled
// to a sample std of exactly `sigma` (0 when sigma is 0 or the profile is flat). Its
// autocorrelation (a degree-7 B-spline) is 0.49 at a lag of one cell.
std::vector<double> smooth_profile(int n, double cell, double sigma, Rng& rng);

// The same in two dimensions, a w×h row-major plane (tensor-product B-spline on a cell×cell
// knot grid), mean 0 and sample std exactly `sigma`.
std::vector<double> smooth_plane(int w, int h, double cell, double sigma, Rng& rng);

}  // namespace irnuc::detail
