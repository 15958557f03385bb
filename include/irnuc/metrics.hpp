// SPDX-License-Identifier: Apache-2.0
// Per-frame image quality metrics against a known truth (the paper's eqs 8 and 9 and common
// companions) and truth-free nonuniformity measures; all computed in double precision.
#pragma once

#include <limits>
#include <optional>
#include <span>
#include <string_view>

#include "irnuc/frame.hpp"

namespace irnuc {

// Common rules for every function here:
//  * Views may be strided; they are only read.
//  * `truth` and `test` must have the same width and height and must not be empty; otherwise
//    irnuc::InvalidArgument is thrown. Single-image measures throw it for an empty image.
//  * Sums are accumulated in double. NaN in an input propagates to the result.
//  * Cost is O(width·height) for every function, including uqi() (whatever the window).
//  * Variances and covariances use the unbiased N−1 denominator; a single sample has
//    variance 0 (it is constant), not 0/0.

/// Root mean squared error sqrt((1/n)·Σ(t−c)²), in DN. 0 when identical.
double rmse(ConstView<float> truth, ConstView<float> test);

/// The paper's eq. 8 exactly as printed: (1/n)·sqrt(Σ(t−c)²) = rmse/sqrt(n), in DN. It
/// shrinks with the pixel count, so it only compares runs of the same frame size.
double rmse_paper(ConstView<float> truth, ConstView<float> test);

/// The paper's eq. 9 over the whole frame (Wang–Bovik Q with global statistics):
///   Q = σ_tc/(σ_t σ_c) · 2 m_t m_c/(m_t²+m_c²) · 2 σ_t σ_c/(σ_t²+σ_c²)
///     = [2 m_t m_c/(m_t²+m_c²)] · [2 σ_tc/(σ_t²+σ_c²)],   range [−1, 1], 1 iff identical.
/// Degenerate cases: each of the two bracketed factors that is 0/0 counts as 1, because the
/// images then agree on that feature: both constant (σ_t = σ_c = 0) gives the luminance
/// factor alone (1 if the constants are equal — Wang & Bovik's own convention); both with
/// zero mean gives the structure factor alone. Only one image constant gives 0.
double q_index(ConstView<float> truth, ConstView<float> test);

/// Wang & Bovik (2002) universal quality index: the Q above computed on every window×window
/// sliding window (step 1, windows fully inside the image) and averaged over the
/// (width−window+1)·(height−window+1) windows. Degenerate windows follow the same rule as
/// q_index(); in particular a window constant in both images scores 2 m_t m_c/(m_t²+m_c²)
/// (1 when equal), which is what Wang & Bovik's reference code does. (Their code also
/// scores 1 when both window means are exactly 0 whatever the variances; here such a window
/// scores its structure factor instead.) Constant windows are detected exactly (counted
/// unequal neighbours), not by a floating-point threshold, so a constant offset or a flat
/// area never turns into rounding noise. Window sums come from summed-area tables of the
/// mean-removed images kept for window+1 rows, so memory is O(width·window).
/// window must be in [1, min(width, height)], else InvalidArgument.
double uqi(ConstView<float> truth, ConstView<float> test, int window = 8);

/// Peak signal-to-noise ratio 10·log10(peak²/MSE) in dB; +infinity when the images are
/// identical (MSE = 0). peak (e.g. 2^bits − 1, or the truth's dynamic range) must be finite
/// and > 0, else InvalidArgument.
double psnr(ConstView<float> truth, ConstView<float> test, double peak);

/// Roughness ρ = (‖h∗f‖₁ + ‖hᵀ∗f‖₁)/‖f‖₁ with h = [1, −1]: sum of absolute horizontal and
/// vertical first differences over valid pixel pairs only (no padding), divided by Σ|f|.
/// Dimensionless; 0 for a constant image. An all-zero image is perfectly smooth: 0.
double roughness(ConstView<float> img);

/// Column (stripe) noise in DN: the column means m_x, minus their centred 9-tap moving average
/// (columns x−4..x+4; near the left/right edges the window is clipped to the existing
/// columns, i.e. it averages fewer, off-centre columns), then the N−1 standard deviation of
/// these residuals over the columns. A smooth scene gives ≈ 0: the moving average removes any
/// trend that is linear over 9 columns exactly in the interior, but the clipped end windows
/// are off-centre, so a linear trend of slope s DN/column leaves residuals −2s, −1.5s, −s,
/// −0.5s at the first four columns (and the mirror at the last four). One column gives 0.
double column_noise(ConstView<float> img);

/// The same as column_noise() over the row means (horizontal stripes), in DN.
double row_noise(ConstView<float> img);

/// Spatial band-pass radii of temporal_sharpness(): a (2·kSharpInner+1)² box mean minus a
/// (2·kSharpOuter+1)² box mean, i.e. detail between about 3 and 17 pixels. The inner box
/// removes single-pixel temporal noise and blinking pixels; the outer one removes global and
/// slow changes (the camera's AGC, drifting offsets) that say nothing about scene detail.
inline constexpr int kSharpInner = 1;
inline constexpr int kSharpOuter = 8;

/// Temporal-difference sharpness of one frame pair, in DN: the RMS over the pixels of the
/// band-pass (see kSharpInner) of cur − prev. Fixed-pattern noise is static, so it cancels in
/// the difference: what is left is scene change (motion) plus temporal noise. Comparing a
/// corrected sequence's value with the raw's (sharpness_ratio() of their means) tells whether
/// the correction kept the scene detail (≈ 1), blurred it or burned the scene into its
/// estimate (< 1), or added flicker (> 1). The RMS is taken over the pixels at least
/// kSharpOuter from every border (all pixels when the frame is smaller than 2·kSharpOuter+1
/// in either direction). 0 for identical frames. Throws InvalidArgument for empty or
/// mismatched frames. Cost O(width·height); allocates three frames: stream with
/// TemporalSharpness instead.
double temporal_sharpness(ConstView<float> prev, ConstView<float> cur);

/// Streaming temporal_sharpness(): keeps the previous frame and every buffer, allocated once in
/// the constructor (width, height ≥ 1, else InvalidArgument); next() allocates nothing.
class TemporalSharpness {
 public:
  TemporalSharpness(int width, int height);
  /// Feeds the next frame (same shape, else InvalidArgument) and returns the sharpness of its
  /// difference from the previous one; NaN for the first frame after construction or reset().
  double next(ConstView<float> frame);
  /// Forgets the previous frame.
  void reset() { have_prev_ = false; }

