// SPDX-License-Identifier: Apache-2.0
// The `structured` method: the fixed pattern as a sum of column offsets, row offsets, a smooth
// shading, pixel grain and pixel gain, each learnt only from registered whole-pixel frame pairs
// (where the scene cancels) and applied in proportion to the split-half reliability of its own
// estimate.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "engine/kalman_params_common.hpp"
#include "engine/kalman_rules.hpp"
#include "engine/line_profile.hpp"
#include "engine/line_solve.hpp"
#include "engine/mr_register.hpp"
#include "engine/pair_rows_simd.hpp"
#include "engine/rival_filters.hpp"
#include "engine/shading_solve.hpp"
#include "engine/similarity_register.hpp"
#include "engine/widen_simd.hpp"
#include "framework/behind_worker.hpp"
#include "framework/large_plane.hpp"
#include "framework/pixel_dispatch.hpp"
#include "framework/state_bounds.hpp"
#include "framework/thread_pool.hpp"
#include "irnuc/error.hpp"
#include "methods/method_def.hpp"

namespace irnuc {
namespace detail {
namespace {

struct StructuredParams {
  int buffer = 32;
  double min_shift = 1.0;
  double store_step = 0.3;
  double max_fraction = 0.2;
  double max_shift_error = 0.1;
  double outlier = 8;
  int line_memory = 32;
  bool line_solve = true;
  double shift_sigma = 0.1;
  double new_view = 0.5;
  double cover = 6;
  bool shading = true;
  int shading_cell = 0;
  int solve_every = 4;
  double shading_shift = 8;
  int grain_memory = 8;
  bool columns = true;
  bool rows = true;
  bool grain = true;
  int margin = 4;
  int register_level = 2;
  int pair_level = 1;
  double register_blur = 3;
  int register_highpass = 16;
  int block = 4;
  double evidence = 0.95;
  double max_spread = 1.0;
  double min_change = 1.2;
  double key_shift = 8;
  bool zoom = true;
  int min_pairs = 8;
  double min_pair_share = 0.04;
  bool residual_shift = true;
  double grain_residual = 0.5;
  bool profile_columns = true;
  bool profile_rows = true;
  int profile_radius = 7;
  int profile_start = 4;
  int profile_memory = 64;
  int profile_every = 8;
  double profile_evidence = 5;
  bool gain = true;
  int gain_memory = 32;
  int gain_start = 32;
  bool learn_behind = false;
  int threads = 0;

  static const ParamTable<StructuredParams>& table() {
    using P = StructuredParams;
    static const ParamTable<P> t = [] {
      ParamTable<P> tab = std::move(
          ParamTable<P>()
              .add("buffer", &P::buffer, 2, 64,
                   "past frames kept for pairing (frames): the current frame is paired with the "
                   "one whose registered displacement is closest to a whole-pixel vector")
              .add("min-shift", &P::min_shift, 1, 1000,
                   "smallest displacement of a pair (pixels): a short one is pulled toward zero by "
                   "the pattern left in the frames being registered, less so after the "
                   "registration's band-pass (suite: 1 against 2.5 takes stop-and-go from 157 to "
                   "111 DN and a 1.5-px jitter from raw to 97)")
              .add("store-step", &P::store_step, 0, 1000,
                   "a frame enters the pairing buffer only when the camera moved this far (pixels) "
                   "since the last one buffered, so a slow camera's buffer spans a longer path")
              .add("max-fraction", &P::max_fraction, 0, 0.5,
                   "largest sub-pixel remainder of a pair's displacement (pixels, per axis): the "
                   "detectors compared see the same scene point to within it (with 1-px pairs, "
                   "0.35 let a perfect jittering camera learn 14.7 DN of scene; 0.2: 11.7)")
              .add("max-shift-error", &P::max_shift_error, 1e-6, 100,
                   "registration confidence (pixels): a pair whose shift has a larger standard "
                   "error teaches nothing")
              .add("outlier", &P::outlier, 0.5, 100,
                   "a pixel of a pair off by more than this many robust std of the pair's "
                   "residual is left out (moving objects, occlusions)")
              .add("line-memory", &P::line_memory, 1, 100000,
                   "pairs the line and shading systems remember (their forgetting factor is 1 - "
                   "1/line-memory a pair; without line-solve, the lines' rate is "
                   "0.5/min(n + 1, line-memory)); fewer follow drift faster, but a few pairs "
                   "hold the same registration error in both estimates, which the solves then "
                   "take for lines (a perfect camera over a synthetic 160x120 scene at 2 DN of "
                   "noise, 24 sequences: at most 2.6x the noise at 8, 1.65x at 32)")
              .flag("line-solve", &P::line_solve,
                    "column and row offsets as the least-squares solution of the differences "
                    "their pairs measured (forgotten over line-memory pairs), instead of each "
                    "difference split half to either side, which learns wide bands and shading "
                    "only over hundreds of pairs")
              .add("shift-sigma", &P::shift_sigma, 0, 10,
                   "registration uncertainty of a pair (pixels): the scene's slope times it is "
                   "residual the pattern did not cause, so a pixel counts in the line and grain "
                   "estimates with the weight 1/(1 + (shift-sigma·|slope|/scale)²), scale the "
                   "pair's robust residual std (scene edges, where a registration error leaks "
                   "most, count least); 0 weighs every pixel alike")
              .add("cover", &P::cover, 0, 1000,
                   "path across the lines (pixels) at which a line part's weight is halved: the "
                   "weights of the columns, rows and shading are also scaled by span/(span + "
                   "cover), span the shorter of the two estimates' ranges of camera positions "
                   "across those lines, since a structure of the scene along a line is told from "
                   "an offset only once the camera moved across it; 0 = not scaled")
              .add("new-view", &P::new_view, 0, 1000,
                   "the line and shading solves learn from a pair only when the camera moved this "
                   "far (pixels) since the last pair they learnt from, or the pair's displacement "
                   "changed this much: a camera that stops is paired with the same buffered view "
                   "frame after frame, which repeats one view's scene residue as if it were new "
                   "evidence; 0 = every pair")
              .add("grain-memory", &P::grain_memory, 1, 100000,
                   "pairs averaged by the pixel-grain estimate; fewer follow drift faster")
              .flag("shading", &P::shading,
                    "learn and remove a smooth offset surface (bilinear over nodes every "
                    "shading-cell pixels), the least-squares solution of the pairs' block-mean "
                    "differences, forgotten over line-memory pairs; what the lines leave of "
                    "shading the grain would learn only over hundreds of pairs")
              .add("shading-cell", &P::shading_cell, 0, 4096,
                   "node spacing of the shading surface (pixels; 0: the longer side over 10, at "
                   "least 16); each solve costs O(K^3/6) with K = (W/cell + 2)(H/cell + 2) nodes")
              .add("solve-every", &P::solve_every, 1, 1000,
                   "the line and shading systems take every new pair's differences but are "
                   "solved every this many of them (each solve costs O(W·64²) for the columns, "
                   "O(H·64²) for the rows and O(K³/6) for the shading)")
              .add("shading-shift", &P::shading_shift, 0, 1000,
                   "shortest pair displacement the shading learns from (pixels): a pair's scene "
                   "residue over d integrates into the surface times cell/d, so the surface "
                   "learns from long baselines (key-shift) where the motion spans it")
              .flag("columns", &P::columns, "learn and remove column offsets (W numbers)")
              .flag("rows", &P::rows, "learn and remove row offsets (H numbers)")
              .flag("grain", &P::grain, "learn and remove per-pixel offsets (W x H numbers)")
              .add("margin", &P::margin, 1, 64, "pixels at the border left out of registration")
              .add("register-level", &P::register_level, 0, 5,
                   "finest pyramid level of the registration (0 full resolution, 1 half)")
              .add("pair-level", &P::pair_level, -1, 5,
                   "finest pyramid level of a learnt pair's shift once corrections apply (-1: "
                   "register-level): the coarse shift passes the tests, then is refined at this "
                   "level, which has less of the pyramid's bias (suite pans, pairs of the second "
                   "half: 0.02-0.04 px RMS against 0.09-0.13 at level 2); a refinement more than "
                   "half a pixel off is not used")
              .add("register-blur", &P::register_blur, 0, 100,
                   "std of the Gaussian blur of the corrected frames before registration (pixels; "
                   "0 = none): the pixel grain left pulls an unblurred registration toward zero "
                   "and half pixels of the coarse level (suite pans, with register-highpass 16: "
                   "learnt pairs 0.04-0.06 px RMS against 0.07-0.15 without either, the position "
                   "since frame 0 0.12-0.23 px against 0.33-3.2; costs O(W H blur) a frame)")
              .add("register-highpass", &P::register_highpass, 0, 1000,
                   "radius of the box mean subtracted from the blurred registration image "
                   "(pixels; 0 = none): shading and bands, which the blur leaves dominant, pull "
                   "the shift toward zero too (pan with bands and shading, image 101: 135 DN "
                   "against 175 without)")
              .add(
                  "block", &P::block, 0, 100000,
                  "cell of the camera-position checkerboard (pixels) that decides which of the two "
                  "independent estimates a frame teaches: their agreement measures each part's "
                  "amplitude, so they must see different views; 0 alternates frames. Smaller "
                  "cells feed both sooner where the camera moves little (13 stop-and-go "
                  "sequences like the suite's: all better at 4 than at 8, up to 3x), larger keep "
                  "their views apart (0: a clean camera at 2 DN of noise 1.75x its noise, against "
                  "1.25x at 4 and 8)")
              .add("evidence", &P::evidence, 0.01, 1,
                   "a pair teaches only when its registered residual is below this fraction of "
                   "its residual at zero shift: the displacement explains the frames' difference "
                   "(a still camera's never does)")
              .add("min-change", &P::min_change, 0, 100,
                   "pairs teach only while the frames show the camera's motion: every 4th frame "
                   "that the registration puts 4 px or more from the key frame is compared with "
                   "it, and the robust std of the 5x5 mean of their difference (the pattern "
                   "cancels) over the noise's (from the difference's pixel-to-pixel steps) must "
                   "exceed this; the verdict holds until the next such frame (before the first, "
                   "each pair is tested itself). A still camera's frames differ only where "
                   "objects move, and a registration that followed them taught the background's "
                   "slope as columns (synthetic scene, 160x120, 4 DN: 11x the noise at 0); 0 = "
                   "off")
              .add("max-spread", &P::max_spread, 1e-3, 100,
                   "a pair teaches only when its four quadrants agree on the shift to within this "
                   "(pixels): a zoom or rotation is no whole-pixel pair")
              .add("key-shift", &P::key_shift, 0, 1000,
                   "long baselines (pixels): a frame at least this far from the key frame (the "
                   "registration reference, renewed every W/8 or H/8 pixels) is also paired with "
                   "it: the shading learns only from such long baselines (shading-shift), and the "
                   "suite's stop-and-go gains most (image 101: 117 DN against 182 at 0, a perfect "
                   "camera 8.1 and 8.0 DN); 0 disables")
              .flag("zoom", &P::zoom,
                    "learn the pixel grain also from frame pairs related by a scale about the "
                    "centre (a zoom, or motion along the optical axis), registered on temporal "
                    "differences y_k - y_(k-8), in which the fixed pattern cancels: each column "
                    "and each row gets its own whole-pixel shift; keeps 25 frames; until a frame "
                    "looks like a zoom only every 8th is screened, and 0 saves that (about 8 % of "
                    "a pan's time at 640x512)")
              .add("min-pairs", &P::min_pairs, 1, 100000,
                   "pairs each estimate must have learnt from before any correction is applied")
              .add("min-pair-share", &P::min_pair_share, 0, 1,
                   "the pair-learnt parts apply only while pairs are not rare: their weights are "
                   "multiplied by (share - this)/(this/2), clamped to [0, 1], with share the "
                   "frames that learnt from a pair over the last thousand or so. Forward motion "
                   "passes a few chance pairs (Lynred car_origin_1: at most 0.04 of its frames; "
                   "the suite at least 0.064 once 16 pairs are learnt), and they teach the grain "
                   "the street's edges; 0 = off")
              .flag("residual-shift", &P::residual_shift,
                    "take out of each pair's residual the part a shift explains (its least-squares "
                    "fit on the scene's slopes): what the registration missed is a slope times the "
                    "error, the same sign over a whole edge, and both estimates learn it alike as "
                    "rows, columns and shading (a perfect camera panning a 160x120 synthetic "
                    "scene, 4 DN of noise: up to 1.9x its noise without, 1.4x with). From "
                    "min-pairs pairs on: before, the frames' own pattern is in the slopes")
              .add("grain-residual", &P::grain_residual, 0, 1000,
                   "the grain's weight is also multiplied by a²/(a² + this·r²), a the grain's "
                   "amplitude the two estimates agree on, r the pairs' robust residual (RMS over "
                   "the last 64 pairs): a grain no larger than what the pairs leave unexplained "
                   "is not applied. A hovering camera sees the same fine texture, and its change "
                   "between sub-pixel positions is learnt as grain (a perfect camera over "
                   "infrared100 at 320x240 with 2 DN of noise: 2.9x the noise on jitter at 0, "
                   "1.2x at 0.5); 0 = off")
              .flag("profile-columns", &P::profile_columns,
                    "also learn column offsets from line profiles, without a pair: each column's "
                    "clipped mean of the frame's high-pass over the frames, applied only where "
                    "it stands out of what the scene along the column explains (profile-"
                    "evidence); pairs take over as their column weight grows. The columns of "
                    "forward motion and of a still camera, which no pair reaches")
              .flag("profile-rows", &P::profile_rows,
                    "the same for row offsets (a horizon or a building's floors are a few rows "
                    "far out of the others: no evidence, and no offset)")
              .add("profile-radius", &P::profile_radius, 1, 1000,
                   "the line profiles' high-pass: the frame minus its mean over 2r+1 neighbouring "
                   "lines (lines); offsets wider than that are left to the pairs")
              .add("profile-start", &P::profile_start, 2, 100000,
                   "line-profile measurements before their offsets may apply")
              .add("profile-memory", &P::profile_memory, 2, 100000,
                   "line-profile measurements averaged; fewer follow drift faster")
              .add("profile-every", &P::profile_every, 1, 1000,
                   "frames between line-profile measurements (each costs two medians and a "
                   "clipped mean per line over every second sample of it)")
              .add("profile-evidence", &P::profile_evidence, 0, 1000,
                   "how far the line profile must stand out of what the scene along the lines "
                   "explains (standard errors, robust spread over the lines) before it applies; "
                   "full weight at 2 more. A perfect camera over infrared100's 12 scenes, "
                   "still, gives at most 3.8 (640x480), Lynred's columns 9.6 to 12.5")
              .flag("gain", &P::gain,
                    "learn each pixel's gain too (its response relative to the array's), from the "
                    "pairs' residual against the scene level: a pixel learns it in proportion to "
                    "the temperature spread it has seen")
              .add("gain-memory", &P::gain_memory, 1, 100000,
                   "pairs over which the gain estimate averages (its learning rate is "
                   "0.5/min(n + 1, gain-memory), normalised by the scene's spread)")
              .add("gain-start", &P::gain_start, 0, 100000,
                   "pairs each estimate learns offsets from before it learns gain (gain is "
                   "slower and needs the offsets nearly right)")
              .flag("learn-behind", &P::learn_behind,
                    "learn from each frame after its output is written, on a thread of its own: "
                    "a frame's output then uses what was learnt up to the frame before it, and "
                    "its diagnostics describe the frame before it. A live camera's frame leaves "
                    "at the cost of the subtraction; one frame of learning must still fit "
                    "between two frames"));
      add_threads(tab);
      return tab;
    }();
    return t;
  }
};

// What the last frame did, reported as diagnostics.
struct StructuredFrameInfo {
  double dx = 0, dy = 0, shift_error = 0;  // lag-1 registration: cur(x) ≈ prev(x + d)
  double pair_lag = 0, pair_dx = 0, pair_dy = 0;
  bool paired = false;       // learnt from a buffered frame or the key frame
  bool key_paired = false;   // learnt from the key frame
  bool tracked = false;      // registered to the key frame (frame 0: the origin)
  bool zoom_paired = false;  // learnt from a zoom pair (zoom)
  double zoom_scale = 1;     // the zoom pair's scale over its longest gap (1: none)
  double zoom_evidence = 1;  // its registered residual over the residual unregistered
  double residual = 0;       // robust std of the pair's residual, DN
};

// One independent estimate of the parts (two learn from alternate pairs).
struct Learner {
  std::vector<float> col, row, grain;
  LineSystem sys_col, sys_row;  // line-solve: the pairs' column and row differences
  ShadingSystem sys_shade;      // the pairs' block-mean differences
  // new-view: the camera's position and the displacement of the last pair the solves learnt
  // from, for the buffered pairs (0..3) and the key-frame pairs (4..7); then the range of the
  // camera positions learnt from, x (8, 9) and y (10, 11).
  std::vector<double> view = std::vector<double>(12, 0.0);
  double sys_pairs = 0;  // new views the line and shading systems took (solve-every)
  std::vector<float> shade_nodes, shade;  // the shading's nodes, and rendered (not saved)
  std::vector<float> alpha;   // relative gain deviation: y = S + alpha·(S − level) + offsets
  std::vector<float> zcount;  // zoom: the pairs each pixel took part in (its rate's memory)
  double pairs = 0;
  double zpairs = 0;  // zoom pairs learnt (they teach the grain only)
};

// Wiener weight of the mean of two independent estimates a, b of one part: the covariance of a
// and b is the part's variance (their errors are independent), the rest of their variance is
// error, which the mean halves.

// The weight from the moments: the covariance cab and variances vaa, vbb of a and b.
double split_half_from_moments(double cab, double vaa, double vbb, double& amplitude) {
  const double cov = std::max(cab, 0.0);
  const double err = std::max(0.5 * (vaa + vbb) - cov, 0.0);
  amplitude = std::sqrt(cov);
  return cov > 0 ? cov / (cov + 0.5 * err) : 0.0;
}

double split_half_weight(const float* a, const float* b, std::size_t n, double& amplitude) {
  double sa = 0, sb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sa += a[i];
    sb += b[i];
  }
  const double ma = sa / static_cast<double>(n), mb = sb / static_cast<double>(n);
  double cab = 0, vaa = 0, vbb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double da = a[i] - ma, db = b[i] - mb;
    cab += da * db;
    vaa += da * da;
    vbb += db * db;
  }
  const double nd = static_cast<double>(n);
  return split_half_from_moments(cab / nd, vaa / nd, vbb / nd, amplitude);
}

// The registration's residual statistic (1.2533 · mean |c − p|, the std of a Gaussian) at zero
// shift, at level l of two pyramids, `m` pixels in from the border.
double zero_shift_residual(const Pyramid& a, const Pyramid& b, int l, int m) {
  const int w = a.width(l), h = a.height(l);
  const float* pa = a.data(l);
  const float* pb = b.data(l);
  double s = 0;
  long long n = 0;
  for (int y = m; y < h - m; ++y)
    for (int x = m; x < w - m; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      s += std::fabs(static_cast<double>(pa[i]) - pb[i]);
      ++n;
    }
  return n > 0 ? 1.2533 * s / static_cast<double>(n) : 0.0;
}

// min-change's measure of frames that differ without noise: beyond any threshold, and finite.
constexpr double kMaxChange = 1e6;
// The diagnostics set_diagnostics reports, in its order. The pair flag carries the end-of-run
// note: without whole-pixel pairs nothing is learnt and the output is the input.
// A pixel's relative gain deviation: its response between 0.1 and 10 times the array's.
constexpr Bounds kAlphaBounds{-0.9, 9};
// line-solve: the longest pair displacement its systems keep (lines; a longer pair still teaches
// the grain).
constexpr int kLineBand = 64;
// The line and shading solves' ridges, relative to the mean weight of a line or node: they pin
// the unobservable mean and leave every observed wave.
constexpr double kLineRidge = 1e-4, kShadeRidge = 1e-4;
// Its normal equations: weights of at most 2 a pair per line, forgotten over at most 10^5 pairs,
// times differences within the level bounds.
constexpr Bounds kLineWeightBounds{-2e5, 2e5};
constexpr Bounds kLineSumBounds{-2e5 * state_bounds::kLevel, 2e5 * state_bounds::kLevel};
// The shading's blocks (pixels a side) and its normal equations: a pair adds at most the
// frame's pixels of weight to a node (2^32, forgotten over at most 10^5 pairs).
constexpr int kShadeBlock = 8;
constexpr Bounds kShadeWeightBounds{-4.3e14, 4.3e14};
constexpr Bounds kShadeSumBounds{-4.3e14 * state_bounds::kLevel, 4.3e14 * state_bounds::kLevel};
// The gain's rate relative to the grain's: the gain must learn slower than the offsets, or it
// takes up the offsets' still unlearnt residue (divided by the scene level, which is noise).
constexpr double kGainShare = 0.5;

constexpr DiagnosticSpec kStructuredDiagnostics[] = {
    {"shift-dx", "px", "registered displacement of the frame from the key frame, x", "shift",
     "Displacement from the key frame"},
    {"shift-dy", "px", "registered displacement of the frame from the key frame, y", "shift",
     "Displacement from the key frame"},
    {"shift-error", "px", "standard error of that registration (max-shift-error gates it)"},
    {"paired",
     "0 or 1",
     "1 when the frame was learnt from (a registered whole-pixel pair passed every test)",
     "learning",
     "What the frame taught",
     "",
     false,
     {"no usable whole-pixel pair in {share} of frames: the camera hardly moves, shakes by less "
      "than min-shift, zooms or moves forward, and the output there is the input",
      0.5, 0.5, 1}},
    {"key-paired", "0 or 1", "1 when the key-frame pair (key-shift) was learnt from", "learning",
     "What the frame taught"},
    {"zoom-paired", "0 or 1", "1 when a zoom pair (zoom) was learnt from", "learning",
     "What the frame taught"},
    {"zoom-scale", "1",
     "scale of this frame over the frame 8 before, registered on temporal differences (zoom; 1 "
     "when not measured)",
     "zoom", "Registered zoom"},
    {"zoom-evidence", "1",
     "that registration's robust residual over the temporal differences' residual unregistered "
     "(zoom; a zoom pair teaches below 0.6)"},
    {"scene-change", "1",
     "a frame's change from the key frame over the temporal noise, measured every 4th frame "
     "that the registration puts at least 4 px from it and held until the next (0 before the "
     "first): below min-change the camera did not move, whatever the registration followed, "
     "and no pair teaches until a frame says it did",
     "change", "The frames' change over their noise (min-change)"},
    {"pair-lag", "frames", "frames between this frame and its buffered pair", "pair",
     "The buffered pair"},
    {"pair-dx", "px", "registered displacement of the pair, x", "pair", "The buffered pair"},
    {"pair-dy", "px", "registered displacement of the pair, y", "pair", "The buffered pair"},
    {"pair-residual", "DN", "robust std of the pair's residual after the learnt parts"},
    {"position-x", "px",
     "the camera's displacement since frame 0 as registered, x, with the sign of the "
     "simulator's trajectory (its x minus frame 0's: the scene moves by -x in the frame); NaN "
     "when the frame was not tracked (after a loss it goes on from the last tracked position)",
     "position", "Registered camera position"},
    {"position-y", "px", "the same, y", "position", "Registered camera position"},
    {"weight-columns", "1",
     "weight of the column part, in [0, 1]: its split-half reliability times the path's cover and "
     "the pair-share gate (min-pair-share), as applied",
     "weights", "Applied share of each part"},
    {"weight-rows", "1", "weight of the row part, in [0, 1]", "weights",
     "Applied share of each part"},
    {"weight-grain", "1", "weight of the pixel grain, in [0, 1] (grain-residual shrinks it too)",
     "weights", "Applied share of each part"},
    {"weight-gain", "1", "weight of the pixel gain, in [0, 1]", "weights",
     "Applied share of each part"},
    {"weight-shading", "1", "weight of the smooth shading, in [0, 1]", "weights",
     "Applied share of each part"},
    {"pair-share", "1",
     "share of the recent frames (about the last thousand) that learnt from a pair; the "
     "weights above are scaled down while it is below 1.5 min-pair-share"},
    {"amplitude-columns", "DN", "std of the column pattern the two estimates agree on",
     "amplitudes", "Measured amplitude of each part"},
    {"amplitude-rows", "DN", "std of the row pattern the two estimates agree on", "amplitudes",
     "Measured amplitude of each part"},
    {"amplitude-grain", "DN", "std of the pixel grain the two estimates agree on", "amplitudes",
     "Measured amplitude of each part"},
    {"amplitude-gain", "1", "std of the relative pixel gain the two estimates agree on"},
    {"amplitude-shading", "DN", "std of the shading's nodes the two estimates agree on",
     "amplitudes", "Measured amplitude of each part"},
    {"profile-columns", "DN", "RMS of the column offsets learnt from line profiles", "amplitudes",
     "Measured amplitude of each part"},
    {"profile-rows", "DN", "RMS of the row offsets learnt from line profiles", "amplitudes",
     "Measured amplitude of each part"},
    {"profile-columns-evidence", "1",
     "how far the column profile stands out of the scene's error along the columns (standard "
     "errors; applied from profile-evidence on)",
     "profiles", "Evidence of the line profiles"},
    {"profile-rows-evidence", "1", "the same for the row profile", "profiles",
     "Evidence of the line profiles"},
};

struct Structured {
  static constexpr MethodMeta meta{
      "structured",
      "structured pattern: column offsets, row offsets, smooth shading, pixel grain and pixel "
      "gain, each learnt only from registered whole-pixel frame pairs (the scene cancels) and "
      "applied by the split-half reliability of its estimate; frame 0 and a still camera get no "
      "correction",
      "D. A. Scribner et al. (registered pairs: R. C. Hardie et al., Appl. Opt. 39(8), 2000; "
      "C. Zuo et al., JOSA A 28(6), 2011); the part model and reliability weights are irnuc's",
      "the global registration of each frame and the reliability of each part",
      /*warm_start=*/false,
      /*needs_calibration=*/false,
      kStructuredDiagnostics};
  using Params = StructuredParams;
  // The ring of `buffer` past frames, the two learners' grains, gains (learnt) and rendered
  // shadings and their column and row offsets with their line and shading systems (and one
  // factorisation each), twelve frame-sized scratch planes (registration image, key frame,
  // input, residual, correction, smoothing, line-profile samples), three registration pyramids
  // (4/3 of a plane each), the gain and bias views, the residual subsample, the high-pass's
  // input plane and its column sums at every band's first row, a band of column sums and five
  // rows of running sums and a line of the profiles' medians per thread.
  // The shading's node spacing: `cell`, or for 0 the longer side over 10 (at least 16 pixels),
  // so that the surface has about 11 × 9 nodes whatever the frame's size.
  static int shading_cell_of(int w, int h, int cell) {
    return cell > 0 ? cell : std::max(16, (std::max(w, h) + 9) / 10);
  }
  // The two learners' shading systems and one factorisation: 3 (K² + K) doubles.
  static std::uint64_t shading_bytes(int w, int h, int cell) {
    const std::uint64_t c = static_cast<std::uint64_t>(std::max(2, cell));
    const std::uint64_t k = (static_cast<std::uint64_t>(std::max(w, 2)) - 2) / c + 2;
    const std::uint64_t l = (static_cast<std::uint64_t>(std::max(h, 2)) - 2) / c + 2;
    return 3u * sizeof(double) * (k * l) * (k * l + 1);
  }
  static WorkingBytes working_bytes(int w, int h, const Params& p) {
    // zoom: its history, the two learners' counts and the ring of the differences' pyramids
    // (4/3 of a plane each).
    const std::uint64_t planes =
        static_cast<std::uint64_t>(p.buffer) + 6u + 12u + 4u + 2u + 1u +
        (p.zoom ? static_cast<std::uint64_t>(kZoomHist) + 2u + (4u * kZoomRing + 2u) / 3u : 0u);
    const int bands = (h + kBandRows - 1) / kBandRows;
    const auto threads = static_cast<std::uint64_t>(std::max(1, worker_threads(p.threads)));
    return {plane_bytes(w, h, planes * sizeof(float)) + plane_bytes(w, h, 1) / 4 +
                64u * (static_cast<std::uint64_t>(w) + h) + 2u * plane_bytes(w, bands, 8) +
                32u * static_cast<std::uint64_t>(bands) +
                (40u + 8u * kBandRows) * static_cast<std::uint64_t>(w) * threads +
                4u * (static_cast<std::uint64_t>(w) + h) * threads + 65536u +
                4u * sizeof(double) * (kLineBand + 2u) * (static_cast<std::uint64_t>(w) + h) +
                shading_bytes(w, h, shading_cell_of(w, h, p.shading_cell)),
            plane_bytes(w, h, 4 * sizeof(float))};
  }

