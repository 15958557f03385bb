// SPDX-License-Identifier: Apache-2.0
// Entry points of irnuc::io: choosing the format of a path from the catalogue (formats.cpp).
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>

#include "io_internal.hpp"
#include "irnuc/memory_budget.hpp"

namespace irnuc {

using namespace io_detail;

namespace {

bool listed(const std::vector<std::string>& list, const std::string& ext) {
  return std::find(list.begin(), list.end(), ext) != list.end();
}

std::string joined(const std::vector<std::string>& list) {
  std::string s;
  for (const auto& e : list) s += (s.empty() ? "" : " ") + e;
  return s;
}

std::string out_of_memory(const SequenceInfo& info) {
  return "out of memory reading a " + shape_str(info.width, info.height, info.type) +
         " frame (std::bad_alloc)";
}

// Turns an allocation failure while decoding into a DataError naming the file and the frame.
class GuardedReader final : public SequenceReader {
 public:
  GuardedReader(std::unique_ptr<SequenceReader> r, std::string path)
      : r_(std::move(r)), path_(std::move(path)) {}
  const SequenceInfo& info() const override { return r_->info(); }
  bool next(AnyConstView& frame) override {
    try {
      return r_->next(frame);
    } catch (const std::bad_alloc&) {
      throw DataError(out_of_memory(r_->info()), {path_, r_->index()});
    }
  }
  std::int64_t index() const override { return r_->index(); }
  bool views_persist() const override { return r_->views_persist(); }
  std::span<const unsigned char> frame_header() const override { return r_->frame_header(); }

 private:
  std::unique_ptr<SequenceReader> r_;
  std::string path_;
};

std::unique_ptr<SequenceReader> open_unguarded(const std::string& path, const RawHints& hints) {
  if (hints.max_pixels < 1)
    throw InvalidArgument(
        "the frame-size ceiling must be at least 1 pixel, got " + std::to_string(hints.max_pixels),
        {path});
  if (path == "-") {
    check_raw_hints(hints, "-");
    return make_stream_reader(stdin, false, hints, "-", "stdin");
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw_os(path, "cannot open", errno);
  if (S_ISDIR(st.st_mode)) return open_image_folder(path, hints.max_pixels);
  if (const Format* f = format_for(lower_ext(path), false)) return f->open(path, hints);
  if (hints.width < 0 || hints.height < 0) check_raw_hints(hints, path);  // says what is wrong
  if (hints.width <= 0 || hints.height <= 0)
    throw InvalidArgument("not a known format (" + formats_text(false) +
                              "): to read it as headerless raw give its width and height",
                          {path});
  return open_raw_file(path, hints);
}

}  // namespace

std::unique_ptr<SequenceReader> open_sequence(const std::string& path, const RawHints& hints) {
  if (path.empty()) throw InvalidArgument("empty input path");
  try {
    auto r = open_unguarded(path, hints);
    // Before the first frame is decoded: a small file declaring a huge frame stops here, even
    // for a caller that only reads (a run checks its whole need again).
    const SequenceInfo& info = r->info();
    MemoryNeed need;
    need.add("reader", reader_buffer_bytes(info));
    need.add("a float frame for the caller",
             static_cast<std::uint64_t>(info.width) * static_cast<std::uint64_t>(info.height) * 4);
    check_memory_budget(need, hints.max_memory, path, info.width, info.height);
    return std::make_unique<GuardedReader>(std::move(r), path);
  } catch (const std::bad_alloc&) {
    throw DataError("out of memory opening the sequence (std::bad_alloc)", {path});
  }
}

std::unique_ptr<SequenceWriter> create_sequence(const std::string& path, int width, int height,
                                                PixelType type, const RawHints& hints) {
  if (path.empty()) throw InvalidArgument("empty output path");
  if (!shape_ok(width, height))
    throw InvalidArgument("invalid frame shape " + std::to_string(width) + "x" +
                              std::to_string(height) + " (each side 1..1048576)",
                          {path});
  const std::string ext = lower_ext(path);
  const bool video = listed(video_write_extensions(), ext);
  if (!hints.codec.empty() && !video)
    throw InvalidArgument("a codec ('" + hints.codec + "') is for video output (" +
                              joined(video_write_extensions()) + ")",
                          {path});
  if (path == "-") {
    check_no_display(hints, path, "raw");
    return create_raw_stream(stdout, width, height, type, hints, "-");
  }
  if (path.back() == '/' || is_directory(path)) {
    std::string name = path;
    while (name.size() > 1 && name.back() == '/') name.pop_back();
    return create_image_folder(path, width, height, type, lower_ext(name) == ".pgm", hints.display);
  }
  const Format* f = format_for(ext, true);
  if (!f) {  // an existing device or FIFO takes headerless raw whatever its name
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) f = format_for(".raw", true);
  }
  if (f) return f->create(path, width, height, type, hints);
  throw InvalidArgument(
      (ext.empty() ? std::string("has no extension") : "unknown output extension '" + ext + "'") +
          ": irnuc writes " + formats_text(true),
      {path});
}

Frame<float> read_image(const std::string& path) {
  if (is_directory(path))
    throw InvalidArgument("is a folder: read_image needs one image file", {path});
  const std::string ext = lower_ext(path);
  const Format* f = format_for(ext, false);
  if (!f || !f->image) {
    std::string list;
    for (const auto& e : formats())
      if (e.image) list += (list.empty() ? "" : ", ") + e.about.label;
    throw InvalidArgument("unsupported image format '" + ext + "' (expected " + list + ")", {path});
  }
  return f->image(path);
}

}  // namespace irnuc
