// SPDX-License-Identifier: Apache-2.0
// Simulated infrared sequences with a known truth (the paper's Figs 4–6): a scene seen by a
// moving camera through a detector with Gauss–Markov drifting per-pixel gain and bias.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "irnuc/frame.hpp"
#include "irnuc/params.hpp"

namespace irnuc {

/// What the simulated sequence stresses.
///  * pan: a camera panning over the scene, static nonuniformity (the paper's simulated case).
///  * ghost: pan, then stare (camera still) at a hot object, the object vanishes while the
///    camera keeps staring, then pan again (the paper's ghosting artefact, Fig. 8).
///  * drift: strong Gauss–Markov drift of gain and bias plus a slow global bias ramp.
///  * stripes: strong column and row stripe nonuniformity on top of the per-pixel one.
enum class Scenario { pan, ghost, drift, stripes };

/// "pan", "ghost", "drift" or "stripes".
const char* scenario_name(Scenario s) noexcept;
/// Parses a scenario name; throws irnuc::InvalidArgument listing the names otherwise.
Scenario parse_scenario(const std::string& s);
/// Every scenario's name, in declaration order.
std::vector<std::string> scenario_names();

/// How the camera moves over the scene (synthetic or image sources; applies to the pan, drift
/// and stripes scenarios, the ghost scenario has its own pan-stare-pan path and needs `pan`).
///  * pan: a smooth random walk (cubic B-spline, see pan_speed), ≤ pan_speed px/frame per axis.
///  * slow: the same kind of path, ≤ 0.25·pan_speed px/frame (Euclidean) at any time.
///  * stopgo: traffic: the pan path, but each cycle holds the camera exactly still for
///    stop_frames frames, then moves for go_frames frames (speeding up and slowing down
///    linearly over a quarter of them each).
///  * jitter: a hovering camera: smooth random sub-pixel shake within jitter_amplitude px of
///    a fixed point (a fast and a slow component).
///  * zoom: forward motion: the scene is magnified about the frame centre by
///    1 + zoom_rate·k at frame k (bilinear resampling), the camera otherwise fixed.
///  * still: a fixed camera; `objects` warm and cold objects (people, vehicles) cross it.
enum class Motion { pan, slow, stopgo, jitter, zoom, still };

/// "pan", "slow", "stopgo", "jitter", "zoom" or "still".
const char* motion_name(Motion m) noexcept;
/// Parses a motion name; throws irnuc::InvalidArgument listing the names otherwise.
Motion parse_motion(const std::string& s);
/// Every motion profile's name, in declaration order.
std::vector<std::string> motion_names();

/// Where the truth T_k comes from.
///  * synthetic: a procedural thermal world generated from the seed, seen through a window
///    moving on a smooth path (sub-pixel, bilinear).
///  * image: a caller's still image panned the same way, its values rescaled linearly
///    (min → working low, max → working high).
///  * external: the caller supplies every truth frame (Simulator::corrupt), used as is.
enum class SceneSource { synthetic, image, external };

/// Parameters of a simulation. Every DN value refers to the output bit depth. Fields left
/// unset (std::nullopt) get a default that depends on `bits` and `scenario` (see resolved());
/// `s` below is the bit-depth scale 2^bits / 65536 (1 for 16 bits, 1/4 for 14 bits).
struct SimulationParams {
  int width = 128;           ///< frame width, pixels, [8, 4096]
  int height = 128;          ///< frame height, pixels, [8, 4096]
  long long frames = 1500;   ///< sequence length, ≥ 1 (next() returns false after it)
  int bits = 16;             ///< raw bit depth, [8, 16]; raw is clipped to [0, 2^bits − 1]
  double gain_sigma = 0.08;  ///< std of the per-pixel gain A around 1, [0, 0.5]
  /// std of the per-pixel bias B, DN ≥ 0. Default 1000·s: severe, like the paper's
  /// simulated case (≈ 3 % of the truth's range).
  std::optional<double> bias_sigma;
  /// std of a per-column bias, DN ≥ 0. Default 250·s for `stripes`, else 0.
  std::optional<double> col_stripe_sigma;
  /// std of a per-row bias, DN ≥ 0. Default 150·s for `stripes`, else 0.
  std::optional<double> row_stripe_sigma;
  /// std of the temporal (readout) noise V, DN ≥ 0. Default 4·s ("a few DN").
  std::optional<double> noise_sigma;
  /// Gauss–Markov gain drift α in [0, 1]: A_k = α(A_{k−1} − 1) + 1 + w, w ~ N(0, √(1−α²)·σ_A)
  /// so the stationary std stays gain_sigma; 1 = no drift. Default 0.998 for `drift`
  /// (correlation time 500 frames, so the gains decorrelate within a 1500-frame run), else 1.
  std::optional<double> drift_alpha;
  /// Gauss–Markov bias drift β in [0, 1], the same for the per-pixel bias and the column/row
  /// stripes (each keeps its stationary std). Default 0.998 for `drift`, else 1.
  std::optional<double> drift_beta;
  /// Global bias ramp added to every pixel, DN per frame (frame k gets k·bias_ramp), finite,
  /// |·| ≤ 2^bits. Default 0.5·s for `drift` (+750 DN over 1500 frames at 16 bits), else 0.
  std::optional<double> bias_ramp;
  /// Multiplier of the optional real FPN template (added to the bias after removing its mean),
  /// finite. 1 adds the template in its own DN.
  double fpn_template_scale = 1.0;
  /// Camera speed scale, pixels/frame per axis, [0, 64]: the path is a cubic B-spline through
  /// a random walk of control points 50 frames apart, each step uniform in ±50·pan_speed per
  /// axis (reflected at the scene edges), starting at rest. The speed per axis never exceeds
  /// pan_speed; at 1 the camera travels ≈ 0.5 pixel/frame on average (sub-pixel, so every
  /// pixel sees smoothly varying irradiance). 0 keeps the camera still. It scales the slow and
  /// stopgo paths too; jitter, zoom and still do not use it.
  double pan_speed = 1.0;
  /// ghost scenario: first frame of the stare (camera still, hot object in view), ≥ 1.
  long long ghost_stare_start = 300;
  /// ghost scenario: first frame without the object (camera still staring), > stare start,
  /// < frames.
  long long ghost_leave = 700;
  /// ghost scenario: first frame of renewed panning, ≥ ghost_leave.
  long long ghost_resume = 800;
  std::uint64_t seed = 1;  ///< all randomness derives from it (std::mt19937_64 streams)
  Scenario scenario = Scenario::pan;
  /// Camera motion profile (see Motion). Anything but pan needs a synthetic or image source
  /// and a scenario other than ghost.
  Motion motion = Motion::pan;
  /// stopgo: frames the camera stands exactly still in each cycle, [1, 10^9].
  long long stop_frames = 120;
  /// stopgo: frames the camera moves in each cycle, [4, 10^9].
  long long go_frames = 80;
  /// jitter: the largest distance of the camera from its fixed point, pixels, [0, 32].
  double jitter_amplitude = 1.5;
  /// zoom: magnification growth per frame, [0, 0.05], with 1 + zoom_rate·(frames − 1) ≤ 16.
  /// At 0.002 the frame edges of a 320-pixel-wide frame move ≈ 0.3 px/frame at the start.
  double zoom_rate = 0.002;
  /// still: number of moving objects crossing the fixed view, [0, 64]; only with
  /// motion = still. Default 4 for still, else 0. Each is a warm person (upright ellipse,
  /// 12–25 % of the frame height, 0.3–1 px/frame) or a warm or cold vehicle (rectangle with a
  /// hot lower band, 15–30 % of the frame width, 0.8–2.5 px/frame), opaque, anti-aliased,
  /// crossing horizontally and re-entering periodically.
  std::optional<int> objects;
  /// Low-frequency offset pattern (optics shading, narcissus), added to the bias and fixed in
  /// time: std of a smooth random shading, DN ≥ 0 (at most 2^bits), 0 = none. It is a cubic
  /// B-spline through independent normals on a grid of shading_cell-pixel cells, scaled to a
  /// frame std of exactly this value; its autocorrelation is ≈ 1/2 at a lag of one cell.
  double shading_sigma = 0;
  /// Knot spacing of the shading, pixels, [2, 4096].
  double shading_cell = 64;
  /// Wide column bands of std bands_sigma and row bands of std bands_sigma/2, DN ≥ 0 (at most
  /// 2^bits), fixed in time, added to the bias; 0 = none. Each is a 1-D cubic B-spline profile
  /// through normals bands_width pixels apart, scaled to exactly that std over the frame.
  double bands_sigma = 0;
  /// Knot spacing of the bands, pixels, [2, 4096].
  double bands_width = 25;
  /// The null test: a perfect camera. Gain 1 and bias 0 everywhere (no per-pixel pattern,
  /// stripes, drift, ramp, shading or bands, whatever those fields say); raw is the truth plus
  /// the temporal noise, quantised. Refuses an fpn template.
  bool no_pattern = false;

