// SPDX-License-Identifier: Apache-2.0
// Frame ranges "A:B" (0-based, end exclusive, as Python slices) and readers restricted to one.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "irnuc/io.hpp"

namespace irnuc {

/// Frames first, first + 1, ..., last − 1 of a sequence (0-based). last < 0: to the end.
struct FrameRange {
  std::int64_t first = 0;
  std::int64_t last = -1;
  /// True when the range selects every frame (0:).
  bool whole() const { return first == 0 && last < 0; }
  /// True when frame `i` (0-based) lies in the range.
  bool contains(std::int64_t i) const { return i >= first && (last < 0 || i < last); }
  /// "A:B", or "A:" when open-ended.
  std::string text() const;
};

/// Parses "A:B", "A:" or ":B" (A ≥ 0, B > A; "" and ":" are the whole sequence). Throws
/// InvalidArgument naming the text otherwise ("5", "3:3", "-1:4", "a:b").
FrameRange parse_frame_range(const std::string& text);

/// A reader that returns only frames [range.first, range.last) of `inner`: the frames before
/// range.first are read and dropped on the first next() (O(first) decode time, O(1) memory), and
/// next() returns false after range.last − 1. info().frames is the range's length when the
/// inner count is known (−1 otherwise); frame_header() and views_persist() are the inner
/// reader's. Throws DataError naming `path` when the sequence ends before range.first (on
/// construction when the count is known, else on the first next()).
std::unique_ptr<SequenceReader> restrict_frames(std::unique_ptr<SequenceReader> inner,
                                                FrameRange range, const std::string& path);

}  // namespace irnuc
