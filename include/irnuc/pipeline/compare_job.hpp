// SPDX-License-Identifier: Apache-2.0
// Several NUC methods run over one sequence with streaming metrics, for `irnuc compare`.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "irnuc/corrector.hpp"
#include "irnuc/frame_range.hpp"
#include "irnuc/io.hpp"
#include "irnuc/metrics.hpp"

namespace irnuc {

/// What `irnuc compare` runs: every field has the meaning of the flag of the same name.
struct CompareJob {
  std::string input, truth;                ///< truth may be empty (real data)
  std::vector<std::string> methods;        ///< registry names, in table order
  std::map<std::string, ParamMap> params;  ///< per method; absent = defaults
  RawHints hints;
  std::string calibration_path;  ///< for two-point
  /// The frames scored (input numbering), of the input and the truth alike; each method runs
  /// from frame 0 and learns from the frames before the range unless start_at_range.
  FrameRange frames;
  bool start_at_range = false;
  /// Summary frames [first, last) (input numbering, inside `frames`); unset: the last 10% of
  /// the scored frames (at least one).
  std::optional<std::int64_t> first, last;
  std::optional<double> peak;  ///< PSNR peak; default as `irnuc evaluate`
  double q_converged = 0.95;   ///< MetricRole::truth_match level that defines convergence
  /// Frames (0-based) to capture for side-by-side pictures, besides the automatically picked
  /// still and moving ones; used only with frames_dir.
  std::vector<std::int64_t> show_frames;
  /// When set (a folder): writes there frames_raw.npy and frames_METHOD.npy (the shown frames,
  /// float32, in CompareResult::shown order) and correction_METHOD.npy (the mean of corrected −
  /// raw over the summary frames, one float32 frame).
  std::string frames_dir;
  long long ghost_window = 50;  ///< frames either side for the ghost excess
};

/// One method's (or the raw input's) results.
struct CompareRow {
  std::string method;                ///< "raw" for the uncorrected input
  std::vector<FrameMetrics> frames;  ///< per scored frame: frames[k] is input frame range0 + k
  std::vector<double> ghost_region;  ///< per frame |corrected − truth| in the object (or empty)
  FrameMetrics summary{};            ///< mean over the summary frames
  /// First frame (input numbering) after which the truth_match metric stays ≥ q_converged
  /// (−1: never); unset without a truth.
  std::optional<std::int64_t> converged;
  double ghost_excess;                     ///< DN, NaN without a ghost sidecar
  double correct_seconds = 0, mpix_per_s;  ///< NaN for the raw row
  /// static_scene() of the temporal means of the raw and the corrected frames over the settled
  /// frames (CompareResult::still_first to the last scored): what the still scene kept (1 for
  /// the raw row), how scene-shaped the mean correction map is and how much of the still scene
  /// it takes away (NaN and 0 for the raw row).
  StaticScene still{1.0, std::numeric_limits<double>::quiet_NaN(), 0.0};
  ParamMap effective_params;
};

struct CompareResult {
  int width = 0, height = 0;
  std::int64_t range0 = 0;                       ///< input number of the first scored frame
  std::int64_t frames = 0, first = 0, last = 0;  ///< frames scored; summary [first, last) (input
                                                 ///< numbering)
  /// First frame (input numbering) of the temporal means of CompareRow::still: a quarter into
  /// the scored frames (at least one in), so that the methods have learnt the pattern, as for
  /// pick_shown_frames(). Longer than the summary frames: a still scene burnt in over time
  /// shows in the mean of many frames, and the scene's own temporal noise averages out.
  std::int64_t still_first = 0;
  bool with_truth = false, with_ghost = false;
  std::vector<CompareRow> rows;  ///< raw first, then the methods in order
  /// The captured frames (only with CompareJob::frames_dir): index and why ("chosen", "still":
  /// least raw temporal change, "moving": most), in the order stored in the npy files.
  std::vector<std::pair<std::int64_t, std::string>> shown;
};

/// The frames to show, numbered as in the input (the raw row's frames are first..first+n−1):
/// the given ones, then the still and the moving frame picked from the raw row's per-frame
/// value of the MetricRole::detail metric (argmin and argmax over its frames max(1, n/4)..n−1, so
/// the methods have had time to settle). Duplicates are dropped; a given frame outside the range
/// throws InvalidArgument.
std::vector<std::pair<std::int64_t, std::string>> pick_shown_frames(
    const std::vector<FrameMetrics>& raw_frames, const std::vector<std::int64_t>& given,
    std::int64_t first = 0);

/// Runs every method over the input, computing the metrics frame by frame inside the pipeline
/// callback with the truth read in lockstep: memory is a few frames plus one metrics row per
/// frame and method. Throws InvalidArgument for bad methods/parameters/ranges and DataError for
/// mismatched sequences. Time O(methods · frames · W · H): the input is read once per method.
CompareResult run_compare_job(const CompareJob& job, bool progress);

/// A row's value of metric `s` as compare sets methods side by side (its table, summary.json,
/// the verdict's winners): over the raw row's MetricSpec::over metric when the entry names
/// one, over the raw's own value for MetricBetter::near_raw, else the value itself.
double compared_value(const MetricSpec& s, const FrameMetrics& m, const FrameMetrics& raw);

/// The columns of write_compare_csv(): method, frame, the MetricSpec::in_compare metrics that
/// are not temporal, ghost_region_error, the temporal ones.
std::vector<std::string> compare_csv_columns();

/// Long-format per-frame CSV of compare_csv_columns() (one line per frame and row, raw
/// included).
void write_compare_csv(const CompareResult& r, const std::string& path);
/// JSON summary of every row (NaN and "never" as null): each MetricSpec::in_compare metric
/// (compared_value() for one shown over another, plus NAME_ratio for a near-raw one), and the
/// shown frames.
void write_compare_json(const CompareResult& r, const CompareJob& job, const std::string& path);

}  // namespace irnuc