  struct State {
    int w = 0, h = 0, k = 0;
    std::size_t n = 0;
    std::vector<float> ring;             // k past raw frames
    std::vector<double> ring_x, ring_y;  // their camera positions, pixels
    std::vector<double> ring_frame;      // their frame numbers (< 0: empty)
    double pos_x = 0, pos_y = 0;         // this frame's camera position
    double vel_x = 0, vel_y = 0;         // the last frame-to-frame motion, pixels
    double key_x = 0, key_y = 0;         // the key frame's position
    bool has_key = false;
    long long slot = 0;          // ring slot of the next frame
    long long weight_clock = 0;  // pairs learnt: the grain weight is renewed every 4th
    // min-change: whether the frames confirmed the registered motion the last time it spanned
    // kMovedShift from the key (1), denied it (0), or never did (-1)
    int moved = -1;
    double change = 0;  // min-change: the last measurement (0 before the first)
    Learner l[2];
    double weight_col = 0, weight_row = 0, weight_grain = 0, weight_gain = 0, weight_shade = 0;
    double share_paired = 0, share_frames = 0;  // frames paired and frames, decayed (kShareMemory)
    float gate = 0;                             // pair_gate() as last applied
    double share_zoom = 0;                      // frames zoom-paired, decayed (kShareMemory)
    float zgate = 0;                            // zoom_gate() as last applied
    double amp_col = 0, amp_row = 0, amp_grain = 0, amp_gain = 0, amp_shade = 0;
    double level = 0;  // the scene level the gain deviations are relative to (frame 0's mean)
    double res_sq = 0, res_count = 0;  // the pairs' squared residual scale and count, decayed
    bool gain_active = false;          // the applied gain (in `gain`) is not all 1
    LineProfile prof_col, prof_row;    // offsets from line profiles
    double prof_amp_col = 0, prof_amp_row = 0;  // their RMS, DN
    std::vector<float> prof_med, prof_se, prof_scale, prof_mean, prof_mean_se, prof_samples;
    std::vector<std::vector<float>> prof_tmp;  // per worker
    std::vector<hwy::Sorter> prof_sort;        // per worker
    std::vector<double> prof_acc;
    std::vector<float> reg_key;   // the key frame's registration image
    std::vector<float> reg_taps;  // the registration blur's Gaussian taps
    int reg_taps_r = 0;
    std::vector<float> hp_src;            // the registration high-pass's input (the blurred image)
    std::vector<double> hp_seeds;         // its column sums at every band's first row
    std::vector<float> y_key;             // the key frame, raw
    std::vector<float> y, zj, e;          // scratch: input, registration image, residual
    std::vector<float> applied;           // the correction subtracted from the input
    std::vector<float> smooth, sub;       // scratch: the paired frame smoothed, its sub-pixel term
    std::vector<float> slope_x, slope_y;  // scratch: the scene's slope at the paired frame's place
    std::vector<float> wt;                // scratch: each residual pixel's weight (shift-sigma)
    std::vector<float> sample;            // residual subsample for its robust scale
    std::vector<double> csum, ccnt, rsum, rcnt;
    std::vector<float> csum_f, ccnt_f;     // the column sums as they accumulate
    std::vector<double> line_work[2];      // line-solve's factorisations (columns, rows)
    std::vector<double> blk_sum, blk_cnt;  // the pair's residual summed over 8x8 blocks
    std::vector<double> shade_work;        // the shading solve's factorisation
    std::vector<float> shade_prev;         // the shading's nodes before this pair
    Pyramid pyr_key, pyr_cur, pyr_pair;
    std::vector<float> zhist;    // zoom: the last kZoomHist frames, widened, slot frame % kZoomHist
    std::vector<double> zguess;  // zoom: the last similarity (a, bx, by) of each gap
    double zlast = 1;            // zoom: the last frame's scale over the longest gap
    double zactive = 0;          // zoom: 1 while the last screened frame looked like a zoom
    // zoom: the pyramids of the last kZoomRing temporal differences, slot f % kZoomRing, and
    // the frame each holds (-1: none; not saved, rebuilt from the history when asked)
    std::vector<Pyramid> zring;
    std::vector<long long> zring_frame;
    std::vector<float> ztaps;  // zoom: the differences' Gaussian taps
    int ztaps_r = 0;
    std::vector<int> zn_col, zn_row;    // zoom: each column's and row's whole-pixel shift
    std::vector<float> zw_col, zw_row;  // zoom: and their remainder's weight
    int levels = 1;
    StructuredFrameInfo info;
    mutable Frame<float> gain, bias;

