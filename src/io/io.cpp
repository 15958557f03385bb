// SPDX-License-Identifier: Apache-2.0
// Entry points of irnuc::io: choosing the format from a path, and still images as float.
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>

#include "io_internal.hpp"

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
  const std::string ext = lower_ext(path);
  if (ext == ".npy") return open_npy(path);
  if (ext == ".tif" || ext == ".tiff") return open_tiff(path, hints.max_pixels);
  if (ext == ".png" || ext == ".pgm" || ext == ".pnm")
    return open_single_image(path, hints.max_pixels);
  if (listed(video_read_extensions(), ext)) {
    const VideoBackend* v = video_backend();
    if (!v) throw_no_video(path);
    return v->open(path, hints.max_pixels);
  }
  if (hints.width < 0 || hints.height < 0) check_raw_hints(hints, path);  // says what is wrong
  if (hints.width <= 0 || hints.height <= 0)
    throw InvalidArgument(
        "not a known format (.npy, .tif/.tiff, .png, .pgm, a folder of them, or a video: " +
            joined(video_read_extensions()) +
            "): to read it as headerless raw give its width and height",
        {path});
  return open_raw_file(path, hints);
}

}  // namespace

std::unique_ptr<SequenceReader> open_sequence(const std::string& path, const RawHints& hints) {
  if (path.empty()) throw InvalidArgument("empty input path");
  try {
    return std::make_unique<GuardedReader>(open_unguarded(path, hints), path);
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
  if (ext == ".npy") {
    check_no_display(hints, path, "npy");
    return create_npy(path, width, height, type, hints.big_endian);
  }
  if (ext == ".tif" || ext == ".tiff")
    return create_tiff(path, width, height, type, hints.big_endian, hints.display);
  if (ext == ".png" || ext == ".pgm")
    return create_single_image(path, width, height, type, ext == ".pgm", hints.display);
  if (video) {
    const VideoBackend* v = video_backend();
    if (!v) throw_no_video(path);
    return v->create(path, width, height, type, hints);
  }
  struct stat st {};
  const bool device = ::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode);
  if (listed(raw_write_extensions(), ext) || device) {
    check_no_display(hints, path, "raw");
    return create_raw_file(path, width, height, type, hints);
  }
  throw InvalidArgument(
      (ext.empty() ? std::string("has no extension") : "unknown output extension '" + ext + "'") +
          ": irnuc writes .npy, .tif/.tiff, .png/.pgm (one frame), a folder ending in '/', " +
          (video_enabled() ? "video " + joined(video_write_extensions()) + ", "
                           : std::string("video .mp4/.mkv (when built with IRNUC_WITH_VIDEO), ")) +
          "headerless raw " + joined(raw_write_extensions()) + ", or - (stdout)",
      {path});
}

Frame<float> read_image(const std::string& path) {
  if (is_directory(path))
    throw InvalidArgument("is a folder: read_image needs one image file", {path});
  const std::string ext = lower_ext(path);
  ImageBuffer img;
  AnyConstView v;
  std::unique_ptr<SequenceReader> reader;
  if (ext == ".png") {
    decode_png(path, img, -1);
    v = img.view();
  } else if (ext == ".pgm" || ext == ".pnm") {
    decode_pgm(path, img, -1);
    v = img.view();
  } else if (ext == ".tif" || ext == ".tiff" || ext == ".npy") {
    reader = ext == ".npy" ? open_npy(path) : open_tiff(path);
    if (!reader->next(v)) throw DataError("holds no frame", {path});
  } else {
    throw InvalidArgument(
        "unsupported image format '" + ext + "' (expected .png, .pgm, .tif, .tiff or .npy)",
        {path});
  }
  Frame<float> out(v.width, v.height);
  convert_frame(v, PixelType::f32, !kLittleHost, out.data());
  return out;
}

}  // namespace irnuc