  /// The numeric parameters by name (kebab-case, as `irnuc simulate --NAME` and the keywords of
  /// `irnuc.simulate`): each bound to its field with its per-field range; width, height,
  /// scenario and motion are set apart (size and names, not numbers). validate() adds the
  /// limits that depend on several fields.
  static const ParamTable<SimulationParams>& table();
  /// A copy with every unset field replaced by its default for `bits` and `scenario`.
  SimulationParams resolved() const;
  /// Checks the resolved values; throws irnuc::InvalidArgument naming the parameter, its
  /// value and the valid range.
  void validate() const;
};

/// The truth range the scene is mapped into, DN: [0.25, 0.70]·2^bits (16 bits: 16384–45875,
/// 14 bits: 4096–11469), leaving room for gain, bias and stripes before clipping.
double working_low(int bits) noexcept;
double working_high(int bits) noexcept;

/// Where and when the ghost scenario's hot object is, in frame coordinates.
struct GhostInfo {
  long long stare_start;         ///< first frame with the camera still and the object in view
  long long leave;               ///< first frame without the object (camera still)
  long long resume;              ///< first frame of renewed panning
  int x, y, width, height;       ///< bounding rectangle of the object's pixels
  double value;                  ///< the object's truth, DN (the working high)
  ConstView<std::uint8_t> mask;  ///< frame-sized, 1 on the object's pixels, 0 elsewhere
};

/// Calls f(name, value) on the ghost's timeline and rectangle, in the order above: the keys of
/// the simulation's JSON sidecar and of the Python ghost dict ("stare_start" ... "height").
template <class F>
void for_each_ghost_number(const GhostInfo& g, F&& f) {
  f("stare_start", g.stare_start);
  f("leave", g.leave);
  f("resume", g.resume);
  f("x", g.x);
  f("y", g.y);
  f("width", g.width);
  f("height", g.height);
}

/// Generates a simulated sequence frame by frame (each frame O(width·height); the objects of
/// `still` add O(their bounding boxes)). Construction validates the parameters and
/// draws the initial gain/bias in O(width·height); for `synthetic` it also builds the world,
/// the frame plus a camera excursion of 2× the frame size (clamped to [64, 512] pixels) in
/// each direction (128×128 frames: a 384×384 world, a few ms). Afterwards each frame costs
/// O(width·height) and allocates nothing.
/// Reproducible: the same parameters and inputs give bit-identical frames on every run. The
/// random streams are std::mt19937_64 (whose output the standard fixes) seeded from `seed`;
/// the normal sampler (Marsaglia polar with an own logarithm), the scene, the camera paths
/// of every motion profile, the zoom and the objects use only IEEE basic arithmetic, sqrt and
/// the exact floor/frexp, so the frames do not depend on the standard library or libm either
/// (they assume no fused multiply-add contraction, as in the default x86-64 build). The world
/// and the fixed pattern do not depend on `motion`: the same seed gives the same scene and
/// detector under every profile.
class Simulator {
 public:
  /// `image` is required for SceneSource::image (at least width×height, and larger in one
  /// dimension unless the motion is zoom or still; copied) and must be empty otherwise.
  /// `fpn_template`, if not empty, must be width×height; its mean is removed and it is added to
  /// every frame's bias times fpn_template_scale (it does not drift). `ghost` needs a synthetic or
  /// image source.
  explicit Simulator(const SimulationParams& params, SceneSource source = SceneSource::synthetic,
                     ConstView<float> image = {}, ConstView<float> fpn_template = {});
  ~Simulator();
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;