    // Bounds: positions are a camera path in pixels (each tracked frame moves it less than a
    // quarter frame), levels and parts within the 2^36 DN of every method, weights shares.
    void visit(StateVisitor& v, Params&) {
      using namespace state_bounds;
      const Bounds path{-1e12, 1e12},
          step{-static_cast<double>(std::max(w, h)), static_cast<double>(std::max(w, h))};
      const double frames = 9007199254740992.0;  // 2^53
      v.scalar("pos-x", pos_x, path);
      v.scalar("pos-y", pos_y, path);
      v.scalar("velocity-x", vel_x, step);
      v.scalar("velocity-y", vel_y, step);
      v.scalar("key-x", key_x, path);
      v.scalar("key-y", key_y, path);
      v.whole("has-key", has_key, 0, 1);
      v.whole("slot", slot, 0, frames);
      v.plane("ring", ring, kLevelBounds);
      v.plane("ring-x", ring_x, path);
      v.plane("ring-y", ring_y, path);
      v.plane("ring-frame", ring_frame, Bounds{-1, frames});
      // The two independent estimates, A and B.
      v.plane("columns-a", l[0].col, kLevelBounds);
      v.plane("rows-a", l[0].row, kLevelBounds);
      v.plane("column-system-a", l[0].sys_col.a, kLineWeightBounds);
      v.plane("column-differences-a", l[0].sys_col.b, kLineSumBounds);
      v.plane("row-system-a", l[0].sys_row.a, kLineWeightBounds);
      v.plane("row-differences-a", l[0].sys_row.b, kLineSumBounds);
      v.plane("shading-a", l[0].shade_nodes, kLevelBounds);
      v.plane("shading-system-a", l[0].sys_shade.a, kShadeWeightBounds);
      v.plane("shading-differences-a", l[0].sys_shade.b, kShadeSumBounds);
      v.learnt("grain-a", l[0].grain, kLevelBounds);
      v.learnt("gain-a", l[0].alpha, kAlphaBounds);
      v.scalar("pairs-a", l[0].pairs, Bounds{0, frames});
      v.plane("views-a", l[0].view, path);
      v.scalar("system-pairs-a", l[0].sys_pairs, Bounds{0, frames});
      v.plane("columns-b", l[1].col, kLevelBounds);
      v.plane("rows-b", l[1].row, kLevelBounds);
      v.plane("column-system-b", l[1].sys_col.a, kLineWeightBounds);
      v.plane("column-differences-b", l[1].sys_col.b, kLineSumBounds);
      v.plane("row-system-b", l[1].sys_row.a, kLineWeightBounds);
      v.plane("row-differences-b", l[1].sys_row.b, kLineSumBounds);
      v.plane("shading-b", l[1].shade_nodes, kLevelBounds);
      v.plane("shading-system-b", l[1].sys_shade.a, kShadeWeightBounds);
      v.plane("shading-differences-b", l[1].sys_shade.b, kShadeSumBounds);
      v.learnt("grain-b", l[1].grain, kLevelBounds);
      v.learnt("gain-b", l[1].alpha, kAlphaBounds);
      v.scalar("pairs-b", l[1].pairs, Bounds{0, frames});
      v.plane("views-b", l[1].view, path);
      v.scalar("system-pairs-b", l[1].sys_pairs, Bounds{0, frames});
      v.plane("registration-image", reg_key, kLevelBounds);
      v.whole("weight-clock", weight_clock, 0, frames);
      v.whole("camera-moved", moved, -1, 1);
      v.scalar("scene-change", change, Bounds{0, kMaxChange});
      v.scalar("pair-share-paired", share_paired, Bounds{0, kShareMemory});
      v.scalar("pair-share-frames", share_frames, Bounds{0, kShareMemory});
      v.scalar("weight-columns", weight_col, kShareBounds);
      v.scalar("weight-rows", weight_row, kShareBounds);
      v.scalar("weight-grain", weight_grain, kShareBounds);
      v.scalar("amplitude-columns", amp_col, kSpreadBounds);
      v.scalar("amplitude-rows", amp_row, kSpreadBounds);
      v.scalar("amplitude-grain", amp_grain, kSpreadBounds);
      v.scalar("weight-gain", weight_gain, kShareBounds);
      v.scalar("amplitude-gain", amp_gain, kAlphaBounds);
      v.scalar("weight-shading", weight_shade, kShareBounds);
      v.scalar("amplitude-shading", amp_shade, kSpreadBounds);
      v.scalar("gain-level", level, kLevelBounds);
      v.scalar("pair-residual-squares", res_sq, Bounds{0, kResidualMemory * kLevelVar});
      v.scalar("pair-residual-count", res_count, Bounds{0, kResidualMemory});
      v.plane("key-frame", y_key, kLevelBounds);
      const Bounds measured{0, 100000};
      v.plane("profile-column-sum", prof_col.sum, kLevelBounds);
      v.plane("profile-column-se2", prof_col.se2, kLevelVarBounds);
      v.plane("profile-column-squares", prof_col.sq, kLevelVarBounds);
      v.plane("profile-column-median-sum", prof_col.msum, kLevelBounds);
      v.plane("profile-column-median-se2", prof_col.mse2, kLevelVarBounds);
      v.plane("profile-column-median-squares", prof_col.msq, kLevelVarBounds);
      v.scalar("profile-column-count", prof_col.count, measured);
      v.plane("profile-row-sum", prof_row.sum, kLevelBounds);
      v.plane("profile-row-se2", prof_row.se2, kLevelVarBounds);
      v.plane("profile-row-squares", prof_row.sq, kLevelVarBounds);
      v.plane("profile-row-median-sum", prof_row.msum, kLevelBounds);
      v.plane("profile-row-median-se2", prof_row.mse2, kLevelVarBounds);
      v.plane("profile-row-median-squares", prof_row.msq, kLevelVarBounds);
      v.scalar("profile-row-count", prof_row.count, measured);
      v.plane("zoom-history", zhist, kLevelBounds);
      v.plane("zoom-guesses", zguess, Bounds{-1e6, 1e6});
      v.plane("zoom-counts-a", l[0].zcount, Bounds{0, frames});
      v.plane("zoom-counts-b", l[1].zcount, Bounds{0, frames});
      v.scalar("zoom-pairs-a", l[0].zpairs, Bounds{0, frames});
      v.scalar("zoom-pairs-b", l[1].zpairs, Bounds{0, frames});
      v.scalar("pair-share-zoom", share_zoom, Bounds{0, kShareMemory});
      v.scalar("zoom-last-scale", zlast, Bounds{0, 100});
      v.scalar("zoom-active", zactive, Bounds{0, 1});
    }

    // The first frame starts from nothing learnt, whatever a loaded state of no frame held.
    void start() {
      pos_x = pos_y = vel_x = vel_y = key_x = key_y = 0;
      has_key = false;
      slot = weight_clock = 0;
      moved = -1;
      change = 0;
      std::fill(zring_frame.begin(), zring_frame.end(), -1LL);
      std::fill(ring_frame.begin(), ring_frame.end(), -1.0);
      for (Learner& L : l) {
        std::fill(L.col.begin(), L.col.end(), 0.0f);
        std::fill(L.row.begin(), L.row.end(), 0.0f);
        std::fill(L.grain.begin(), L.grain.end(), 0.0f);
        std::fill(L.alpha.begin(), L.alpha.end(), 0.0f);
        std::fill(L.zcount.begin(), L.zcount.end(), 0.0f);
        L.sys_col.clear();
        L.sys_row.clear();
        L.sys_shade.clear();
        std::fill(L.view.begin(), L.view.end(), 0.0);
        L.sys_pairs = 0;
        std::fill(L.shade_nodes.begin(), L.shade_nodes.end(), 0.0f);
        std::fill(L.shade.begin(), L.shade.end(), 0.0f);
        L.pairs = 0;
        L.zpairs = 0;
      }
      weight_col = weight_row = weight_grain = amp_col = amp_row = amp_grain = 0;
      weight_gain = amp_gain = level = 0;
      weight_shade = amp_shade = 0;
      share_paired = share_frames = 0;
      res_sq = res_count = 0;
      gate = 0;
      share_zoom = 0;
      zgate = 0;
      zlast = 1;
      zactive = 0;
      gain_active = false;
      std::fill(gain.data(), gain.data() + gain.pixels(), 1.0f);
      prof_col.clear();
      prof_row.clear();
      prof_amp_col = prof_amp_row = 0;
      for (std::size_t i = 0; i < zguess.size(); ++i) zguess[i] = i % 3 == 0 ? 1.0 : 0.0;
      std::fill(applied.begin(), applied.end(), 0.0f);
    }
  };
  State state;

  // The per-pixel passes run over bands of kBandRows rows, on the pool when there is one. The
  // bands are fixed by the height, not by the thread count, and per-band sums combine in band
  // order, so the output is the same for any number of threads.
  static constexpr int kBandRows = 16;
  static constexpr int kProfileLines = 64;       // lines per task of the line profiles
  static constexpr double kShareMemory = 1024;   // frames the pair share remembers
  static constexpr double kMovedShift = 4;       // px from the key that min-change tests
  static constexpr double kResidualMemory = 64;  // pairs grain-residual's residual remembers
  // zoom: a temporal difference spans kZoomSpan frames and a pair is kZoomGaps frames apart,
  // even, so that each learner pairs only frames of its own parity and the two stay
  // independent; the last, 8, is the one that decides (its tests were set on it) and the
  // longer ones reach the centre, where the shorter move no pixel by a whole one (the suite's
  // zoom 0.27x raw against 0.47x with 4, 6, 8 alone). The differences are blurred by kZoomBlur
  // px; a pixel's rate is 0.5/min(n + 1, kZoomMemory) after n pairs: the grain diffuses along
  // the radial chains of pairs, which a fast rate speeds (with 4, 6, 8 alone: 32 0.47x raw, 8
  // 0.42x; 2 with 16 0.24x, but a perfect camera at 2 DN of noise then 1.5x its noise);
  // kZoomSlope weighs down the scene's edges.
  static constexpr int kZoomSpan = 8;
  static constexpr int kZoomMaxGap = 16;
  static constexpr int kZoomHist = kZoomMaxGap + kZoomSpan + 1;
  static constexpr int kZoomRing = kZoomMaxGap + 1;  // the differences the gaps reach
  static constexpr int kZoomGaps[5] = {4, 6, 12, 16, 8};
  static constexpr double kZoomBlur = 1.5;
  static constexpr double kZoomMemory = 8;
  static constexpr double kZoomSlope = 2;
  static constexpr double kZoomSmooth = 0.05;  // px at the corners, frame to frame
  static constexpr double kZoomAgree = 0.25;   // px at the corners over the longest gap
  // The registered residual over the unregistered one, robust (the suite's zoom 0.18-0.46, a
  // still scene, a shake and stop-and-go's 0.4-1.3 at their median).
  static constexpr double kZoomEvidence = 0.6;
  // The same at half resolution, where the noise is halved and the ratio higher (the suite's
  // zoom 0.36-0.67, a still scene's and a shake's 0.88-1.3 and stop-and-go's 0.41-1.1).
  static constexpr double kZoomEvidenceHalf = 0.75;
  // While no zoom is in sight, every kZoomScreen-th frame is screened (a quarter of the
  // screen's cost on the sequences that never zoom); a frame that looks like a zoom makes
  // every frame count until one does not.
  static constexpr int kZoomScreen = 8;

  // The share of recent frames that learnt from a pair, and the factor it puts on every
  // pair-learnt part's weight: 0 up to min-pair-share, 1 from 1.5 times it, in steps of 1/32 so
  // that the correction is not re-rendered at every frame of a slow change.
  static double pair_share(const State& m) {
    return m.share_frames > 0 ? m.share_paired / m.share_frames : 0.0;
  }
  static float share_gate(const Params& p, double share) {
    if (!(p.min_pair_share > 0)) return 1.0f;
    const double g = std::clamp((share - p.min_pair_share) / (0.5 * p.min_pair_share), 0.0, 1.0);
    return static_cast<float>(std::floor(g * 32.0) / 32.0);
  }
  static float pair_gate(const Params& p, const State& m) { return share_gate(p, pair_share(m)); }
  // zoom: the same gate on the share of zoom-paired frames. It opens the grain only: the zoom
  // pairs teach nothing else, and a zoom's chance translation pairs stay gated by their own
  // share.
  static float zoom_gate(const Params& p, const State& m) {
    if (!p.zoom) return 0.0f;
    return share_gate(p, m.share_frames > 0 ? m.share_zoom / m.share_frames : 0.0);
  }
  // The grain's gate: either kind of pair opens it.
  static double grain_gate(const State& m) { return std::max(m.gate, m.zgate); }
  std::unique_ptr<ThreadPool> pool;  // null when running on the caller's thread only
  int nbands = 1;
  std::vector<float> band_csum, band_ccnt;  // per band and column: the pair's column sums
  std::vector<double> band_sum;             // per band: partial sums (3 each)
  std::vector<double> shift_sum;            // per band: residual-shift's sums (5 each)
  std::vector<float> band_lo, band_hi;      // per band: the input's range

  // Column strips of kStripCols columns, for the passes down the columns.
  static constexpr int kStripCols = 64;
  int nstrips = 1;
  std::vector<double> row_sums;  // per participant: the box mean's rows of running sums
  std::vector<double> hp_band;   // per participant: the box mean's column sums of a band
  // zoom: the shorter gaps' registrations of this frame, fitted in parallel, and their
  // unregistered residuals with a sample buffer each.
  static constexpr std::size_t kShorterGaps = std::size(kZoomGaps) - 1;
  Similarity zfit[kShorterGaps];
  double zfit_r0[kShorterGaps] = {};
  std::vector<float> zsample[kShorterGaps];

  // Calls job(i, participant) for i in [0, tasks), on the pool when there is one.
  template <class F>
  void over_tasks(int tasks, F& job) const noexcept {
    if (pool) {
      pool->run(tasks, job);
    } else {
      for (int b = 0; b < tasks; ++b) job(b, 0);
    }
  }

  // Calls f(y0, y1, band) for every band [y0, y1) of the frame's rows.
  template <class F>
  void over_bands(F&& f) const noexcept {
    auto job = [&](int b, int) noexcept {
      const int y0 = b * kBandRows;
      f(y0, std::min(state.h, y0 + kBandRows), b);
    };
    over_tasks(nbands, job);
  }

