// SPDX-License-Identifier: Apache-2.0
// A reader adapter that reads the first frame up front, so that a consumer allocates its
// frame-sized buffers (corrector, pipeline rings) only once the input has shown a real frame.
#pragma once

#include <memory>
#include <string>

#include "irnuc/io.hpp"

namespace irnuc {

/// Reads the first frame of `inner` now and returns a reader that returns it first, then the
/// rest of `inner` (info(), views_persist() and frame_header() are the inner reader's; index()
/// counts the frames returned). A header that declares a huge frame but a file or stream that
/// holds none is thus refused before anything frame-sized exists: DataError "the input holds no
/// frames" naming `path`, or the inner reader's own error for a truncated first frame. O(1)
/// beyond what `inner` allocates for one frame.
std::unique_ptr<SequenceReader> read_first_frame(std::unique_ptr<SequenceReader> inner,
                                                 const std::string& path);

}  // namespace irnuc
