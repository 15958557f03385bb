// SPDX-License-Identifier: Apache-2.0
// Camera paths of the simulator: the B-spline random walk, stop-and-go path time, the shake.
#include "sim/sim_motion.hpp"

#include <algorithm>

namespace irnuc::detail {

double bspline(const double c[4], double u) {
  const double b0 = (1 - u) * (1 - u) * (1 - u);
  const double b1 = 3 * u * u * u - 6 * u * u + 4;
  const double b2 = -3 * u * u * u + 3 * u * u + 3 * u + 1;
  const double b3 = u * u * u;
  return (b0 * c[0] + b1 * c[1] + b2 * c[2] + b3 * c[3]) / 6;
}

void Shake::draw(Rng& rng, double& x, double& y) const {
  double u, v;
  do {
    u = rng.uniform(-1, 1);
    v = rng.uniform(-1, 1);
  } while (u * u + v * v > 1);
  x = radius * u;
  y = radius * v;
}

void Shake::start(Rng& rng, long long per, double r) {
  period = per;
  radius = r;
  draw(rng, cx[3], cy[3]);
}

void Shake::at(long long f, Rng& rng, double& ox, double& oy) {
  const long long seg = f / period;
  while (segment < seg) {
    for (int i = 0; i < 3; ++i) {
      cx[i] = cx[i + 1];
      cy[i] = cy[i + 1];
    }
    draw(rng, cx[3], cy[3]);
    ++segment;
  }
  const double u = static_cast<double>(f - seg * period) / static_cast<double>(period);
  ox = bspline(cx, u);
  oy = bspline(cy, u);
}

double CameraPath::walk(double c, double range) {
  if (range <= 0) return 0;
  const double step = kPathPeriod * speed_scale;
  double v = c + rng.uniform(-step, step);
  if (v < 0) v = -v;
  if (v > range) v = 2 * range - v;
  return std::clamp(v, 0.0, range);
}

void CameraPath::start(double sx, double sy, double range_x, double range_y) {
  for (int i = 0; i < 3; ++i) {
    cx[i] = sx;
    cy[i] = sy;
  }
  cx[3] = walk(sx, range_x);
  cy[3] = walk(sy, range_y);
}

void CameraPath::at(double t, double range_x, double range_y, double& x, double& y) {
  const long long seg = static_cast<long long>(t) / kPathPeriod;
  while (segment < seg) {
    for (int i = 0; i < 3; ++i) {
      cx[i] = cx[i + 1];
      cy[i] = cy[i + 1];
    }
    cx[3] = walk(cx[2], range_x);
    cy[3] = walk(cy[2], range_y);
    ++segment;
  }
  const double u = (t - static_cast<double>(seg * kPathPeriod)) / kPathPeriod;
  // Basis weights times 6 (divided once at the end so an integer start is exact).
  const double b0 = (1 - u) * (1 - u) * (1 - u);
  const double b1 = 3 * u * u * u - 6 * u * u + 4;
  const double b2 = -3 * u * u * u + 3 * u * u + 3 * u + 1;
  const double b3 = u * u * u;
  x = std::clamp((b0 * cx[0] + b1 * cx[1] + b2 * cx[2] + b3 * cx[3]) / 6, 0.0, range_x);
  y = std::clamp((b0 * cy[0] + b1 * cy[1] + b2 * cy[2] + b3 * cy[3]) / 6, 0.0, range_y);
}

double stopgo_time(long long f, long long stop_frames, long long go_frames) {
  const long long cyc = stop_frames + go_frames;
  const long long n = f / cyc, r = f % cyc;
  const double m_len = static_cast<double>(go_frames), ramp = m_len / 4;
  const double dist = m_len - ramp;  // path time travelled per cycle
  const double base = static_cast<double>(n) * dist;
  if (r < stop_frames) return base;
  const double m = static_cast<double>(r - stop_frames + 1);  // 1..go_frames
  if (m <= ramp) return base + m * m / (2 * ramp);
  if (m <= m_len - ramp) return base + ramp / 2 + (m - ramp);
  return base + dist - (m_len - m) * (m_len - m) / (2 * ramp);
}

}  // namespace irnuc::detail
