// The streaming correction pipeline: a reader thread, the corrector on the calling thread and a
// writer thread, overlapping I/O with computation through small rings of preallocated frames.
#pragma once

#include <functional>

#include "irnuc/corrector.hpp"
#include "irnuc/io.hpp"

namespace irnuc::cli {

/// Called on the correcting thread after each frame: its index, the raw input, the corrected
/// output (views valid only during the call) and the corrector (for diagnostics/state).
using FrameCallback = std::function<void(std::int64_t index, AnyConstView raw,
                                         ConstView<float> corrected, const Corrector& c)>;

struct PipelineResult {
  std::int64_t frames = 0;
  double seconds = 0;          ///< wall time of the whole run
  double correct_seconds = 0;  ///< time inside Corrector::process
};

/// Runs `corrector` over every frame of `reader`, writing each corrected frame to `writer` (may
/// be null) and calling `on_frame` (may be empty). Memory is O(depth · frame), independent of the
/// sequence length. Exceptions from any stage stop all stages and are rethrown here, with the
/// frame index added when the stage did not give one.
PipelineResult run_pipeline(SequenceReader& reader, Corrector& corrector, SequenceWriter* writer,
                            const FrameCallback& on_frame, const std::string& input_path,
                            int depth = 4);

}  // namespace irnuc::cli
