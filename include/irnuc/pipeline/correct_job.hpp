// SPDX-License-Identifier: Apache-2.0
// A whole correction run, file to file, shared by `correct`, `demo` and `compare`.
#pragma once

#include <string>
#include <vector>

#include "irnuc/corrector.hpp"
#include "irnuc/frame_range.hpp"
#include "irnuc/io.hpp"
#include "irnuc/memory_budget.hpp"
#include "irnuc/pipeline/run_request.hpp"

namespace irnuc {

/// What `irnuc correct` runs: every field has the meaning of the flag of the same name. The
/// method, parameters and --state-in are the RunRequest, resolved once by run_correct_job.
struct CorrectJob : RunRequest {
  std::string input, output;  ///< output may be empty: no corrected sequence written
  RawHints hints;             ///< shape and type of headerless input, video rate, display stretch
  std::string calibration_path;  ///< two-point calibration (.npy) for methods that need one
  std::string bad_pixels_path;   ///< static bad-pixel map (bad_pixel_io.hpp), or empty
  /// Per-frame diagnostics CSV and the run's JSON record (parameters, input, timing), or empty.
  std::string stats_path, meta_path;
  std::string out_dtype;           ///< "" = default_output_type(), else parse_pixel_type()'s names
  int probe_x = -1, probe_y = -1;  ///< probe pixel (0-based, inside the frame), -1 = none
  /// The frames output (and in --stats, numbered as in the input); the filter runs from frame 0
  /// and learns from the frames before the range unless start_at_range.
  FrameRange frames;
  bool start_at_range = false;
  std::string state_out;  ///< where to save the state after the run ("" = not saved)
};

/// What a correction run did.
struct CorrectSummary {
  std::string method;          ///< the method that ran (a state's, when none was asked for)
  std::int64_t frames = 0;     ///< frames written (the range)
  std::int64_t corrected = 0;  ///< frames the filter ran over (the range and the ones before)
  int width = 0, height = 0;
  /// Wall time of the whole job, s: from opening the input to the last frame written (the
  /// method's set-up, reading and writing included; not the final renames). setup_seconds: the
  /// method's set-up (its state allocated and filled, a saved state loaded); correct_seconds:
  /// the time inside Corrector::process. mpix_per_s: corrected megapixels per second of
  /// `seconds`.
  double seconds = 0, setup_seconds = 0, correct_seconds = 0, mpix_per_s = 0;
  ParamMap effective_params;  ///< every parameter as used (derived ones resolved)
  std::string rate_note;      ///< the output video's frame rate and its source ("" if no video)
  /// What the user may not expect, said once (e.g. the output's sample type when it was not
  /// asked for); the CLI prints them.
  std::vector<std::string> notes;
};

/// Runs the job; every output (sequence, stats, meta) appears only when the whole run succeeded.
/// `progress`: a progress line on stderr. Streams through run_pipeline: memory O(a few frames
/// plus the method's state), time O(frames · W · H). DataError/IoError naming the file and
/// frame for bad input, InvalidArgument for a bad job.
CorrectSummary run_correct_job(const CorrectJob& job, bool progress);

/// What the job allocates for a sequence of `info` (its reader's views persisting or not), part
/// by part: the resolved method's declared working bytes, the pipeline's rings, the reader's and
/// writer's buffers, a calibration and a bad-pixel map. run_correct_job checks it against
/// job.hints.max_memory before the first frame.
MemoryNeed correct_job_need(const CorrectJob& job, const ResolvedRun& run, const SequenceInfo& info,
                            bool views_persist);

/// The sample type an output path gets by default: f32 unless the format cannot hold it or a
/// display stretch is asked for. PNG/PGM images (and folders of them) then keep the input's
/// sample type (u8 or u16; u16 for a float input), video and stretched TIFF get u16.
PixelType default_output_type(const std::string& path, const RawHints& hints = {},
                              PixelType input = PixelType::f32);

/// The display stretch an output path gets when none was given (`given` preset): auto for
/// PNG/PGM images and folders of them (an image viewer shows raw DN as black), else `given`
/// (video writers choose their own; npy, raw and TIFF keep the values).
DisplayStretch default_output_display(const std::string& path, const DisplayStretch& given);

/// Refuses (InvalidArgument naming `path`) before anything is read or written an output that
/// cannot hold `frames` frames: a single .png/.pgm file for more than one. frames < 0 (a
/// stream) is not checked here: the writer refuses the second frame then.
void check_output_holds(const std::string& path, std::int64_t frames);

/// Refuses (InvalidArgument naming `path`) --width/--height that contradict the shape a
/// self-describing input (video, TIFF, npy, images) states; raw input takes them as given.
void check_raw_shape_hints(const std::string& path, const SequenceInfo& info,
                           const RawHints& hints);

}  // namespace irnuc
