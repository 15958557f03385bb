// SPDX-License-Identifier: Apache-2.0
// The streaming correction pipeline: a reader thread, the corrector on the calling thread and a
// writer thread, overlapping I/O with computation through small rings of preallocated frames.
#pragma once

#include <functional>

#include "irnuc/corrector.hpp"
#include "irnuc/io.hpp"

namespace irnuc {

/// Called on the correcting thread after each frame: its index, the raw input, the corrected
/// output (views valid only during the call) and the corrector (for diagnostics/state).
using FrameCallback = std::function<void(std::int64_t index, AnyConstView raw,
                                         ConstView<float> corrected, const Corrector& c)>;

/// What run_pipeline did; times in seconds.
struct PipelineResult {
  std::int64_t frames = 0;     ///< frames corrected
  std::int64_t emitted = 0;    ///< frames written / passed to on_frame (from frames.emit_from on)
  double seconds = 0;          ///< wall time of the whole run
  double correct_seconds = 0;  ///< time inside Corrector::process
};

/// Which of the reader's frames are emitted, for `--frames A:B`.
struct PipelineFrames {
  std::int64_t first_index = 0;  ///< the input frame number of the reader's first frame
  /// Frames numbered below this are corrected (the filter learns from them) but neither written
  /// nor passed to on_frame.
  std::int64_t emit_from = 0;
};

/// Runs `corrector` over every frame of `reader`, writing each corrected frame to `writer` (may
/// be null, with the input frame's raw header bytes when the reader has them) and calling
/// `on_frame` (may be empty) with the frame's input number (frames.first_index + k). Memory is
/// O(depth · frame), independent of the sequence length. Exceptions from any stage stop all
/// stages and are rethrown here, with the frame number added when the stage did not give one.
/// `depth` (≥ 1) frames are in flight per ring; `input_path` names the input in errors.
/// The bytes run_pipeline's rings hold for width×height frames: `depth` output frames of f32
/// and, unless the reader's views persist (a mapped file), `depth` input frames of 4 bytes a
/// sample.
std::uint64_t pipeline_ring_bytes(int width, int height, int depth, bool views_persist);

PipelineResult run_pipeline(SequenceReader& reader, Corrector& corrector, SequenceWriter* writer,
                            const FrameCallback& on_frame, const std::string& input_path,
                            int depth = 4, PipelineFrames frames = {});

}  // namespace irnuc
