// SPDX-License-Identifier: Apache-2.0
// Frame ranges and the range-restricted reader (see irnuc/frame_range.hpp).
#include "irnuc/frame_range.hpp"

#include <cctype>
#include <limits>

#include "irnuc/error.hpp"

namespace irnuc {

std::string FrameRange::text() const {
  return std::to_string(first) + ":" + (last < 0 ? std::string() : std::to_string(last));
}

namespace {

// A non-negative decimal integer filling the whole of `s`; false otherwise.
bool parse_index(const std::string& s, std::int64_t& v) {
  if (s.empty() || s.size() > 18) return false;
  v = 0;
  for (char c : s) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
    v = v * 10 + (c - '0');
  }
  return true;
}

class RangeReader final : public SequenceReader {
 public:
  RangeReader(std::unique_ptr<SequenceReader> inner, FrameRange range, std::string path)
      : inner_(std::move(inner)), range_(range), path_(std::move(path)) {
    info_ = inner_->info();
    const std::int64_t n = info_.frames;
    if (n >= 0) {
      if (range_.first >= n) throw no_frame(n);
      const std::int64_t end = range_.last < 0 ? n : std::min(range_.last, n);
      info_.frames = end - range_.first;
    }
  }
  const SequenceInfo& info() const override { return info_; }
  bool views_persist() const override { return inner_->views_persist(); }
  std::span<const unsigned char> frame_header() const override { return inner_->frame_header(); }

  bool next(AnyConstView& frame) override {
    if (!skipped_) {
      skipped_ = true;
      AnyConstView v;
      for (std::int64_t i = 0; i < range_.first; ++i)
        if (!inner_->next(v)) throw no_frame(i);
    }
    if (range_.last >= 0 && range_.first + index_ >= range_.last) return false;
    if (!inner_->next(frame)) return false;
    ++index_;
    return true;
  }

 private:
  DataError no_frame(std::int64_t n) const {
    return DataError("--frames " + range_.text() + " selects no frame: the sequence holds " +
                         std::to_string(n) + " frame" + (n == 1 ? "" : "s") + " (0.." +
                         std::to_string(n - 1) + ")",
                     {path_, -1});
  }

  std::unique_ptr<SequenceReader> inner_;
  FrameRange range_;
  std::string path_;
  SequenceInfo info_;
  bool skipped_ = false;
};

}  // namespace

FrameRange parse_frame_range(const std::string& text) {
  FrameRange r;
  const std::size_t colon = text.find(':');
  const std::string a = colon == std::string::npos ? text : text.substr(0, colon);
  const std::string b = colon == std::string::npos ? "" : text.substr(colon + 1);
  const bool ok = (text.empty() || colon != std::string::npos) &&
                  (a.empty() || parse_index(a, r.first)) && (b.empty() || parse_index(b, r.last));
  if (!ok)
    throw InvalidArgument("frame range '" + text +
                          "' is not A:B (0-based, B excluded, as in Python: 100:400, 100:, :400)");
  if (b.empty()) r.last = -1;
  if (r.last >= 0 && r.last <= r.first)
    throw InvalidArgument("frame range '" + text + "' is empty: B must be greater than A");
  return r;
}

std::unique_ptr<SequenceReader> restrict_frames(std::unique_ptr<SequenceReader> inner,
                                                FrameRange range, const std::string& path) {
  if (range.whole()) return inner;
  return std::make_unique<RangeReader>(std::move(inner), range, path);
}

}  // namespace irnuc