  void init(const MethodSetup<Params>& s) {
    State& m = state;
    m.w = s.width;
    m.h = s.height;
    m.n = static_cast<std::size_t>(s.width) * s.height;
    m.k = s.params.buffer;
    assign_zeros_large(m.ring, m.n * static_cast<std::size_t>(m.k));
    m.ring_x.assign(static_cast<std::size_t>(m.k), 0.0);
    m.ring_y.assign(static_cast<std::size_t>(m.k), 0.0);
    m.ring_frame.assign(static_cast<std::size_t>(m.k), -1.0);
    for (Learner& L : m.l) {
      L.col.assign(static_cast<std::size_t>(m.w), 0.0f);
      L.row.assign(static_cast<std::size_t>(m.h), 0.0f);
      L.grain.assign(m.n, 0.0f);
      L.alpha.assign(m.n, 0.0f);
      L.zcount.assign(s.params.zoom ? m.n : 0, 0.0f);
      L.sys_col.resize(m.w, kLineBand);
      L.sys_row.resize(m.h, kLineBand);
      L.sys_shade.resize(m.w, m.h, shading_cell_of(m.w, m.h, s.params.shading_cell));
      L.shade_nodes.assign(static_cast<std::size_t>(L.sys_shade.k), 0.0f);
      L.shade.assign(m.n, 0.0f);
    }
    {
      const int bx = (m.w + kShadeBlock - 1) / kShadeBlock,
                by = (m.h + kShadeBlock - 1) / kShadeBlock;
      m.blk_sum.assign(static_cast<std::size_t>(bx) * by, 0.0);
      m.blk_cnt.assign(static_cast<std::size_t>(bx) * by, 0.0);
      const std::size_t kk = static_cast<std::size_t>(m.l[0].sys_shade.k);
      m.shade_work.reserve(kk * kk + kk);
      m.shade_prev.assign(kk, 0.0f);
    }
    for (auto& lw : m.line_work)
      lw.reserve(static_cast<std::size_t>(std::max(m.w, m.h)) * (kLineBand + 2));
    for (auto* v : {&m.reg_key, &m.y_key, &m.y, &m.zj, &m.e, &m.applied, &m.smooth, &m.sub,
                    &m.slope_x, &m.slope_y, &m.wt})
      v->assign(m.n, 0);
    m.sample.reserve(m.n / 29 + static_cast<std::size_t>(m.h) + 16);
    m.csum.assign(static_cast<std::size_t>(m.w), 0);
    m.ccnt.assign(static_cast<std::size_t>(m.w), 0);
    m.csum_f.assign(static_cast<std::size_t>(m.w), 0);
    m.ccnt_f.assign(static_cast<std::size_t>(m.w), 0);
    m.rsum.assign(static_cast<std::size_t>(m.h), 0);
    m.rcnt.assign(static_cast<std::size_t>(m.h), 0);
    m.levels = pyramid_levels(m.w, m.h);
    m.reg_taps_r = static_cast<int>(std::ceil(3 * s.params.register_blur));
    if (s.params.register_blur > 0)
      m.reg_taps = gaussian_taps(s.params.register_blur, m.reg_taps_r);
    if (s.params.register_highpass > 0) {
      m.hp_src.assign(m.n, 0.0f);
      m.hp_seeds.assign(static_cast<std::size_t>((m.h + kBandRows - 1) / kBandRows) * m.w, 0.0);
    }
    m.prof_col.resize(m.w);
    m.prof_row.resize(m.h);
    const auto lines = static_cast<std::size_t>(std::max(m.w, m.h));
    m.prof_med.assign(lines, 0.0f);
    m.prof_se.assign(lines, 0.0f);
    m.prof_scale.assign(lines, 0.0f);
    m.prof_mean.assign(lines, 0.0f);
    m.prof_mean_se.assign(lines, 0.0f);
    m.prof_samples.assign(m.n, 0.0f);
    m.prof_acc.reserve(static_cast<std::size_t>(m.w) + 1);
    nbands = (m.h + kBandRows - 1) / kBandRows;
    band_csum.assign(static_cast<std::size_t>(nbands) * m.w, 0.0f);
    band_ccnt.assign(static_cast<std::size_t>(nbands) * m.w, 0.0f);
    band_sum.assign(3 * static_cast<std::size_t>(nbands), 0.0);
    shift_sum.assign(5 * static_cast<std::size_t>(nbands), 0.0);
    band_lo.assign(static_cast<std::size_t>(nbands), 0.0f);
    band_hi.assign(static_cast<std::size_t>(nbands), 0.0f);
    const int threads = worker_threads(s.params.threads);
    if (threads > 1 && nbands > 1) pool = std::make_unique<ThreadPool>(threads);
    if (s.params.learn_behind) behind = std::make_unique<BehindWorker>();
    nstrips = (m.w + kStripCols - 1) / kStripCols;
    row_sums.assign(5 * static_cast<std::size_t>(m.w) * (pool ? pool->size() : 1), 0.0);
    if (s.params.register_highpass > 0)
      hp_band.assign(kBandRows * static_cast<std::size_t>(m.w) * (pool ? pool->size() : 1), 0.0);
    m.prof_tmp.resize(pool ? pool->size() : 1);
    for (auto& t : m.prof_tmp) t.reserve(lines);
    m.prof_sort.resize(m.prof_tmp.size());
    m.pyr_key.build(m.reg_key.data(), m.w, m.h, m.levels);
    m.pyr_cur.build(m.reg_key.data(), m.w, m.h, m.levels);
    m.pyr_pair.build(m.reg_key.data(), m.w, m.h, m.levels);
    m.gain = Frame<float>(m.w, m.h);
    m.bias = Frame<float>(m.w, m.h);
    std::fill(m.gain.data(), m.gain.data() + m.gain.pixels(), 1.0f);
    if (s.params.zoom) {
      assign_zeros_large(m.zhist, m.n * kZoomHist);
      m.zguess.assign(3 * std::size(kZoomGaps), 0.0);
      for (std::size_t i = 0; i < m.zguess.size(); i += 3) m.zguess[i] = 1.0;
      m.ztaps_r = static_cast<int>(std::ceil(3 * kZoomBlur));
      m.ztaps = gaussian_taps(kZoomBlur, m.ztaps_r);
      m.zn_col.assign(static_cast<std::size_t>(m.w), 0);
      m.zn_row.assign(static_cast<std::size_t>(m.h), 0);
      m.zw_col.assign(static_cast<std::size_t>(m.w), 0.0f);
      m.zw_row.assign(static_cast<std::size_t>(m.h), 0.0f);
      for (std::vector<float>& v : zsample) v.reserve(m.sample.capacity());
      m.zring.resize(kZoomRing);
      m.zring_frame.assign(kZoomRing, -1);
      for (Pyramid& z : m.zring) z.build(m.reg_key.data(), m.w, m.h, m.levels);
    }
  }

  // Everything not saved follows from what was: the key frame's registration pyramid and the
  // applied correction.
  void loaded(Params& p) {
    state.pyr_key.build(state.reg_key.data(), state.w, state.h, state.levels);
    forget_zoom_differences();
    for (Learner& L : state.l) render_shading(L);
    state.prof_amp_col = state.prof_col.estimate(p.profile_start, p.profile_evidence);
    state.prof_amp_row = state.prof_row.estimate(p.profile_start, p.profile_evidence);
    state.gate = pair_gate(p, state);
    state.zgate = zoom_gate(p, state);
    update_applied(p);
  }

  // The applied correction: each part's mean of the two learners, times its weight.
  void update_applied(const Params& p) {
    State& m = state;
    const double gate = m.gate;
    const float wc = p.columns ? static_cast<float>(0.5 * gate * m.weight_col) : 0.0f;
    const float wr = p.rows ? static_cast<float>(0.5 * gate * m.weight_row) : 0.0f;
    const float wg = p.grain ? static_cast<float>(0.5 * grain_gate(m) * m.weight_grain) : 0.0f;
    // The profile offsets fill in what the pairs do not yet know: their share is what the
    // pairs' weight leaves.
    const float pc =
        p.columns && p.profile_columns ? static_cast<float>(1 - gate * m.weight_col) : 0.0f;
    const float pr = p.rows && p.profile_rows ? static_cast<float>(1 - gate * m.weight_row) : 0.0f;
    // Each column's whole offset once, into prof_med (free between profile measurements).
    for (int x = 0; x < m.w; ++x)
      m.prof_med[x] = wc * (m.l[0].col[x] + m.l[1].col[x]) + pc * m.prof_col.value[x];
    const float* cx = m.prof_med.data();
    const float *ga = m.l[0].grain.data(), *gb = m.l[1].grain.data();
    const float *sa = m.l[0].shade.data(), *sb = m.l[1].shade.data();
    const float ws = p.shading ? static_cast<float>(0.5 * gate * m.weight_shade) : 0.0f;
    float* a = m.applied.data();
    over_bands([&](int y0, int y1, int) noexcept {
      for (int y = y0; y < y1; ++y) {
        const float r = wr * (m.l[0].row[y] + m.l[1].row[y]) + pr * m.prof_row.value[y];
        const std::size_t b = static_cast<std::size_t>(y) * m.w;
        applied_row(r, cx, wg, ga + b, gb + b, ws, sa + b, sb + b, a + b, m.w);
      }
    });
    // The applied gain A = 1 + w·(α_A + α_B)/2, kept within the state's bounds.
    const float wa = p.gain ? static_cast<float>(0.5 * gate * m.weight_gain) : 0.0f;
    if (!(wa > 0)) {
      if (m.gain_active) std::fill(m.gain.data(), m.gain.data() + m.gain.pixels(), 1.0f);
      m.gain_active = false;
      return;
    }
    m.gain_active = true;
    const float *aa = m.l[0].alpha.data(), *ab = m.l[1].alpha.data();
    float* A = m.gain.data();
    over_bands([&](int y0, int y1, int) noexcept {
      const std::size_t i0 = static_cast<std::size_t>(y0) * m.w,
                        i1 = static_cast<std::size_t>(y1) * m.w;
      applied_gain(wa, aa + i0, ab + i0, -0.9f, 9.0f, A + i0, i1 - i0);
    });
  }

  // Learner L's residual of the pair (cur = this frame's raw y, past = ring slot j) at the whole
  // displacement (dx, dy): e(x) = (y − E_L)(x) − (y_j − E_L)(x + d), NaN outside the overlap.
  // Returns the robust std of e (DN).
  // With gain (gain_on), the learner's gain deviations are applied to the scene level u of the
  // corrected current frame (the same scene point in both frames): − (α(x) − α(x + d))·u(x).
  double pair_residual(const Learner& L, const float* yj, int dx, int dy, const float* sub,
                       bool gain_on) {
    State& m = state;
    const int w = m.w, h = m.h;
    const float* sc = m.smooth.data();  // the scene level (subpixel_term), paired frame's place
    const float lvl = static_cast<float>(m.level);
    m.sample.clear();
    over_bands([&](int ya, int yb, int) noexcept {
      for (int y = ya; y < yb; ++y) {
        float* e = m.e.data() + static_cast<std::size_t>(y) * w;
        const int y2 = y + dy;
        if (y2 < 0 || y2 >= h) {
          std::fill(e, e + w, std::numeric_limits<float>::quiet_NaN());
          continue;
        }
        const float* yc = m.y.data() + static_cast<std::size_t>(y) * w;
        const float* yp = yj + static_cast<std::size_t>(y2) * w;
        const float* sp = sub + static_cast<std::size_t>(y2) * w;
        const float* g1 = L.grain.data() + static_cast<std::size_t>(y) * w;
        const float* g2 = L.grain.data() + static_cast<std::size_t>(y2) * w;
        const float* h1 = L.shade.data() + static_cast<std::size_t>(y) * w;
        const float* h2 = L.shade.data() + static_cast<std::size_t>(y2) * w;
        const float dr = L.row[y] - L.row[y2];
        const int x0 = std::max(0, -dx), x1 = std::min(w, w - dx);
        std::fill(e, e + std::min(x0, w), std::numeric_limits<float>::quiet_NaN());
        if (x1 < w) std::fill(e + std::max(x1, 0), e + w, std::numeric_limits<float>::quiet_NaN());
        const float* c1 = L.col.data();
        const float* qx = m.slope_x.data() + static_cast<std::size_t>(y2) * w + dx;
        const float* qy = m.slope_y.data() + static_cast<std::size_t>(y2) * w + dx;
        float* q = m.wt.data() + static_cast<std::size_t>(y) * w;
        const float* a1 = gain_on ? L.alpha.data() + static_cast<std::size_t>(y) * w : nullptr;
        const float* a2 =
            gain_on ? L.alpha.data() + static_cast<std::size_t>(y2) * w + dx : nullptr;
        const float* u = gain_on ? sc + static_cast<std::size_t>(y2) * w + dx : nullptr;
        pair_residual_row(yc, yp + dx, sp + dx, g1, g2 + dx, c1, c1 + dx, dr, h1, h2 + dx, qx, qy,
                          a1, a2, u, lvl, e, q, x0, x1);
      }
    });
    return robust_scale();
  }

  // The robust std of the residual m.e (1.4826 MAD of every 29th value: co-prime with usual
  // widths, so no column is favoured), DN; 0 when it has none.
  double robust_scale() {
    State& m = state;
    m.sample.clear();
    for (std::size_t i = 0; i < m.n; i += 29)
      if (m.e[i] == m.e[i]) m.sample.push_back(m.e[i]);
    return m.sample.empty() ? 0.0 : robust_std(m.sample);
  }

  // The scene's change over the sub-pixel remainder (fx, fy) of a pair, f·∇S, in m.sub: the
  // gradient of the corrected paired frame after a 3×3 mean, which leaves the scene's slope and
  // divides the pattern's white grain (whose gradient is no scene) by 3.
  // gain_on: m.smooth is left holding the scene level for the gain, the mean of the 8 neighbours
  // of each pixel of the corrected paired frame (the pixel itself left out, so that its own
  // offset error, which the residual also holds, does not bias the gain; z itself on the
  // frame's outer ring).
  void subpixel_term(const float* yj, double fx, double fy, bool gain_on) {
    State& m = state;
    const int w = m.w, h = m.h;
    float* z = m.e.data();
    const float* ap = m.applied.data();
    // m.e held the pair's band-passed registration image: the corrected frame itself here.
    over_bands([&](int y0, int y1, int) noexcept {
      const std::size_t i1 = static_cast<std::size_t>(y1) * w;
      for (std::size_t i = static_cast<std::size_t>(y0) * w; i < i1; ++i) z[i] = yj[i] - ap[i];
    });
    float* sm = m.smooth.data();
    float* sb = m.sub.data();
    // The 3×3 mean as a sum of three rows' 3-sums (held in sub until the gradient replaces them).
    over_bands([&](int y0, int y1, int) noexcept {
      for (int y = y0; y < y1; ++y) {
        const std::size_t b = static_cast<std::size_t>(y) * w;
        for (int x = 1; x + 1 < w; ++x) sb[b + x] = z[b + x - 1] + z[b + x] + z[b + x + 1];
      }
    });
    over_bands([&](int y0, int y1, int) noexcept {
      for (int y = std::max(y0, 1); y < std::min(y1, h - 1); ++y) {
        const std::size_t b = static_cast<std::size_t>(y) * w;
        for (int x = 1; x + 1 < w; ++x)
          sm[b + x] = (sb[b + x - w] + sb[b + x] + sb[b + x + w]) * (1.0f / 9);
      }
    });
    const float hx = static_cast<float>(0.5 * fx), hy = static_cast<float>(0.5 * fy);
    over_bands([&](int y0, int y1, int) noexcept {
      for (int y = y0; y < y1; ++y) {
        // Only the frame's outer two rows and columns stay 0.
        float* r = sb + static_cast<std::size_t>(y) * w;
        float* qx = m.slope_x.data() + static_cast<std::size_t>(y) * w;
        float* qy = m.slope_y.data() + static_cast<std::size_t>(y) * w;
        if (y < 2 || y + 2 >= h) {
          std::fill(r, r + w, 0.0f);
          std::fill(qx, qx + w, 0.0f);
          std::fill(qy, qy + w, 0.0f);
          continue;
        }
        for (int x = 0; x < std::min(2, w); ++x)
          r[x] = r[w - 1 - x] = qx[x] = qx[w - 1 - x] = qy[x] = qy[w - 1 - x] = 0.0f;
        const float* c = sm + static_cast<std::size_t>(y) * w;
        pair_slopes_row(c - w, c, c + w, hx, hy, r, qx, qy, 2, w - 2);
      }
    });
    if (!gain_on) return;
    over_bands([&](int y0, int y1, int) noexcept {
      for (int y = y0; y < y1; ++y) {
        const std::size_t b = static_cast<std::size_t>(y) * w;
        if (y < 1 || y + 1 >= h) {
          std::copy(z + b, z + b + w, sm + b);
          continue;
        }
        sm[b] = z[b];
        sm[b + w - 1] = z[b + w - 1];
        for (int x = 1; x + 1 < w; ++x) sm[b + x] = (9.0f * sm[b + x] - z[b + x]) * 0.125f;
      }
    });
  }