  int width() const noexcept;
  int height() const noexcept;
  int bits() const noexcept;
  /// 2^bits − 1.
  std::uint16_t max_value() const noexcept;
  /// The resolved parameters in use.
  const SimulationParams& params() const noexcept;
  SceneSource source() const noexcept;
  /// Index of the next frame (frames produced so far).
  long long frame_index() const noexcept;

  /// Produces the next frame: truth T_k (float DN) and raw Y_k = quantise(A_k T_k + B_k + V_k)
  /// (values 0..2^bits−1, rounded half up), both width×height (strided views allowed).
  /// Returns false, writing nothing, once `frames` frames have been produced. Throws
  /// InvalidArgument for a shape mismatch or an external source.
  bool next(FrameView<float> truth, FrameView<std::uint16_t> raw);
  /// External source: corrupts the caller's truth frame (DN of this bit depth) into raw. Same
  /// return convention as next(); throws InvalidArgument for a shape mismatch or a
  /// non-external source and DataError for a non-finite truth value.
  bool corrupt(ConstView<float> truth, FrameView<std::uint16_t> raw);

  /// The true per-pixel gain A_k and total bias B_k (per-pixel + stripes + template + ramp, DN)
  /// of the last produced frame (before the first: those of frame 0). The raw value is exactly
  /// floor(double(A)·double(T) + double(B) + V + 0.5), clipped.
  ConstView<float> gain() const noexcept;
  ConstView<float> bias() const noexcept;
  /// Top-left corner of the camera window in scene pixels for the last produced frame
  /// (before the first: frame 0's). Always 0 for an external source. Frame 0 is at an integer
  /// position, so its truth is an exact copy of the (rescaled) scene there.
  /// For zoom this is the corner of the magnified (smaller) window.
  double camera_x() const noexcept;
  double camera_y() const noexcept;
  /// Magnification of the last produced frame (before the first: frame 0's): 1 + zoom_rate·k
  /// for zoom, else 1.
  double camera_scale() const noexcept;
  /// Frame-sized, 1 on the pixels any `still` object touches in the last produced frame
  /// (before the first: all 0), 0 elsewhere; empty (0×0) when there are no objects. Valid
  /// while the simulator lives; overwritten by next().
  ConstView<std::uint8_t> object_mask() const noexcept;
  /// The ghost object's region and timing (valid while the simulator lives); null unless the
  /// scenario is ghost.
  const GhostInfo* ghost() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Mean |corrected − truth| over the pixels where mask ≠ 0 (the ghost object's region), DN.
/// All three views must have the same shape (InvalidArgument otherwise); NaN if the mask is
/// empty.
double region_abs_error(ConstView<float> truth, ConstView<float> corrected,
                        ConstView<std::uint8_t> mask);

/// Ghost excess, DN: the mean of region_error over frames [leave, leave + window) minus its
/// mean over [stare_start − window, stare_start): how much worse the corrected frames are in
/// the object's region right after it left (the ghost) than while the camera was still
/// panning before the stare. region_error[k] is region_abs_error() of frame k. Both ranges
/// are clipped to [0, region_error.size()); throws InvalidArgument if either is then empty
/// or window < 1.
double ghost_excess(std::span<const double> region_error, const GhostInfo& info,
                    long long window = 50);

}  // namespace irnuc
