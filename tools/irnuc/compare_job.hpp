// SPDX-License-Identifier: Apache-2.0
// Several NUC methods run over one sequence with streaming metrics, for `irnuc compare`.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "irnuc/corrector.hpp"
#include "irnuc/frame_range.hpp"
#include "irnuc/io.hpp"
#include "irnuc/metrics.hpp"

namespace irnuc::cli {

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
  std::optional<double> peak;   ///< PSNR peak; default as `irnuc evaluate`
  double q_converged = 0.95;    ///< Q level that defines convergence
  long long ghost_window = 50;  ///< frames either side for the ghost excess
};

/// One method's (or the raw input's) results.
struct CompareRow {
  std::string method;                ///< "raw" for the uncorrected input
  std::vector<FrameMetrics> frames;  ///< per scored frame: frames[k] is input frame range0 + k
  std::vector<double> ghost_region;  ///< per frame |corrected − truth| in the object (or empty)
  FrameMetrics summary{};            ///< mean over the summary frames
  /// First frame (input numbering) after which Q stays ≥ q_converged; -1 = never; unset
  /// without a truth.
  std::optional<std::int64_t> converged;
  double ghost_excess;                     ///< DN, NaN without a ghost sidecar
  double correct_seconds = 0, mpix_per_s;  ///< NaN for the raw row
  ParamMap effective_params;
};

struct CompareResult {
  int width = 0, height = 0;
  std::int64_t range0 = 0;                       ///< input number of the first scored frame
  std::int64_t frames = 0, first = 0, last = 0;  ///< frames scored; summary [first, last) (input
                                                 ///< numbering)
  bool with_truth = false, with_ghost = false;
  std::vector<CompareRow> rows;  ///< raw first, then the methods in order
};

/// Runs every method over the input, computing the metrics frame by frame inside the pipeline
/// callback with the truth read in lockstep: memory is a few frames plus one metrics row per
/// frame and method. Throws InvalidArgument for bad methods/parameters/ranges and DataError for
/// mismatched sequences.
CompareResult run_compare_job(const CompareJob& job, bool progress);

/// Long-format per-frame CSV: method, frame, rmse, q, uqi, psnr, roughness, colnoise, rownoise,
/// ghost_region_error (one line per frame and row, raw included).
void write_compare_csv(const CompareResult& r, const std::string& path);
/// JSON summary of every row (NaN and "never" as null).
void write_compare_json(const CompareResult& r, const CompareJob& job, const std::string& path);

}  // namespace irnuc::cli