  // One pair's update of learner L: lines first (each column's mean residual over its rows is
  // its offset difference with the column it was compared with), then the grain from what the
  // lines leave. Each constraint u(x) − u(x + d) = r is split half to either side.
  void learn_pair(Learner& L, const Params& p, int dx, int dy, double scale, bool gain_on,
                  bool novel) {
    State& m = state;
    const int w = m.w, h = m.h;
    const float lim = static_cast<float>(p.outlier * std::max(scale, 0.5));
    const float kq = static_cast<float>(p.shift_sigma * p.shift_sigma /
                                        (std::max(scale, 0.5) * std::max(scale, 0.5)));
    if (p.residual_shift && std::min(m.l[0].pairs, m.l[1].pairs) >= p.min_pairs)
      remove_residual_shift(lim, dx, dy);
    // A pixel outside the overlap (NaN) or an outlier adds 0 and is marked NaN for the grain
    // step (pair_weigh_row); the row sums go through 8 partial sums, the column sums through one
    // row of partial sums per band.
    over_bands([&](int y0, int y1, int band) noexcept {
      float* cs = band_csum.data() + static_cast<std::size_t>(band) * w;
      float* cc = band_ccnt.data() + static_cast<std::size_t>(band) * w;
      std::fill(cs, cs + w, 0.0f);
      std::fill(cc, cc + w, 0.0f);
      for (int y = y0; y < y1; ++y) {
        float* e = m.e.data() + static_cast<std::size_t>(y) * w;
        float* wq = m.wt.data() + static_cast<std::size_t>(y) * w;
        float ps[8] = {}, pc[8] = {};
        pair_weigh_row(e, wq, lim, kq, cs, cc, ps, pc, w);
        double rs = 0, rc = 0;
        for (int j = 0; j < 8; ++j) {
          rs += ps[j];
          rc += pc[j];
        }
        m.rsum[y] = rs;
        m.rcnt[y] = rc;
      }
    });
    std::fill(m.csum.begin(), m.csum.end(), 0.0);
    std::fill(m.ccnt.begin(), m.ccnt.end(), 0.0);
    for (int band = 0; band < nbands; ++band) {
      const float* cs = band_csum.data() + static_cast<std::size_t>(band) * w;
      const float* cc = band_ccnt.data() + static_cast<std::size_t>(band) * w;
      for (int x = 0; x < w; ++x) {
        m.csum[x] += cs[x];
        m.ccnt[x] += cc[x];
      }
    }
    const double lr = 0.5 / std::min(L.pairs + 1, static_cast<double>(p.line_memory));
    const double gr = 0.5 / std::min(L.pairs + 1, static_cast<double>(p.grain_memory));
    std::vector<double>& cm = m.csum;  // becomes the column means
    std::vector<double>& rm = m.rsum;
    // The pair's mean residual is in every column's mean and every row's: explained by both,
    // it would be explained twice over and the solutions swing. It goes to one part only: the
    // shading, which holds ramps in both axes (its input keeps it), else the columns, as the
    // splitting update always did.
    double tot = 0, wsum = 0;
    for (int x = 0; x < w; ++x) {
      tot += cm[x];
      wsum += m.ccnt[x];
    }
    const double pair_mu = wsum > 0 ? tot / wsum : 0.0;
    for (int x = 0; x < w; ++x) cm[x] = m.ccnt[x] > 0 ? cm[x] / m.ccnt[x] : 0.0;
    for (int y = 0; y < h; ++y) rm[y] = m.rcnt[y] > 0 ? rm[y] / m.rcnt[y] : 0.0;
    const bool cols = p.columns && dx != 0 && h >= 8, rows = p.rows && dy != 0 && w >= 8;
    if (p.shading || cols)
      for (int y = 0; y < h; ++y)
        if (m.rcnt[y] > 0) rm[y] -= pair_mu;
    if (p.shading)
      for (int x = 0; x < w; ++x)
        if (m.ccnt[x] > 0) cm[x] -= pair_mu;
    // The systems take every new view's pair, and are solved every solve-every-th.
    const bool solve_now =
        novel && static_cast<long long>(L.sys_pairs) % std::max(1, p.solve_every) == 0;
    if (novel) L.sys_pairs += 1;
    if (p.line_solve) {
      // The pair's difference of line x with line x + d, with this learner's own estimate (in
      // the residual) added back, joins the ones kept, weighted by the line's share of valid
      // pixels; the offsets are the system's solution.
      const double keep = 1.0 - 1.0 / p.line_memory;
      auto solve = [&](LineSystem& sys, std::vector<float>& est, const std::vector<double>& mean,
                       const std::vector<double>& cnt, int d, int len, int across,
                       std::vector<double>& work) noexcept {
        if (std::abs(d) > sys.band) return;
        sys.decay(keep);
        for (int x = 0; x < len; ++x)
          if (cnt[x] >= 0.1 * across) sys.add(x, d, mean[x] + est[x] - est[x + d], cnt[x] / across);
        if (solve_now && !sys.solve(est.data(), kLineRidge, work)) sys.clear();
      };
      // The two families' systems are independent: one task each.
      auto family = [&](int t, int) noexcept {
        if (t == 0 && cols && novel) solve(L.sys_col, L.col, cm, m.ccnt, dx, w, h, m.line_work[0]);
        if (t == 1 && rows && novel) solve(L.sys_row, L.row, rm, m.rcnt, dy, h, w, m.line_work[1]);
      };
      over_tasks(2, family);
    } else {
      if (cols)
        for (int x = 0; x < w; ++x)
          if (m.ccnt[x] >= 0.5 * h) {
            const float d = static_cast<float>(lr * cm[x]);
            L.col[x] += d;
            L.col[x + dx] -= d;
          }
      if (rows)
        for (int y = 0; y < h; ++y)
          if (m.rcnt[y] >= 0.5 * w) {
            const float d = static_cast<float>(lr * rm[y]);
            L.row[y] += d;
            L.row[y + dy] -= d;
          }
    }
    // The parts' means are not observable from differences: keep each at zero.
    auto centre = [](std::vector<float>& v) {
      double s = 0;
      for (float x : v) s += x;
      const float mu = static_cast<float>(s / static_cast<double>(v.size()));
      for (float& x : v) x -= mu;
    };
    // The column means as floats, once, for the shading's, the gain's and the grain's steps.
    for (int x = 0; x < w; ++x) m.csum_f[x] = cols ? static_cast<float>(m.csum[x]) : 0.0f;
    if (p.shading && novel && std::hypot(dx, dy) >= p.shading_shift)
      learn_shading(L, p, dx, dy, rows, solve_now);
    // The gain before the grain: both read the residual, and the grain's step overwrites the
    // scene level (m.smooth) the gain's reads.
    if (gain_on) {
      learn_gain(L,
                 static_cast<float>(kGainShare * 0.5 /
                                    std::min(L.pairs + 1, static_cast<double>(p.gain_memory))),
                 dx, dy, rows);
    }
    if (p.grain) learn_grain(L, static_cast<float>(gr), dx, dy, rows);
    L.pairs += 1;
    centre(L.col);
    centre(L.row);
  }

  // residual-shift: fits e(x) ≈ a·∂S/∂x + b·∂S/∂y (the slopes at the paired frame's place
  // x + d) over the residual's pixels within `lim`, and subtracts it, with a and b clamped to
  // half a pixel. The pattern's differences are not the scene's slopes once the learnt parts
  // are out of the frames the slopes come from, so the fit leaves them.
  // Two passes over the frame; the sums per band in doubles, combined in band order.
  void remove_residual_shift(float lim, int dx, int dy) {
    State& m = state;
    const int w = m.w, h = m.h;
    const int x0 = std::max(0, -dx), x1 = std::min(w, w - dx);
    if (x0 >= x1) return;
    std::vector<double>& bs = shift_sum;
    over_bands([&](int y0, int y1, int band) noexcept {
      double acc[20] = {};  // four partial sums of each of the five
      for (int y = y0; y < y1; ++y) {
        const int y2 = y + dy;
        if (y2 < 0 || y2 >= h) continue;
        const float* e = m.e.data() + static_cast<std::size_t>(y) * w;
        const float* qx = m.slope_x.data() + static_cast<std::size_t>(y2) * w + dx;
        const float* qy = m.slope_y.data() + static_cast<std::size_t>(y2) * w + dx;
        residual_shift_row_sums(e, qx, qy, lim, x0, x1, acc);
      }
      for (int k = 0; k < 5; ++k) {
        const double* a = acc + 4 * k;
        bs[5 * static_cast<std::size_t>(band) + k] = (a[0] + a[1]) + (a[2] + a[3]);
      }
    });
    double t[5] = {};
    for (int band = 0; band < nbands; ++band)
      for (int k = 0; k < 5; ++k) t[k] += bs[5 * static_cast<std::size_t>(band) + k];
    const double det = t[0] * t[1] - t[2] * t[2];
    if (!(det > 1e-9 * (t[0] * t[1] + 1e-30))) return;
    const float a = static_cast<float>(std::clamp((t[3] * t[1] - t[4] * t[2]) / det, -0.5, 0.5));
    const float b = static_cast<float>(std::clamp((t[4] * t[0] - t[3] * t[2]) / det, -0.5, 0.5));
    over_bands([&](int y0, int y1, int) noexcept {
      for (int y = y0; y < y1; ++y) {
        const int y2 = y + dy;
        if (y2 < 0 || y2 >= h) continue;
        float* e = m.e.data() + static_cast<std::size_t>(y) * w;
        const float* qx = m.slope_x.data() + static_cast<std::size_t>(y2) * w + dx;
        const float* qy = m.slope_y.data() + static_cast<std::size_t>(y2) * w + dx;
        for (int x = x0; x < x1; ++x) e[x] -= a * qx[x] + b * qy[x];
      }
    });
  }

  // Learner L's shading rendered from its nodes.
  void render_shading(Learner& L) {
    over_bands([&](int y0, int y1, int) noexcept {
      L.sys_shade.render(L.shade_nodes.data(), L.shade.data(), y0, y1);
    });
  }

  // One pair's update of learner L's shading: the residual less its line means, weighted and
  // summed over 8×8 blocks, is each block's mean of s(x) − s(x + d) not yet explained; with
  // the learner's own surface added back it joins the system, whose solution is the new
  // surface. The residual then loses what the new surface explains of it (its change at x
  // minus at x + d), so the gain and the grain learn only what the shading leaves.
  void learn_shading(Learner& L, const Params& p, int dx, int dy, bool rows, bool solve_now) {
    State& m = state;
    const int w = m.w, h = m.h;
    const int nbx = (w + kShadeBlock - 1) / kShadeBlock;
    const float* cf = m.csum_f.data();
    over_bands([&](int y0, int y1, int) noexcept {
      for (int y = y0; y < y1; ++y) {
        const float* e = m.e.data() + static_cast<std::size_t>(y) * w;
        const float* wq = m.wt.data() + static_cast<std::size_t>(y) * w;
        const float r = rows ? static_cast<float>(m.rsum[y]) : 0.0f;
        double* bs = m.blk_sum.data() + static_cast<std::size_t>(y / kShadeBlock) * nbx;
        double* bc = m.blk_cnt.data() + static_cast<std::size_t>(y / kShadeBlock) * nbx;
        if (y % kShadeBlock == 0) {
          std::fill(bs, bs + nbx, 0.0);
          std::fill(bc, bc + nbx, 0.0);
        }
        for (int bx = 0; bx < nbx; ++bx) {
          float s = 0, c = 0;
          for (int x = bx * kShadeBlock; x < std::min(w, (bx + 1) * kShadeBlock); ++x) {
            const bool ok = e[x] == e[x];
            s += ok ? wq[x] * (e[x] - r - cf[x]) : 0.0f;
            c += ok ? wq[x] : 0.0f;
          }
          bs[bx] += s;
          bc[bx] += c;
        }
      }
    });
    ShadingSystem& sys = L.sys_shade;
    std::copy(L.shade_nodes.begin(), L.shade_nodes.end(), m.shade_prev.begin());
    sys.decay(1.0 - 1.0 / p.line_memory);
    const int nby = (h + kShadeBlock - 1) / kShadeBlock;
    const float* th = m.shade_prev.data();
    for (int by = 0; by < nby; ++by) {
      const int ys = by * kShadeBlock, ye = std::min(h, ys + kShadeBlock);
      for (int bx = 0; bx < nbx; ++bx) {
        const int xs = bx * kShadeBlock, xe = std::min(w, xs + kShadeBlock);
        const std::size_t i = static_cast<std::size_t>(by) * nbx + bx;
        const double c = m.blk_cnt[i];
        if (!(c >= 0.25 * (xe - xs) * (ye - ys))) continue;
        const double px = 0.5 * (xs + xe - 1), py = 0.5 * (ys + ye - 1);
        const double t = m.blk_sum[i] / c + sys.value(th, px, py) - sys.value(th, px + dx, py + dy);
        sys.add(px, py, dx, dy, t, c);
      }
    }
    if (!solve_now) return;
    if (!sys.solve(L.shade_nodes.data(), kShadeRidge, m.shade_work)) {
      sys.clear();
      return;
    }
    // The change of the surface, rendered into m.sub (free until the gain's step), taken out of
    // the residual at x and at x + d.
    for (std::size_t k = 0; k < m.shade_prev.size(); ++k)
      m.shade_prev[k] = L.shade_nodes[k] - m.shade_prev[k];
    float* dp = m.sub.data();
    over_bands([&](int y0, int y1, int) noexcept { sys.render(m.shade_prev.data(), dp, y0, y1); });
    render_shading(L);
    const int x0 = std::max(0, -dx), x1 = std::min(w, w - dx);
    over_bands([&](int y0, int y1, int) noexcept {
      for (int y = y0; y < y1; ++y) {
        if (y + dy < 0 || y + dy >= h) continue;
        float* e = m.e.data() + static_cast<std::size_t>(y) * w;
        const float* d1 = dp + static_cast<std::size_t>(y) * w;
        const float* d2 = dp + static_cast<std::size_t>(y + dy) * w + dx;
        for (int x = x0; x < x1; ++x) e[x] -= d1[x] - d2[x];
      }
    });
  }

  // The grain's share of one pair: each valid residual e(x), less its row and column means, is
  // added at x and subtracted at x + d (scaled by g), then the grain is centred. Computed per
  // pixel from the two residuals that reach it, in the order a row-major sweep applies them
  // (the subtraction first when its source x − d comes earlier), so bands are independent.
  void learn_grain(Learner& L, float g, int dx, int dy, bool rows) {
    State& m = state;
    const int w = m.w;
    float* d = m.smooth.data();  // free once the sub-pixel term is in the residual
    const float* ep = m.e.data();
    const float* cf = m.csum_f.data();  // the column means as floats (learn_pair)
    const float* wp = m.wt.data();      // each pixel's weight (learn_pair)
    over_bands([&](int y0, int y1, int) noexcept {
      for (int y = y0; y < y1; ++y) {
        const float* e = ep + static_cast<std::size_t>(y) * w;
        const float* wq = wp + static_cast<std::size_t>(y) * w;
        float* o = d + static_cast<std::size_t>(y) * w;
        const float r = rows ? static_cast<float>(m.rsum[y]) : 0.0f;
        pair_update_row(e, wq, cf, r, g, nullptr, 0.0f, o, 0, w);
      }
    });
    update_plane(L.grain.data(), d, dx, dy);
  }

  // The gain's share of one pair: the residual left after the lines, times the scene level u
  // relative to `level` over the frame's mean u² (normalised least squares: a pixel learns in
  // proportion to the temperature spread it sees), added at x and subtracted at x + d. The
  // mean square is floored at 1 DN² (a flat frame teaches no gain).
  void learn_gain(Learner& L, float g, int dx, int dy, bool rows) {
    State& m = state;
    const int w = m.w, h = m.h;
    float* d = m.sub.data();  // free once the residual is computed
    const float* ep = m.e.data();
    const float* sc = m.smooth.data();  // the scene level, at the paired frame's place x + d
    const float lvl = static_cast<float>(m.level);
    const float* cf = m.csum_f.data();
    const int x0 = std::max(0, -dx), x1 = std::min(w, w - dx);
    // Rows y whose pair row y + dy is in the frame: the residual is NaN elsewhere.
    auto in_pair = [&](int y) { return y + dy >= 0 && y + dy < h && x0 < x1; };
    over_bands([&](int y0, int y1, int band) noexcept {
      double s2 = 0, cnt = 0;
      for (int y = y0; y < y1; ++y) {
        if (!in_pair(y)) continue;
        const float* e = ep + static_cast<std::size_t>(y) * w;
        const float* u = sc + static_cast<std::size_t>(y + dy) * w;
        for (int x = x0; x < x1; ++x) {
          const float v = u[x + dx] - lvl;
          const bool ok = e[x] == e[x];
          s2 += ok ? static_cast<double>(v) * v : 0.0;
          cnt += ok ? 1.0 : 0.0;
        }
      }
      band_sum[3 * static_cast<std::size_t>(band)] = s2;
      band_sum[3 * static_cast<std::size_t>(band) + 1] = cnt;
    });
    double s2 = 0, cnt = 0;
    for (int band = 0; band < nbands; ++band) {
      s2 += band_sum[3 * static_cast<std::size_t>(band)];
      cnt += band_sum[3 * static_cast<std::size_t>(band) + 1];
    }
    if (!(cnt > 0)) return;
    const float k = static_cast<float>(g / std::max(s2 / cnt, 1.0));
    over_bands([&](int y0, int y1, int) noexcept {
      for (int y = y0; y < y1; ++y) {
        float* o = d + static_cast<std::size_t>(y) * w;
        std::fill(o, o + w, 0.0f);
        if (!in_pair(y)) continue;
        const float* e = ep + static_cast<std::size_t>(y) * w;
        const float* u = sc + static_cast<std::size_t>(y + dy) * w;
        const float* wq = m.wt.data() + static_cast<std::size_t>(y) * w;
        const float r = rows ? static_cast<float>(m.rsum[y]) : 0.0f;
        pair_update_row(e, wq, cf, r, k, u + dx, lvl, o, x0, x1);
      }
    });
    update_plane(L.alpha.data(), d, dx, dy);
  }