 private:
  Frame<float> prev_, diff_, inner_, outer_;
  bool have_prev_ = false;
};

/// How much of the scene's frame-to-frame change leaks into a correction: temporal_sharpness()
/// of the correction (corrected − raw), streamed like TemporalSharpness. A correction that
/// learned only the static fixed pattern does not change, so this is ≈ 0 (exactly 0 for the
/// identity and for a fixed offset pattern); one that blurs the scene, or whose estimate follows
/// it (burn-in while the scene moves), changes with the scene. Divide its mean by the raw's
/// mean temporal_sharpness() for a dimensionless leak (sharpness_ratio() does that division).
/// In DN; NaN for the first frame. Buffers allocated once; next() allocates nothing.
class SceneLeak {
 public:
  SceneLeak(int width, int height) : sharp_(width, height), diff_(width, height) {}
  /// Feeds the next raw frame and its correction (same shape, else InvalidArgument).
  double next(ConstView<float> raw, ConstView<float> corrected);

 private:
  TemporalSharpness sharp_;
  Frame<float> diff_;
};

/// How much of the raw sequence's temporal detail a correction kept: the ratio of the mean
/// temporal_sharpness() of the corrected frames to the raw's over the same frames. ≈ 1 scene
/// detail kept, < 1 blurred or burned in, > 1 flicker added. NaN when either is not finite or
/// the raw's is 0 (a sequence without any change).
double sharpness_ratio(double corrected_sharpness, double raw_sharpness);

/// A value over the raw's value of a metric (MetricBetter::near_raw, MetricSpec::over): NaN
/// when either is not finite or the raw's is 0. sharpness_ratio() is this for sharpness.
inline double ratio_to_raw(double value, double raw) { return sharpness_ratio(value, raw); }

/// Radius of the box mean of static_scene(): a (2·kStaticRadius+1)² mean. A temporal mean keeps
/// the fixed pattern's pixel grain (a frame difference cancels it), and the grain would pass for
/// scene detail: a 9×9 mean cuts its RMS by 9, while objects, outlines and shading a few pixels
/// across and larger pass. Measured (docs/metrics.md): on simulated sequences with 1000 DN grain
/// the share lost read from the raw agrees with the one read from the truth within 0.05; with a
/// 5×5 band-pass instead it read up to 0.45 for a method that lost none.
inline constexpr int kStaticRadius = 4;

/// What a correction did to the still part of a scene, from two temporal means over the same
/// frames: of the raw input and of the corrected output. Both are smoothed (a box mean, see
/// kStaticRadius) and then destriped (each column's and each row's mean is removed, the overall
/// mean put back), because a fixed pattern of columns and rows is what a correction should
/// remove; the smoothed, destriped raw mean is then mostly the scene itself. Pixels within
/// kStaticRadius of a border are left out (all pixels when the frame is smaller than
/// 2·kStaticRadius+1 in either direction).
struct StaticScene {
  /// RMS of the corrected mean's (smoothed, destriped) over the raw mean's: ≈ 1 the still scene
  /// was kept, well below 1 the correction subtracted the still scene (burn-in), NaN when the
  /// raw mean is flat.
  double kept;
  /// Correlation of the correction map (corrected mean − raw mean, smoothed, destriped) with
  /// minus the raw mean: how scene-shaped the map is. ≈ 0 for a map of columns, rows and grain that
  /// does not line up with the scene; near 1 for a map that is a negative copy of the scene
  /// (burn-in); negative for a map that adds the scene (sharpening). NaN when either is flat.
  double map_scene;
  /// The share of the raw mean that the map subtracts: its projection on the raw mean, −⟨map,
  /// raw⟩/⟨raw, raw⟩. map_scene says the map is shaped like the scene, this says how much of the
  /// scene it takes away: a correction of a small fixed pattern can be scene-shaped and still take
  /// almost nothing. ≈ 0 kept, 1 the still scene fully removed. NaN when the raw mean is flat.
  double scene_loss;
};

/// static_scene() of the two temporal means (same shape, not empty, else InvalidArgument).
/// Cost O(width·height); allocates a few frames.
StaticScene static_scene(ConstView<float> raw_mean, ConstView<float> corrected_mean);

/// All the metrics of one frame; metric_table() describes each field (and addresses it by
/// MetricSpec::field), in this order.
struct FrameMetrics {
  double rmse;        ///< rmse(), DN
  double rmse_paper;  ///< rmse_paper() (eq. 8), DN
  double q;           ///< q_index() (eq. 9)
  double uqi;         ///< uqi() with an 8×8 window (NaN if the frame is smaller than 8×8)
  double psnr;        ///< psnr() with the given peak, dB
  double roughness;   ///< roughness(test)
  double colnoise;    ///< column_noise(test), DN
  double rownoise;    ///< row_noise(test), DN
  /// temporal_sharpness(previous test frame, test), DN; NaN for the first frame and from
  /// frame_metrics() (which sees one frame: SequenceMetrics fills it).
  double sharpness = std::numeric_limits<double>::quiet_NaN();
  /// SceneLeak of this frame's correction, DN; NaN unless SequenceMetrics was given the raw
  /// frame (evaluate --raw, compare) and for the first frame.
  double scene_leak = std::numeric_limits<double>::quiet_NaN();
};

/// What a metric needs besides the frame it scores.
enum class MetricNeeds {
  truth,  ///< a reference frame (simulated truth, blackbody-corrected data)
  none,   ///< nothing: a truth-free measure of the frame (or of its sequence)
  raw,    ///< the raw frame the scored one was corrected from
};

/// Which way a metric is better.
enum class MetricBetter {
  lower,
  higher,
  near_raw,  ///< closest to the raw's value: compared as the ratio to the raw's, best at 1
};

/// What a consumer asks the table for when it needs a metric for a job rather than a column:
/// the verdict of `irnuc compare`, its convergence and frame picks, the demo. Each role but
/// none is held by exactly one metric (metric_of_role()).
enum class MetricRole {
  none,
  truth_error,  ///< the error against a truth: with one, the lowest decides the verdict
  truth_match,  ///< the match with a truth: a run has converged once it stays above a level
  texture,      ///< truth-free residual pattern and texture: falls when the pattern is removed
  stripes,      ///< truth-free residual stripes (DN), read only when the raw has stripes
  detail,       ///< frame-to-frame scene detail, read over the raw's: ≈ 1 the scene was kept
  leak,         ///< how much the correction follows the scene, over the raw's detail: ≈ 0 kept
};

/// Options of MetricSpec::with_truth.
struct MetricArgs {
  double peak = 1;      ///< PSNR peak, finite and > 0 (read only by MetricSpec::uses_peak)
  int window = 8;       ///< UQI window, ≥ 1
  bool strict = false;  ///< a window larger than the frame throws instead of giving NaN
};

/// One metric: what it is, how it is computed and how the front ends show it. Every consumer
/// (evaluate, compare and its verdict, the CLI tables and help, Python, the reports, batch.csv)
/// reads these entries, so a metric is its function, its FrameMetrics field and one entry.
struct MetricSpec {
  const char* name;  ///< CSV column, Python key, summary.json key: [a-z_]+
  const char* unit;  ///< "DN", "dB" or "" (dimensionless)
  MetricBetter better;
  MetricNeeds needs;
  /// Needs the previous frame too (NaN for the first): SequenceMetrics streams it, there is
  /// no single-frame function.
  bool temporal = false;
  /// What the metric is called in a sentence ("column noise"), in messages such as the
  /// verdict's.
  const char* term;
  MetricRole role = MetricRole::none;
  const char* meaning;   ///< one line: what a value says
  const char* computed;  ///< one line: how it is computed
  double FrameMetrics::*field;
  /// needs truth: the per-frame function (truth, test); throws as the function it calls.
  double (*with_truth)(ConstView<float> truth, ConstView<float> test,
                       const MetricArgs& a) = nullptr;
  /// needs none and not temporal: the per-frame function of the test frame alone.
  double (*alone)(ConstView<float> test) = nullptr;
  bool uses_peak = false;  ///< with_truth reads MetricArgs::peak
  /// Reports: the axis label (with unit), the title of its per-frame figure ("" for none), the
  /// figure's caption, and whether the axis is logarithmic.
  const char* label;
  const char* figure = "";
  const char* caption = "";
  bool log_axis = false;
  int width, decimals;  ///< `irnuc evaluate`'s table: column width, decimals
  /// `irnuc compare`: carried in its CSV and summary.json; its table column and the verdict's
  /// winner key ("" for none), with width and decimals there.
  bool in_compare = true;
  const char* compare = "";
  int compare_width = 0, compare_decimals = 0;
  /// needs raw: the metric is shown over the raw's value of this metric (a name), not in DN.
  const char* over = nullptr;
  /// `irnuc demo`'s table: the column heading's word ("" for not shown; "WORD first" and
  /// "WORD final"), its width and decimals. A truth-free metric shown there is also printed
  /// for the truth.
  const char* demo = "";
  int demo_width = 0, demo_decimals = 0;
};

/// Every metric, in FrameMetrics order (the order of the CSV columns).
std::span<const MetricSpec> metric_table();

/// The entry called `name`, or null.
const MetricSpec* find_metric(std::string_view name);

/// The entry with role `r` (not MetricRole::none). Cost: a scan of the table.
const MetricSpec& metric_of_role(MetricRole r);

/// The value of metric `s` in `m` (FrameMetrics by entry).
inline double metric_value(const FrameMetrics& m, const MetricSpec& s) { return m.*s.field; }

/// Computes every metric of `test` that needs no previous frame. `truth` may be null (real
/// data without a reference): then the metrics that need a truth are NaN and `peak` is not
/// used. Throws InvalidArgument on a shape mismatch, an empty frame, or (with a truth) a bad
/// peak.
FrameMetrics frame_metrics(const ConstView<float>* truth, ConstView<float> test, double peak);

/// frame_metrics() of consecutive frames of one sequence, with the temporal metrics filled in
/// from the previous frame (and, given the raw frames, the scene leak). Buffers are allocated
/// once (width, height ≥ 1; the scene leak's on the first frame given a raw).
class SequenceMetrics {
 public:
  SequenceMetrics(int width, int height) : w_(width), h_(height), sharp_(width, height) {}
  /// The metrics of the sequence's next frame (arguments as frame_metrics()); `raw`, when
  /// given, is the raw frame `test` was corrected from (same shape), for MetricNeeds::raw.
  FrameMetrics next(const ConstView<float>* truth, ConstView<float> test, double peak,
                    const ConstView<float>* raw = nullptr);
  /// Only the temporal metrics that need nothing else (the others NaN), for a caller that
  /// wants those alone.
  FrameMetrics next_temporal(ConstView<float> test);

 private:
  int w_, h_;
  TemporalSharpness sharp_;
  std::optional<SceneLeak> leak_;
};

}  // namespace irnuc
