// SPDX-License-Identifier: Apache-2.0
// read_first_frame(): the first frame read before the consumer sizes anything by the header.
#include "irnuc/first_frame.hpp"

#include "irnuc/error.hpp"

namespace irnuc {

namespace {

class FirstFrameReader final : public SequenceReader {
 public:
  FirstFrameReader(std::unique_ptr<SequenceReader> inner, const std::string& path)
      : inner_(std::move(inner)) {
    if (!inner_->next(first_)) throw DataError("the input holds no frames", {path, -1});
  }
  const SequenceInfo& info() const override { return inner_->info(); }
  bool next(AnyConstView& frame) override {
    // The first view stays valid until the inner reader's next call, which only comes now.
    if (pending_) {
      pending_ = false;
      frame = first_;
    } else if (!inner_->next(frame)) {
      return false;
    }
    ++index_;
    return true;
  }
  bool views_persist() const override { return inner_->views_persist(); }
  std::span<const unsigned char> frame_header() const override { return inner_->frame_header(); }

 private:
  std::unique_ptr<SequenceReader> inner_;
  AnyConstView first_;
  bool pending_ = true;
};

}  // namespace

std::unique_ptr<SequenceReader> read_first_frame(std::unique_ptr<SequenceReader> inner,
                                                 const std::string& path) {
  return std::make_unique<FirstFrameReader>(std::move(inner), path);
}

}  // namespace irnuc