  // Adds d(x) at x and subtracts it at x + (dx, dy) in `plane`, then centres the plane (its mean
  // is not observable from differences). Computed per pixel from the two values that reach it,
  // in the order a row-major sweep applies them (the subtraction first when its source x − d
  // comes earlier), so bands are independent.
  void update_plane(float* gp, const float* d, int dx, int dy) {
    State& m = state;
    const int w = m.w, h = m.h;
    const bool sub_first = dy > 0 || (dy == 0 && dx > 0);
    const int xa = std::max(0, dx), xb = std::min(w, w + dx);  // x − dx inside the row
    over_bands([&](int y0, int y1, int band) noexcept {
      double sum = 0;
      for (int y = y0; y < y1; ++y) {
        float* gr = gp + static_cast<std::size_t>(y) * w;
        const float* a = d + static_cast<std::size_t>(y) * w;
        const int ys = y - dy;
        const float* bs = ys >= 0 && ys < h ? d + static_cast<std::size_t>(ys) * w : nullptr;
        const int lo = bs ? xa : w, hi = bs ? xb : w;
        sum += plane_update_row(gr, a, bs ? bs - dx : nullptr, lo, hi, sub_first, w);
      }
      band_sum[static_cast<std::size_t>(band)] = sum;
    });
    double s = 0;
    for (int band = 0; band < nbands; ++band) s += band_sum[static_cast<std::size_t>(band)];
    const float mu = static_cast<float>(s / static_cast<double>(m.n));
    over_bands([&](int y0, int y1, int) noexcept {
      const std::size_t i1 = static_cast<std::size_t>(y1) * w;
      for (std::size_t i = static_cast<std::size_t>(y0) * w; i < i1; ++i) gp[i] -= mu;
    });
  }

  void update_weights(const Params& p, bool grain = true) {
    State& m = state;
    auto grain_weight = [&] {
      m.weight_grain =
          plane_split_half_weight(m.l[0].grain.data(), m.l[1].grain.data(), m.amp_grain);
      if (p.grain_residual > 0 && m.res_count > 0) {
        const double a2 = m.amp_grain * m.amp_grain, r2 = m.res_sq / m.res_count;
        m.weight_grain *= a2 > 0 ? a2 / (a2 + p.grain_residual * r2) : 0.0;
      }
    };
    // The grain learns from either kind of pair, the other parts from translation pairs only.
    if (std::min(m.l[0].pairs, m.l[1].pairs) < p.min_pairs) {
      m.weight_col = m.weight_row = m.weight_gain = m.weight_shade = 0;
      if (std::min(m.l[0].pairs + m.l[0].zpairs, m.l[1].pairs + m.l[1].zpairs) < p.min_pairs)
        m.weight_grain = 0;
      else if (grain)
        grain_weight();
      return;
    }
    if (p.shading)
      m.weight_shade = split_half_weight(m.l[0].shade_nodes.data(), m.l[1].shade_nodes.data(),
                                         m.l[0].shade_nodes.size(), m.amp_shade);
    m.weight_col =
        split_half_weight(m.l[0].col.data(), m.l[1].col.data(), m.l[0].col.size(), m.amp_col);
    m.weight_row =
        split_half_weight(m.l[0].row.data(), m.l[1].row.data(), m.l[0].row.size(), m.amp_row);
    if (grain) {
      grain_weight();
      if (p.gain)
        m.weight_gain =
            plane_split_half_weight(m.l[0].alpha.data(), m.l[1].alpha.data(), m.amp_gain);
    }
    // A line offset and a scene structure along the line look alike until the camera has moved
    // across the lines: the two estimates then agree on the structure too (they saw it from
    // nearly the same place). Their weights grow with the path each learnt over, across the
    // lines: span/(span + cover) for the columns (x), the rows (y), the shading (the shorter).
    const double sx = std::min(m.l[0].view[9] - m.l[0].view[8], m.l[1].view[9] - m.l[1].view[8]);
    const double sy =
        std::min(m.l[0].view[11] - m.l[0].view[10], m.l[1].view[11] - m.l[1].view[10]);
    auto cover = [&](double span) { return p.cover > 0 ? span / (span + p.cover) : 1.0; };
    m.weight_col *= cover(sx);
    m.weight_row *= cover(sy);
    m.weight_shade *= cover(std::min(sx, sy));
  }

  // split_half_weight of two planes, with its sums per band (combined in band order).
  double plane_split_half_weight(const float* a, const float* b, double& amplitude) {
    State& m = state;
    const int w = m.w;
    auto combine = [&](int k) {
      double t = 0;
      for (int band = 0; band < nbands; ++band)
        t += band_sum[3 * static_cast<std::size_t>(band) + k];
      return t;
    };
    over_bands([&](int y0, int y1, int band) noexcept {
      const std::size_t i0 = static_cast<std::size_t>(y0) * w,
                        len = static_cast<std::size_t>(y1 - y0) * w;
      band_sum[3 * static_cast<std::size_t>(band)] = sum_floats(a + i0, len);
      band_sum[3 * static_cast<std::size_t>(band) + 1] = sum_floats(b + i0, len);
    });
    const double nd = static_cast<double>(m.n);
    const double ma = combine(0) / nd, mb = combine(1) / nd;
    over_bands([&](int y0, int y1, int band) noexcept {
      // Four partial sums each: one chain of dependent additions would bound the loop.
      double cab[4] = {}, vaa[4] = {}, vbb[4] = {};
      const std::size_t i1 = static_cast<std::size_t>(y1) * w;
      std::size_t i = static_cast<std::size_t>(y0) * w;
      for (; i + 4 <= i1; i += 4)
        for (int j = 0; j < 4; ++j) {
          const double da = a[i + j] - ma, db = b[i + j] - mb;
          cab[j] += da * db;
          vaa[j] += da * da;
          vbb[j] += db * db;
        }
      for (; i < i1; ++i) {
        const double da = a[i] - ma, db = b[i] - mb;
        cab[0] += da * db;
        vaa[0] += da * da;
        vbb[0] += db * db;
      }
      band_sum[3 * static_cast<std::size_t>(band)] = (cab[0] + cab[1]) + (cab[2] + cab[3]);
      band_sum[3 * static_cast<std::size_t>(band) + 1] = (vaa[0] + vaa[1]) + (vaa[2] + vaa[3]);
      band_sum[3 * static_cast<std::size_t>(band) + 2] = (vbb[0] + vbb[1]) + (vbb[2] + vbb[3]);
    });
    return split_half_from_moments(combine(0) / nd, combine(1) / nd, combine(2) / nd, amplitude);
  }

  void set_diagnostics(Diagnostics& d) const noexcept {
    const State& m = state;
    d.set("shift-dx", m.info.dx);
    d.set("shift-dy", m.info.dy);
    d.set("shift-error", m.info.shift_error);
    d.set("paired", m.info.paired ? 1 : 0);
    d.set("key-paired", m.info.key_paired ? 1 : 0);
    d.set("zoom-paired", m.info.zoom_paired ? 1 : 0);
    d.set("zoom-scale", m.info.zoom_scale);
    d.set("zoom-evidence", m.info.zoom_evidence);
    d.set("scene-change", m.change);
    d.set("pair-lag", m.info.pair_lag);
    d.set("pair-dx", m.info.pair_dx);
    d.set("pair-dy", m.info.pair_dy);
    d.set("pair-residual", m.info.residual);
    const double untracked = std::numeric_limits<double>::quiet_NaN();
    d.set("position-x", m.info.tracked ? m.pos_x : untracked);
    d.set("position-y", m.info.tracked ? m.pos_y : untracked);
    d.set("weight-columns", m.gate * m.weight_col);
    d.set("weight-rows", m.gate * m.weight_row);
    d.set("weight-grain", grain_gate(m) * m.weight_grain);
    d.set("pair-share", pair_share(m));
    d.set("amplitude-columns", m.amp_col);
    d.set("amplitude-rows", m.amp_row);
    d.set("amplitude-grain", m.amp_grain);
    d.set("weight-gain", m.gate * m.weight_gain);
    d.set("amplitude-gain", m.amp_gain);
    d.set("weight-shading", m.gate * m.weight_shade);
    d.set("amplitude-shading", m.amp_shade);
    d.set("profile-columns", m.prof_amp_col);
    d.set("profile-rows", m.prof_amp_row);
    d.set("profile-columns-evidence", m.prof_col.evidence);
    d.set("profile-rows-evidence", m.prof_row.evidence);
  }

  // learn-behind: the worker that learns from a frame after its output (null without it), and
  // what its task needs: the frame's number and input range, the parameters.
  std::unique_ptr<BehindWorker> behind;
  const Params* behind_params = nullptr;
  long long behind_frame = 0;
  float behind_lo = 0, behind_hi = 0;

  // Waits for the learning of the last frame (learn-behind): everything that reads or writes
  // the state after a step calls it first.
  void settle() const {
    if (behind) behind->settle();
  }

  void step(MethodStep<Params>& io) {
    State& m = state;
    const Params& p = io.params;
    settle();
    const int w = m.w;
    if (io.frame == 0) m.start();
    // Registration runs on the corrected frame: the pattern left in it pulls shifts to zero.
    float* reg = m.zj.data();
    float* yp = m.y.data();
    const float* ap = m.applied.data();
    over_bands([&](int y0, int y1, int band) noexcept {
      float l = std::numeric_limits<float>::infinity(), u = -l;
      widen_rows_with_range(io.in, yp, y0, y1, l, u);
      const std::size_t i1 = static_cast<std::size_t>(y1) * w;
      for (std::size_t i = static_cast<std::size_t>(y0) * w; i < i1; ++i) reg[i] = yp[i] - ap[i];
      band_lo[static_cast<std::size_t>(band)] = l;
      band_hi[static_cast<std::size_t>(band)] = u;
    });
    // The gain's reference level: frame 0's mean, fixed, so that the offsets learnt before the
    // gain stay the offsets at that level.
    if (io.frame == 0) m.level = sum_floats(yp, m.n) / static_cast<double>(m.n);
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (int band = 0; band < nbands; ++band) {
      const float l = band_lo[static_cast<std::size_t>(band)],
                  u = band_hi[static_cast<std::size_t>(band)];
      lo = l < lo ? l : lo;
      hi = u > hi ? u : hi;
    }
    if (!behind) {
      learn(p, io.frame, lo, hi);
      set_diagnostics(io.diag);
      write_output(io, lo, hi);
      return;
    }
    // Behind: the output with what the frames before taught, then this frame's learning on the
    // worker (it reads m.y and m.zj, which the next step rewrites only after settling).
    write_output(io, lo, hi);
    set_diagnostics(io.diag);
    behind_params = &p;
    behind_frame = io.frame;
    behind_lo = lo;
    behind_hi = hi;
    behind->launch(
        [](void* self) {
          Structured& s = *static_cast<Structured*>(self);
          s.learn(*s.behind_params, s.behind_frame, s.behind_lo, s.behind_hi);
        },
        this);
  }

  // Everything a frame teaches, from its widened input m.y, its corrected registration image
  // m.zj and its range [lo, hi]: the registrations, the pairs' learning, the line profiles and
  // the pairing buffer. Leaves what it did in m.info.
  void learn(const Params& p, long long frame, float lo, float hi) {
    State& m = state;
    m.info = StructuredFrameInfo{};
    const int w = m.w, h = m.h;
    const int finest = std::min(p.register_level, m.levels - 1);
    float* reg = m.zj.data();
    filter_registration(p, reg);
    m.pyr_cur.build(reg, w, h, m.levels, uses_level0(p));
    // The camera's position: this frame registered directly to the key frame (a frame pair
    // chained frame to frame accumulates the pattern's pull toward zero shift), the guess the
    // last position plus the last velocity.
    bool tracked = false;
    Shift key_shift;
    if (m.has_key) {
      const double gx = m.pos_x + m.vel_x - m.key_x, gy = m.pos_y + m.vel_y - m.key_y;
      const Shift sh = register_translation(m.pyr_key, m.pyr_cur, gx, gy, finest, p.margin);
      key_shift = sh;
      m.info.dx = sh.dx;
      m.info.dy = sh.dy;
      m.info.shift_error = sh.valid ? sh.se : std::numeric_limits<double>::infinity();
      // A constant frame has no texture: its band-passed image is float rounding, which
      // registers to itself.
      tracked = hi > lo && sh.valid && sh.se <= p.max_shift_error && std::fabs(sh.dx) < w / 4.0 &&
                std::fabs(sh.dy) < h / 4.0;
      // A registered motion that spans kMovedShift from the key must show in the frames
      // (every 4th frame once known: the verdict concerns the last many frames).
      if (tracked && p.min_change > 0 && std::hypot(sh.dx, sh.dy) >= kMovedShift &&
          (m.moved < 0 || frame % 4 == 0)) {
        m.change = change_over_noise(m.y_key.data());
        m.moved = m.change > p.min_change ? 1 : 0;
      }
      if (tracked) {
        const double nx = m.key_x + sh.dx, ny = m.key_y + sh.dy;
        m.vel_x = nx - m.pos_x;
        m.vel_y = ny - m.pos_y;
        m.pos_x = nx;
        m.pos_y = ny;
      } else {
        m.vel_x = m.vel_y = 0;
      }
    }
    // zoom: a frame that zooms teaches from its zoom pairs; its translation pairs would be
    // chance matches (one displacement for a frame whose displacement grows from the centre).
    if (p.zoom) {
      std::copy(m.y.begin(), m.y.end(),
                m.zhist.begin() + static_cast<std::ptrdiff_t>((frame % kZoomHist) * m.n));
      m.info.zoom_paired = frame >= kZoomMaxGap + kZoomSpan && zoom_step(p, frame);
    }
    // A new key when there is none, tracking was lost or the camera is far from the key.
    const bool renew = !tracked || std::fabs(m.pos_x - m.key_x) > w / 8.0 ||
                       std::fabs(m.pos_y - m.key_y) > h / 8.0;
    if (!tracked) {
      // Lost or first: the buffered positions no longer relate to this frame's.
      std::fill(m.ring_frame.begin(), m.ring_frame.end(), -1.0);
    } else if (!m.info.zoom_paired) {
      pair_step(p, frame);
      // The long baseline: the key frame, already registered. Wide structure (bands,
      // shading) differs little between neighbouring frames' positions and much over tens of
      // pixels.
      if (p.key_shift > 0 && std::hypot(key_shift.dx, key_shift.dy) >= p.key_shift &&
          learn_from(p, frame, m.y_key.data(), m.pyr_key, key_shift, true))
        m.info.key_paired = true;
    }
    m.info.tracked = tracked || frame == 0;
    // Pairs that are rare are chance matches of a motion that is no translation.
    const double keep = 1.0 - 1.0 / kShareMemory;
    m.share_paired = keep * m.share_paired + (m.info.paired || m.info.key_paired ? 1.0 : 0.0);
    m.share_frames = keep * m.share_frames + 1.0;
    m.share_zoom = keep * m.share_zoom + (m.info.zoom_paired ? 1.0 : 0.0);
    const float g = pair_gate(p, m), zg = zoom_gate(p, m);
    if (g != m.gate || zg != m.zgate) {
      m.gate = g;
      m.zgate = zg;
      update_applied(p);
    }
    if (frame % p.profile_every == 0) profile_step(p);
    if (renew) {
      std::swap(m.pyr_key, m.pyr_cur);
      std::copy(m.y.begin(), m.y.end(), m.y_key.begin());
      std::copy(reg, reg + m.n, m.reg_key.begin());
      m.key_x = m.pos_x;
      m.key_y = m.pos_y;
      m.has_key = true;
    }
    // Buffer this frame with its position, when the camera moved since the last one buffered.
    if (m.slot > 0) {
      const std::size_t last = static_cast<std::size_t>((m.slot - 1) % m.k);
      if (m.ring_frame[last] >= 0 &&
          std::hypot(m.pos_x - m.ring_x[last], m.pos_y - m.ring_y[last]) < p.store_step) {
        return;
      }
    }
    const std::size_t s = static_cast<std::size_t>(m.slot % m.k);
    std::copy(m.y.begin(), m.y.end(), m.ring.begin() + static_cast<std::ptrdiff_t>(s * m.n));
    m.ring_x[s] = m.pos_x;
    m.ring_y[s] = m.pos_y;
    m.ring_frame[s] = static_cast<double>(frame);
    ++m.slot;
  }

