// SPDX-License-Identifier: Apache-2.0
// A whole correction run, file to file, shared by `correct`, `demo` and `compare`.
#pragma once

#include <string>
#include <vector>

#include "irnuc/corrector.hpp"
#include "irnuc/frame_range.hpp"
#include "irnuc/io.hpp"

namespace irnuc::cli {

struct CorrectJob {
  std::string input, output;  ///< output may be empty: no corrected sequence written
  std::string method = default_method_name();
  ParamMap params;
  RawHints hints;
  std::string calibration_path;
  std::string bad_pixels_path;  ///< static bad-pixel map (bad_pixel_io.hpp), or empty
  std::string stats_path, meta_path;
  std::string out_dtype;  ///< "" = f32 where the output format allows, else u16
  int probe_x = -1, probe_y = -1;
  /// The frames output (and in --stats, numbered as in the input); the filter runs from frame 0
  /// and learns from the frames before the range unless start_at_range.
  FrameRange frames;
  bool start_at_range = false;
  /// A .irnuc state to continue from, or a calibration (.npy) to warm-start a Kalman method.
  std::string state_in;
  std::string state_out;      ///< where to save the state after the run ("" = not saved)
  bool method_given = false;  ///< `method` was asked for (a state of another one is refused)
};

struct CorrectSummary {
  std::int64_t frames = 0;
  int width = 0, height = 0;
  double seconds = 0, correct_seconds = 0, mpix_per_s = 0;
  ParamMap effective_params;
};

/// Runs the job; every output (sequence, stats, meta) appears only when the whole run succeeded.
CorrectSummary run_correct_job(const CorrectJob& job, bool progress);

/// The corrector of a job: from its --state-in (a saved state, checked against the input's
/// shape and the job's method and parameters, or a calibration warm start) or fresh. DataError
/// naming the state file when it does not fit.
std::unique_ptr<Corrector> make_job_corrector(const CorrectJob& job, int width, int height,
                                              const MethodContext& ctx);

/// The sample type an output path gets by default: f32 unless the format cannot hold it (PNG/PGM
/// and folders of them, video) or a display stretch is asked for (then u16).
PixelType default_output_type(const std::string& path, const RawHints& hints = {});

}  // namespace irnuc::cli
