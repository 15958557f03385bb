// SPDX-License-Identifier: Apache-2.0
// Internal: camera paths of the simulator (B-spline random walk, stop-and-go time, shake).
#pragma once

#include "sim/sim_random.hpp"

namespace irnuc::detail {

constexpr long long kPathPeriod = 50;  // frames between camera-path control points
// slow: per-axis speed scale, so that the Euclidean speed stays ≤ 0.25·pan_speed.
constexpr double kSlowScale = 0.25 * 0.70710678118654752440;
// jitter: periods (frames) and shares of the amplitude of the fast and the slow shake.
constexpr long long kShakeFastPeriod = 4, kShakeSlowPeriod = 32;
constexpr double kShakeFastShare = 0.4, kShakeSlowShare = 0.6;

// Uniform cubic B-spline of four control points at u in [0, 1].
double bspline(const double c[4], double u);

// A smooth random shake: a B-spline through independent control points uniform in a disc of
// radius r (so the curve stays in the disc), `period` frames apart, starting at the centre.
struct Shake {
  double cx[4] = {}, cy[4] = {};
  long long segment = 0, period = 1;
  double radius = 0;

  void draw(Rng& rng, double& x, double& y) const;
  void start(Rng& rng, long long per, double r);
  // Offset at frame f; f never decreases between calls.
  void at(long long f, Rng& rng, double& ox, double& oy);
};

// Camera path: uniform cubic B-spline over a reflected random walk of control points, one
// every kPathPeriod frames of path time.
struct CameraPath {
  Rng rng;
  double cx[4] = {}, cy[4] = {};
  long long segment = 0;
  double speed_scale = 0;  // control-point step per frame of path time, per axis

  // Next control point after c on an axis of excursion [0, range].
  double walk(double c, double range);
  // Starts at rest at (sx, sy): three control points there, the fourth one walk away.
  void start(double sx, double sy, double range_x, double range_y);
  // Position at path time t, clamped to the excursion; t never decreases between calls.
  void at(double t, double range_x, double range_y, double& x, double& y);
};

// stopgo's path time of frame f: in each cycle of stop_frames + go_frames frames the first
// stop_frames repeat the previous position; over the go_frames the path-time rate ramps
// linearly from 0 to 1 over a quarter of them, holds 1 and ramps back to 0 (continuous speed).
double stopgo_time(long long f, long long stop_frames, long long go_frames);

}  // namespace irnuc::detail