  // zoom: frame f of the history (one of the last kZoomHist).
  const float* zoom_frame(long long f) const noexcept {
    return state.zhist.data() + static_cast<std::size_t>(f % kZoomHist) * state.n;
  }

  // zoom: the temporal difference y_f − y_(f−kZoomSpan), blurred, into `pyr` (m.sub and
  // m.smooth are its scratch). The fixed pattern cancels in it; the scene's motion remains.
  void forget_zoom_differences() noexcept {
    std::fill(state.zring_frame.begin(), state.zring_frame.end(), -1LL);
  }

  // zoom: the pyramid of frame f's temporal difference, from the ring when it holds it (each
  // difference is built once, for the frame itself, and read again by the frames that pair
  // with it).
  const Pyramid& zoom_pyramid(long long f) noexcept {
    State& m = state;
    const auto slot = static_cast<std::size_t>(f % kZoomRing);
    if (m.zring_frame[slot] != f) {
      zoom_difference(f, m.zring[slot]);
      m.zring_frame[slot] = f;
    }
    return m.zring[slot];
  }

  void zoom_difference(long long f, Pyramid& pyr) noexcept {
    State& m = state;
    const int w = m.w, h = m.h, r = m.ztaps_r;
    float* d = m.sub.data();
    float* tmp = m.smooth.data();
    const float* a = zoom_frame(f);
    const float* b = zoom_frame(f - kZoomSpan);
    const float* taps = m.ztaps.data();
    over_bands([&](int y0, int y1, int) noexcept {
      const std::size_t i1 = static_cast<std::size_t>(y1) * w;
      for (std::size_t i = static_cast<std::size_t>(y0) * w; i < i1; ++i) d[i] = a[i] - b[i];
    });
    over_bands([&](int y0, int y1, int) noexcept { gaussian_rows_h(d, tmp, w, y0, y1, taps, r); });
    over_bands(
        [&](int y0, int y1, int) noexcept { gaussian_rows_v(tmp, d, w, h, y0, y1, taps, r); });
    pyr.build(d, w, h, m.levels);
  }

  // zoom: registers this frame's temporal difference to those kZoomGaps frames before, the
  // longest gap first (it decides whether the frame zooms), and learns the grain from each
  // pair that passes: a scale that moves the frame's corners by at least half a pixel more
  // than a translation would, and an alignment that explains the differences' change (the
  // evidence test of the translation pairs). Returns whether a pair taught.
  bool zoom_step(const Params& p, long long k) {
    State& m = state;
    const int w = m.w, h = m.h;
    // A screened frame only decides whether the next ones count: its smoothness test would
    // compare with a scale kZoomScreen frames old.
    const bool screen = !(m.zactive > 0);
    if (screen && k % kZoomScreen != 0) return false;
    const double reach = 0.5 * std::max(w, h);
    const Pyramid& zk = zoom_pyramid(k);
    bool taught = false;
    double rate = 0;  // the longest gap's (a - 1) per frame
    for (int gi = static_cast<int>(std::size(kZoomGaps)) - 1; gi >= 0; --gi) {
      const int g = kZoomGaps[gi];
      double* guess = m.zguess.data() + 3 * gi;
      const Pyramid& zj = zoom_pyramid(k - g);
      Similarity s0;
      s0.a = guess[0];
      s0.bx = guess[1];
      s0.by = guess[2];
      const bool longest = gi + 1 == static_cast<int>(std::size(kZoomGaps));
      // The longest gap decides at half resolution, which costs a quarter (the other gaps
      // run on zooming frames only); a pair that teaches is refined at full resolution.
      const int margin = p.margin + m.ztaps_r, level = longest ? std::min(1, m.levels - 1) : 0;
      Similarity s = longest ? register_similarity(zj, zk, s0, m.levels - 1, level, margin, 2, true,
                                                   pool.get())
                             : zfit[gi];
      const double r0 = longest ? zoom_unregistered(zj, zk, level, margin, m.sample) : zfit_r0[gi];
      const double ev = s.valid && r0 > 0 ? s.residual / r0 : 1.0;
      if (longest) {
        m.info.zoom_scale = s.valid ? s.a : 1.0;
        m.info.zoom_evidence = ev;
      }
      // A zoom is smooth: its scale changes little from frame to frame (the suite's zoom by
      // at most 0.02 px at the corners, a still scene's or a shake's chance fits by 0.1-4 px),
      // moves the corners by 0.5-8 px over the gap, and the shorter gaps agree with the
      // longest on its rate.
      bool ok = s.valid && s.inliers >= 0.5 &&
                ev < (level > 0 ? kZoomEvidenceHalf : kZoomEvidence) && std::fabs(s.bx) < w / 8.0 &&
                std::fabs(s.by) < h / 8.0;
      if (longest) {
        const double last = m.zlast;
        m.zlast = s.valid ? s.a : 1.0;
        ok = ok && std::fabs(s.a - 1) * reach >= 0.5 && std::fabs(s.a - 1) * reach <= 8;
        // A frame in the full test that is no smooth zoom ends it.
        if (!screen) ok = ok && std::fabs(s.a - last) * reach <= kZoomSmooth;
        m.zactive = ok ? 1 : 0;
        if (screen) return false;
      } else {
        ok = ok && std::fabs((s.a - 1) / g - rate) * kZoomGaps[std::size(kZoomGaps) - 1] * reach <=
                       kZoomAgree;
      }
      // Half resolution only screens: the pair must pass full resolution's evidence and scale
      // too.
      if (ok && level > 0) {
        s = register_similarity(zj, zk, s, 0, 0, margin, 2, true, pool.get());
        const double f0 = zoom_unregistered(zj, zk, 0, margin, m.sample);
        ok = s.valid && f0 > 0 && s.residual / f0 < kZoomEvidence &&
             std::fabs(s.a - 1) * reach >= 0.5 && std::fabs(s.a - 1) * reach <= 8;
      }
      if (!ok) {
        if (longest) return false;
        continue;
      }
      if (longest) rate = (s.a - 1) / g;
      guess[0] = s.a;
      guess[1] = s.bx;
      guess[2] = s.by;
      zoom_pair(m.l[k & 1], p, zoom_frame(k - g), s);
      taught = true;
      if (longest) fit_shorter_gaps(k, zk, margin);
    }
    if (taught) {
      update_weights(p, (++m.weight_clock % 4) == 0);
      update_applied(p);
    }
    return taught;
  }

  // zoom: the registrations of the gaps but the longest (zfit, zfit_r0), each from its own last
  // fit, one task each: they depend on nothing the longest's pair changes.
  void fit_shorter_gaps(long long k, const Pyramid& zk, int margin) {
    State& m = state;
    constexpr int n = static_cast<int>(kShorterGaps);
    const Pyramid* zj[n];
    for (int gi = 0; gi < n; ++gi) zj[gi] = &zoom_pyramid(k - kZoomGaps[gi]);
    auto job = [&](int gi, int) noexcept {
      const double* guess = m.zguess.data() + 3 * gi;
      Similarity s0;
      s0.a = guess[0];
      s0.bx = guess[1];
      s0.by = guess[2];
      zfit[gi] = register_similarity(*zj[gi], zk, s0, m.levels - 1, 0, margin, 1);
      zfit_r0[gi] = zoom_unregistered(*zj[gi], zk, 0, margin, zsample[gi]);
    };
    over_tasks(n, job);
  }

  // The change between this frame and a raw past frame yj over their temporal noise: the
  // robust std of the 5×5 mean of y − yj (in which the fixed pattern cancels) over the noise's,
  // σ/5 with σ the robust std of the difference's steps along the rows over √2 (white noise
  // changes from pixel to pixel, a moved scene's difference hardly). A still camera's is ≈ 1
  // but for the objects that move, which the median passes over. On a grid of every 3rd row
  // and 10th column: O(W·H·5/6).
  double change_over_noise(const float* yj) {
    State& m = state;
    const int w = m.w, h = m.h, r = 2;
    if (w <= 2 * r + 1 || h <= 2 * r + 1) return 0;
    const float* yc = m.y.data();
    auto diff = [&](int x, int y) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      return yc[i] - yj[i];
    };
    sample_grid(w, h, r, [&](int x, int y) { return diff(x + 1, y) - diff(x, y); });
    const double noise = robust_std(m.sample) / std::sqrt(2.0);
    sample_grid(w, h, r, [&](int x, int y) {
      float sum = 0;
      for (int v = y - r; v <= y + r; ++v)
        for (int u = x - r; u <= x + r; ++u) sum += diff(u, v);
      return sum;
    });
    const double side = 2 * r + 1, change = robust_std(m.sample) / (side * side);
    // Noise-free frames that differ changed beyond any noise (kMaxChange, finite to be saved).
    if (!(change > 0)) return 0;
    return noise > 0 ? std::min(change / (noise / side), kMaxChange) : kMaxChange;
  }

  // m.sample = f(x, y) over every 3rd row and 10th column (shifted by the row, so that no
  // column is favoured) of the w×h plane `margin` pixels in from its border.
  template <class F>
  void sample_grid(int w, int h, int margin, F&& f) {
    sample_grid(state.sample, w, h, margin, f);
  }
  template <class F>
  static void sample_grid(std::vector<float>& v, int w, int h, int margin, F&& f) {
    v.clear();
    for (int y = margin; y < h - margin; y += 3)
      for (int x = margin + y % 10; x < w - margin; x += 10) v.push_back(f(x, y));
  }

  // 1.4826 MAD of v (reordered).
  static double robust_std(std::vector<float>& v) {
    if (v.empty()) return 0;
    const float med = median_inplace(v.data(), v.size());
    for (float& x : v) x = std::fabs(x - med);
    return 1.4826 * median_inplace(v.data(), v.size());
  }

