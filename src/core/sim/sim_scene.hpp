// SPDX-License-Identifier: Apache-2.0
// Internal: the simulator's scenes: the procedural thermal world and the moving objects.
#pragma once

#include <cstdint>
#include <vector>

#include "irnuc/frame.hpp"
#include "sim/sim_random.hpp"

namespace irnuc::detail {

// The procedural thermal world in arbitrary units: a warm-ground gradient, four octaves of
// value noise (large structures down to 2-pixel texture), warm blobs, buildings with windows,
// people and thin oriented bars (sharp edges in every orientation).
std::vector<double> procedural_world(int W, int H, Rng& rng);

// A moving object of the `still` motion, in frame pixels.
struct MovingObject {
  bool person = false;
  double ow = 0, oh = 0, top = 0;  // size and top edge
  double speed = 0, cycle = 0, phase = 0;
  bool rightward = true;
  double value = 0, band = 0;  // body and (vehicles) lower-band truth, DN
};

// `n` random people and vehicles for a w×h frame, with truth values in the working range
// [lo, hi].
std::vector<MovingObject> make_objects(Rng& rng, int n, int w, int h, double lo, double hi);

// Paints the objects at frame k over the background of the width×height `truth` (area
// coverage, so sub-pixel motion is smooth) and records the pixels they touch in `mask`.
void paint_objects(const std::vector<MovingObject>& objects, long long k, int width, int height,
                   FrameView<float> truth, Frame<std::uint8_t>& mask);

}  // namespace irnuc::detail