  // zoom: the robust std (1.4826 MAD about 0, every 30th pixel) of the two temporal
  // differences' difference (the paired frame's zj, this frame's zk) at pyramid level `level`,
  // unregistered. Robust, so that it measures the
  // typical pixel: a still scene's differences are noise but where objects move, and a mean would
  // count the objects, which a chance fit then explains.
  double zoom_unregistered(const Pyramid& zj, const Pyramid& zk, int level, int margin0,
                           std::vector<float>& v) const noexcept {
    const int w = zj.width(level), h = zj.height(level);
    const int margin = static_cast<int>(std::ceil(margin0 / std::ldexp(1.0, level)));
    const float* a = zj.data(level);
    const float* b = zk.data(level);
    sample_grid(v, w, h, margin, [&](int x, int y) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      return std::fabs(a[i] - b[i]);
    });
    if (v.empty()) return 0;
    return 1.4826 * median_inplace(v.data(), v.size());
  }

  // zoom: one pair's grain update. Pixel (x, y) of this frame saw what (x + n_x, y + n_y) of
  // the paired frame yj saw, to the remainders f: the scale makes n a function of x alone along
  // a row and of y alone down a column. The residual of the two, with this learner's estimate
  // of both, goes half to each pixel, weighted by (1 − (2f)²) per axis (a half-pixel remainder
  // teaches nothing) and down at the scene's edges, where a remainder leaves the most scene.
  void zoom_pair(Learner& L, const Params& p, const float* yj, const Similarity& s) {
    State& m = state;
    const int w = m.w, h = m.h;
    constexpr int kOut = std::numeric_limits<int>::min();
    // Each column's (row's) whole-pixel shift n under the similarity, kOut where the shifted
    // line leaves the frame, and the weight 1 − 4f² of its remainder f.
    auto lines = [&](int len, double b, std::vector<int>& shift, std::vector<float>& weight) {
      const double c = (len - 1) / 2.0;
      for (int i = 0; i < len; ++i) {
        const double t = (s.a - 1) * (i - c) + b;
        const double n = std::nearbyint(t), f = t - n;
        shift[static_cast<std::size_t>(i)] = i + n >= 0 && i + n < len ? static_cast<int>(n) : kOut;
        weight[static_cast<std::size_t>(i)] = static_cast<float>(1 - 4 * f * f);
      }
    };
    lines(w, s.bx, m.zn_col, m.zw_col);
    lines(h, s.by, m.zn_row, m.zw_row);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float* yk = m.y.data();
    const float* gr = L.grain.data();
    const float* sh = L.shade.data();
    // The scene of the paired frame (its input less the applied correction), 3×3-averaged,
    // for the slope weight: in m.smooth.
    float* sc = m.smooth.data();
    const float* ap = m.applied.data();
    over_bands([&](int y0, int y1, int) noexcept {
      for (int y = y0; y < y1; ++y) {
        const int ya = std::max(0, y - 1), yb = std::min(h - 1, y + 1);
        for (int x = 0; x < w; ++x) {
          const int xa = std::max(0, x - 1), xb = std::min(w - 1, x + 1);
          float t = 0;
          for (int yy = ya; yy <= yb; ++yy)
            for (int xx = xa; xx <= xb; ++xx) {
              const std::size_t i = static_cast<std::size_t>(yy) * w + xx;
              t += yj[i] - ap[i];
            }
          sc[static_cast<std::size_t>(y) * w + x] =
              t / static_cast<float>((yb - ya + 1) * (xb - xa + 1));
        }
      }
    });
    over_bands([&](int y0, int y1, int) noexcept {
      for (int y = y0; y < y1; ++y) {
        float* e = m.e.data() + static_cast<std::size_t>(y) * w;
        const int ny = m.zn_row[y];
        if (ny == kOut) {
          std::fill(e, e + w, nan);
          continue;
        }
        const int y2 = y + ny;
        const std::size_t r1 = static_cast<std::size_t>(y) * w,
                          r2 = static_cast<std::size_t>(y2) * w;
        const float dr = L.row[y] - L.row[y2];
        for (int x = 0; x < w; ++x) {
          const int nx = m.zn_col[x];
          if (nx == kOut || (nx == 0 && ny == 0)) {
            e[x] = nan;
            continue;
          }
          const int x2 = x + nx;
          e[x] = (yk[r1 + x] - yj[r2 + x2]) - (gr[r1 + x] - gr[r2 + x2]) - (L.col[x] - L.col[x2]) -
                 dr - (sh[r1 + x] - sh[r2 + x2]);
        }
      }
    });
    const double scale = robust_scale();
    if (!(scale > 0)) return;
    const float lim = static_cast<float>(p.outlier * std::max(scale, 0.5));
    const float ks = static_cast<float>(kZoomSlope / std::max(scale, 0.5));
    // Each pixel's share of its own update into d and of its paired end's into e (NaN where the
    // pair is left out), in parallel: the rates read the counts as they were before this pair.
    // The paired ends can coincide (a scale below 1 maps two columns to one), so their updates
    // and the counts are summed in one serial pass, in pixel order.
    float* d = m.sub.data();
    float* cnt = L.zcount.data();
    over_bands([&](int y0, int y1, int) noexcept {
      for (int y = y0; y < y1; ++y) {
        float* dr = d + static_cast<std::size_t>(y) * w;
        const int ny = m.zn_row[y];
        if (ny == kOut) {
          std::fill(dr, dr + w, 0.0f);
          continue;
        }
        const int y2 = y + ny;
        float* e = m.e.data() + static_cast<std::size_t>(y) * w;
        const int ya = std::max(0, y2 - 1), yb = std::min(h - 1, y2 + 1);
        for (int x = 0; x < w; ++x) {
          const float v = e[x];
          if (!(std::fabs(v) <= lim)) {
            dr[x] = 0;
            e[x] = nan;
            continue;
          }
          const int x2 = x + m.zn_col[x];
          const std::size_t i = static_cast<std::size_t>(y) * w + x,
                            j = static_cast<std::size_t>(y2) * w + x2;
          const int xa = std::max(0, x2 - 1), xb = std::min(w - 1, x2 + 1);
          const float gx = (sc[static_cast<std::size_t>(y2) * w + xb] -
                            sc[static_cast<std::size_t>(y2) * w + xa]) /
                           static_cast<float>(std::max(1, xb - xa));
          const float gy = (sc[static_cast<std::size_t>(yb) * w + x2] -
                            sc[static_cast<std::size_t>(ya) * w + x2]) /
                           static_cast<float>(std::max(1, yb - ya));
          const float q = ks * std::sqrt(gx * gx + gy * gy);
          const float wv = m.zw_col[x] * m.zw_row[y] / (1.0f + q * q) * v;
          dr[x] = static_cast<float>(0.5 / std::min(cnt[i] + 1.0, kZoomMemory)) * wv;
          e[x] = static_cast<float>(0.5 / std::min(cnt[j] + 1.0, kZoomMemory)) * wv;
        }
      }
    });
    for (int y = 0; y < h; ++y) {
      const int ny = m.zn_row[y];
      if (ny == kOut) continue;
      const float* e = m.e.data() + static_cast<std::size_t>(y) * w;
      for (int x = 0; x < w; ++x) {
        if (std::isnan(e[x])) continue;
        const std::size_t j = static_cast<std::size_t>(y + ny) * w + x + m.zn_col[x];
        d[j] -= e[x];
        cnt[static_cast<std::size_t>(y) * w + x] += 1;
        cnt[j] += 1;
      }
    }
    // The grain's mean is not observable from differences: kept at zero.
    double sum = 0;
    for (std::size_t i = 0; i < m.n; ++i) {
      L.grain[i] += d[i];
      sum += L.grain[i];
    }
    const float mu = static_cast<float>(sum / static_cast<double>(m.n));
    for (float& g : L.grain) g -= mu;
    const double keep = 1.0 - 1.0 / kResidualMemory;
    m.res_sq = keep * m.res_sq + scale * scale;
    m.res_count = keep * m.res_count + 1;
    L.zpairs += 1;
  }

  // Whether a registration reads the pyramids' full-resolution level (otherwise it is not kept).
  bool uses_level0(const Params& p) const noexcept {
    return std::min(p.register_level, state.levels - 1) == 0 || p.pair_level == 0;
  }

  // The band-pass of a registration image, in place (m.smooth is its scratch). The low-pass
  // takes out the pixel grain left in a corrected frame, which otherwise pulls the shift to
  // zero and, through the bilinear warp's smoothing of white noise, to half pixels of the
  // coarse level; the high-pass takes out the shading and bands the blur leaves dominant.
  void filter_registration(const Params& p, float* img) noexcept {
    State& m = state;
    float* tmp = m.smooth.data();
    const float* taps = m.reg_taps.data();
    const int r = m.reg_taps_r, w = m.w, h = m.h;
    const bool hp = p.register_highpass > 0;
    // The high-pass reads its input around every band while it writes img: the blur leaves
    // that input in a plane of its own.
    float* src = hp ? m.hp_src.data() : img;
    if (p.register_blur > 0) {
      over_bands(
          [&](int y0, int y1, int) noexcept { gaussian_rows_h(img, tmp, w, y0, y1, taps, r); });
      over_bands(
          [&](int y0, int y1, int) noexcept { gaussian_rows_v(tmp, src, w, h, y0, y1, taps, r); });
    } else if (hp) {
      std::copy(img, img + m.n, src);
    }
    if (!hp) return;
    // The box mean's column sums down column strips, kept at every band's first row; then each
    // band takes them on down its rows (in cache) and subtracts the mean along its rows.
    const int hr = p.register_highpass;
    double* seeds = m.hp_seeds.data();
    auto down = [&](int strip, int) noexcept {
      const int x0 = strip * kStripCols;
      box_mean_column_seeds(src, seeds, w, h, hr, kBandRows, x0, std::min(w, x0 + kStripCols));
    };
    over_tasks(nstrips, down);
    auto across = [&](int b, int who) noexcept {
      const int y0 = b * kBandRows;
      const auto t = static_cast<std::size_t>(who);
      box_mean_subtract_band(src, seeds + static_cast<std::size_t>(b) * w, img, w, h, hr, y0,
                             std::min(h, y0 + kBandRows), hp_band.data() + kBandRows * w * t,
                             row_sums.data() + 5 * static_cast<std::size_t>(w) * t);
    };
    over_tasks(nbands, across);
  }

  // Measures this frame's column and row profiles and counts them.
  void profile_step(const Params& p) {
    State& m = state;
    bool changed = false;
    for (int family = 0; family < 2; ++family) {
      const bool columns = family == 0;
      if (!(columns ? p.columns && p.profile_columns : p.rows && p.profile_rows)) continue;
      if ((columns ? m.h : m.w) < 8) continue;
      // The samples in one pass, then the lines' statistics in chunks on the pool (each line's
      // own, so the result does not depend on the thread count).
      line_samples(m.y.data(), m.w, m.h, columns, p.profile_radius, 2, m.prof_samples.data(),
                   m.prof_acc);
      const int lines = columns ? m.w : m.h, count = line_samples_count(m.w, m.h, columns, 2);
      const int chunks = (lines + kProfileLines - 1) / kProfileLines;
      auto medians = [&](int c, int who) noexcept {
        line_medians(m.prof_samples.data(), count, c * kProfileLines,
                     std::min(lines, (c + 1) * kProfileLines), m.prof_tmp[who],
                     m.prof_sort[static_cast<std::size_t>(who)], m.prof_med.data(),
                     m.prof_scale.data(), m.prof_se.data());
      };
      over_tasks(chunks, medians);
      const float floor = line_scale_floor(m.prof_scale.data(), lines, m.prof_tmp[0]);
      auto means = [&](int c, int) noexcept {
        line_clipped_means(m.prof_samples.data(), count, c * kProfileLines,
                           std::min(lines, (c + 1) * kProfileLines), m.prof_med.data(),
                           m.prof_scale.data(), floor, m.prof_mean.data(), m.prof_mean_se.data());
      };
      over_tasks(chunks, means);
      LineProfile& L = columns ? m.prof_col : m.prof_row;
      L.add(m.prof_mean.data(), m.prof_mean_se.data(), m.prof_med.data(), m.prof_se.data(),
            p.profile_memory);
      (columns ? m.prof_amp_col : m.prof_amp_row) = L.estimate(p.profile_start, p.profile_evidence);
      changed = true;
    }
    if (changed) update_applied(p);
  }

  // out = y − the applied correction, bounded like the other methods: [lo − range, hi + range].
  void write_output(MethodStep<Params>& io, float lo, float hi) const {
    const State& m = state;
    const float range = hi - lo, blo = lo - range, bhi = hi + range;
    const float *yp = m.y.data(), *ap = m.applied.data(), *A = m.gain.data();
    const float lvl = static_cast<float>(m.level);
    const bool gain = m.gain_active;
    over_bands([&](int y0, int y1, int) noexcept {
      for (int y = y0; y < y1; ++y) {
        const std::size_t b = static_cast<std::size_t>(y) * m.w;
        float* o = io.out.row(y);
        if (gain) {
          // y = A·S + B with B = offsets − (A − 1)·level: S = level + (y − offsets − level)/A.
          for (int x = 0; x < m.w; ++x)
            o[x] = std::clamp(lvl + (yp[b + x] - ap[b + x] - lvl) / A[b + x], blo, bhi);
        } else {
          for (int x = 0; x < m.w; ++x) o[x] = std::clamp(yp[b + x] - ap[b + x], blo, bhi);
        }
      }
    });
  }

  // Chooses the buffered frame whose displacement from this one is closest to a non-zero whole
  // vector, registers the two directly, and learns from the pair when the remainder is small.
  void pair_step(const Params& p, long long frame) {
    State& m = state;
    const int w = m.w, h = m.h;
    int best = -1;
    double best_frac = 1e9;
    for (int j = 0; j < m.k; ++j) {
      if (m.ring_frame[j] < 0) continue;
      const double dx = m.pos_x - m.ring_x[j], dy = m.pos_y - m.ring_y[j];
      const double rx = std::round(dx), ry = std::round(dy);
      if (std::hypot(dx, dy) < p.min_shift || std::fabs(dx) > w / 4.0 || std::fabs(dy) > h / 4.0)
        continue;
      const double frac = std::max(std::fabs(dx - rx), std::fabs(dy - ry));
      if (frac < best_frac - 1e-3 ||
          (frac < best_frac + 1e-3 && m.ring_frame[j] < m.ring_frame[best])) {
        best = j;
        best_frac = frac;
      }
    }
    if (best < 0 || best_frac > 2 * p.max_fraction + 0.1) return;
    const float* yj = m.ring.data() + static_cast<std::size_t>(best) * m.n;
    // The buffered frame corrected with today's estimate, registered directly to this one.
    float* zj = m.e.data();
    const float* ap = m.applied.data();
    over_bands([&](int y0, int y1, int) noexcept {
      const std::size_t i1 = static_cast<std::size_t>(y1) * w;
      for (std::size_t i = static_cast<std::size_t>(y0) * w; i < i1; ++i) zj[i] = yj[i] - ap[i];
    });
    filter_registration(p, zj);
    m.pyr_pair.build(zj, w, h, m.levels, uses_level0(p));
    const int finest = std::min(p.register_level, m.levels - 1);
    const double gx = m.pos_x - m.ring_x[best], gy = m.pos_y - m.ring_y[best];
    Shift sh = register_translation(m.pyr_pair, m.pyr_cur, gx, gy, finest, p.margin);
    bool registered = false;
    if (!learn_from(p, frame, yj, m.pyr_pair, sh, false, &registered)) {
      // A registration that passed its tests, but whose shift is no whole-pixel one, still
      // measured where the buffered frame is: its position from it, so that the next frame
      // chooses by it (a still camera otherwise chooses the same frame again at every frame,
      // its buffered position off by the chained positions' error).
      if (registered) {
        m.ring_x[best] = m.pos_x - sh.dx;
        m.ring_y[best] = m.pos_y - sh.dy;
      }
      return;
    }
    // The direct registration is the better position of this frame relative to the pair's.
    m.pos_x = m.ring_x[best] + sh.dx;
    m.pos_y = m.ring_y[best] + sh.dy;
    m.info.pair_lag = static_cast<double>(frame) - m.ring_frame[best];
  }

  // Which of the two estimates this frame teaches: by the camera's position on a checkerboard
  // of `block`-pixel cells, so that the two learn from different views and their agreement
  // is the pattern's, not the scene's that both saw (block 0: alternate frames).
  std::size_t learner_of(const Params& p, long long frame) const {
    if (p.block <= 0) return static_cast<std::size_t>(frame % 2);
    const auto cx = static_cast<long long>(std::floor(state.pos_x / p.block));
    const auto cy = static_cast<long long>(std::floor(state.pos_y / p.block));
    return static_cast<std::size_t>(((cx + cy) % 2 + 2) % 2);
  }

  // Learns from the pair of this frame (pyramid pyr_cur) and a past raw frame yj (pyramid pj)
  // registered at sh, when the registration passes every test: confident, explaining the
  // frames' difference better than no shift, one translation over the frame, long enough and
  // close to a whole-pixel vector (key: yj is the key frame, whose pair reports only
  // key-paired). Returns whether it learnt; sh becomes the shift learnt with
  // (refined at pair-level).
  bool learn_from(const Params& p, long long frame, const float* yj, const Pyramid& pj, Shift& sh,
                  bool key, bool* registered = nullptr) {
    State& m = state;
    const int w = m.w, h = m.h;
    const int finest = std::min(p.register_level, m.levels - 1);
    if (!sh.valid || !(sh.se <= p.max_shift_error)) return false;
    // The frames must show the motion: a baseline to the key that did last, else this pair.
    if (p.min_change > 0 && m.moved <= 0 &&
        (m.moved == 0 || !(change_over_noise(yj) > p.min_change)))
      return false;
    const int lm = std::max(1, p.margin >> finest);
    if (!(sh.residual < p.evidence * zero_shift_residual(pj, m.pyr_cur, finest, lm))) return false;
    if (!(translation_spread(pj, m.pyr_cur, sh.dx, sh.dy, finest, p.margin) <= p.max_spread))
      return false;
    // Finer only once corrections apply: before, the pattern left pulls a finer level harder.
    if (p.pair_level >= 0 && p.pair_level < finest &&
        std::min(m.l[0].pairs, m.l[1].pairs) >= p.min_pairs) {
      const Shift f = register_translation(pj, m.pyr_cur, sh.dx, sh.dy, p.pair_level, p.margin);
      if (f.valid && std::fabs(f.dx - sh.dx) <= 0.5 && std::fabs(f.dy - sh.dy) <= 0.5) {
        sh.dx = f.dx;
        sh.dy = f.dy;
      }
    }
    // The shift passed every test of a registration: what follows asks only whether the pair
    // is one to learn from.
    if (registered) *registered = true;
    const double rx = std::round(sh.dx), ry = std::round(sh.dy);
    const double frac = std::max(std::fabs(sh.dx - rx), std::fabs(sh.dy - ry));
    if (std::hypot(rx, ry) < p.min_shift - 0.5 || frac > p.max_fraction ||
        std::fabs(rx) > w / 4.0 || std::fabs(ry) > h / 4.0)
      return false;
    const int dx = static_cast<int>(rx), dy = static_cast<int>(ry);
    Learner& L = m.l[learner_of(p, frame)];
    if (L.pairs == 0) {
      L.view[8] = L.view[9] = m.pos_x;
      L.view[10] = L.view[11] = m.pos_y;
    }
    L.view[8] = std::min(L.view[8], m.pos_x);
    L.view[9] = std::max(L.view[9], m.pos_x);
    L.view[10] = std::min(L.view[10], m.pos_y);
    L.view[11] = std::max(L.view[11], m.pos_y);
    double* v = L.view.data() + (key ? 4 : 0);
    const bool novel = L.pairs == 0 || std::hypot(m.pos_x - v[0], m.pos_y - v[1]) >= p.new_view ||
                       std::hypot(sh.dx - v[2], sh.dy - v[3]) >= p.new_view;
    if (novel) {
      v[0] = m.pos_x;
      v[1] = m.pos_y;
      v[2] = sh.dx;
      v[3] = sh.dy;
    }
    const bool gain_on = p.gain && L.pairs >= p.gain_start;
    subpixel_term(yj, sh.dx - rx, sh.dy - ry, gain_on);
    const double scale = pair_residual(L, yj, dx, dy, m.sub.data(), gain_on);
    const double keep = 1.0 - 1.0 / kResidualMemory;
    m.res_sq = keep * m.res_sq + scale * scale;
    m.res_count = keep * m.res_count + 1;
    learn_pair(L, p, dx, dy, scale, gain_on, novel);
    // The weights move slowly: the grain's (two passes over both planes) is renewed every 4th
    // pair, the lines' every pair.
    update_weights(p, (++m.weight_clock % 4) == 0);
    update_applied(p);
    if (!key) {  // the key pair has its own flag (key-paired)
      m.info.paired = true;
      m.info.pair_dx = sh.dx;
      m.info.pair_dy = sh.dy;
      m.info.residual = scale;
    }
    return true;
  }

  CorrectorState view() const {
    const State& m = state;
    // out = (y − B)/A: B = offsets − (A − 1)·level.
    const float lvl = static_cast<float>(m.level);
    for (std::size_t i = 0; i < m.n; ++i)
      m.bias.data()[i] =
          m.gain_active ? m.applied[i] - (m.gain.data()[i] - 1.0f) * lvl : m.applied[i];
    return {m.gain.view(), m.bias.view(), {}, {}, {}};
  }
};

}  // namespace

IRNUC_REGISTER_METHOD(Structured, structured)

}  // namespace detail
}  // namespace irnuc
