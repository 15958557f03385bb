// SPDX-License-Identifier: Apache-2.0
// The format catalogue: every file format's extensions, reader, writer and still-image reader.
#include <algorithm>

#include "io_internal.hpp"

namespace irnuc {

using namespace io_detail;

namespace {

// The first frame of a sequence file as float (npy, TIFF).
Frame<float> first_frame(std::unique_ptr<SequenceReader> reader, const std::string& path) {
  AnyConstView v;
  if (!reader->next(v)) throw DataError("holds no frame", {path});
  Frame<float> out(v.width, v.height);
  convert_frame(v, PixelType::f32, !kLittleHost, out.data());
  return out;
}

template <void (*Decode)(const std::string&, ImageBuffer&, std::int64_t)>
Frame<float> decoded(const std::string& path) {
  ImageBuffer img;
  Decode(path, img, -1);
  Frame<float> out(img.width, img.height);
  convert_frame(img.view(), PixelType::f32, !kLittleHost, out.data());
  return out;
}

void decode_png_default(const std::string& path, ImageBuffer& img, std::int64_t frame) {
  decode_png(path, img, frame);
}

std::unique_ptr<SequenceReader> open_video(const std::string& path, const RawHints& hints) {
  const VideoBackend* v = video_backend();
  if (!v) throw_no_video(path);
  return v->open(path, hints);
}

std::unique_ptr<SequenceWriter> create_video(const std::string& path, int w, int h, PixelType t,
                                             const RawHints& hints) {
  const VideoBackend* v = video_backend();
  if (!v) throw_no_video(path);
  return v->create(path, w, h, t, hints);
}

std::vector<Format> make_catalogue() {
  std::vector<Format> f;
  f.push_back({{"npy", ".npy", {".npy"}, {".npy"}, true, false},
               [](const std::string& p, const RawHints&) { return open_npy(p); },
               [](const std::string& p, int w, int h, PixelType t, const RawHints& hints) {
                 check_no_display(hints, p, "npy");
                 return create_npy(p, w, h, t, hints.big_endian);
               },
               [](const std::string& p) { return first_frame(open_npy(p), p); }});
  f.push_back(
      {{"tiff", ".tif/.tiff", {".tif", ".tiff"}, {".tif", ".tiff"}, true, false},
       [](const std::string& p, const RawHints& hints) { return open_tiff(p, hints.max_pixels); },
       [](const std::string& p, int w, int h, PixelType t, const RawHints& hints) {
         return create_tiff(p, w, h, t, hints.big_endian, hints.display);
       },
       [](const std::string& p) { return first_frame(open_tiff(p), p); }});
  f.push_back({{"png", ".png", {".png"}, {".png"}, false, true},
               [](const std::string& p, const RawHints& hints) {
                 return open_single_image(p, hints.max_pixels);
               },
               [](const std::string& p, int w, int h, PixelType t, const RawHints& hints) {
                 return create_single_image(p, w, h, t, false, hints.display);
               },
               &decoded<decode_png_default>});
  f.push_back({{"pgm", ".pgm", {".pgm", ".pnm"}, {".pgm"}, false, true},
               [](const std::string& p, const RawHints& hints) {
                 return open_single_image(p, hints.max_pixels);
               },
               [](const std::string& p, int w, int h, PixelType t, const RawHints& hints) {
                 return create_single_image(p, w, h, t, true, hints.display);
               },
               &decoded<decode_pgm>});
  f.push_back({{"video",
                "video",
                {".avi", ".mp4", ".mkv", ".mov", ".webm", ".mpg", ".mpeg", ".m4v", ".ts", ".m2ts",
                 ".wmv", ".flv", ".ogv", ".3gp", ".mxf", ".nut", ".y4m"},
                {".mp4", ".mkv"},
                false,
                false},
               &open_video,
               &create_video,
               nullptr});
  // Raw input has no extension of its own (any file read with --width/--height).
  f.push_back(
      {{"raw", "headerless raw", {}, {".raw", ".bin", ".dat", ".u8", ".u16", ".f32"}, true, false},
       nullptr,
       [](const std::string& p, int w, int h, PixelType t, const RawHints& hints) {
         check_no_display(hints, p, "raw");
         return create_raw_file(p, w, h, t, hints);
       },
       nullptr});
  return f;
}

const Format& named(const char* name) {
  for (const auto& f : formats())
    if (f.about.name == name) return f;
  throw std::logic_error(std::string("irnuc::io: no format ") + name);
}

std::string joined(const std::vector<std::string>& list) {
  std::string s;
  for (const auto& e : list) s += (s.empty() ? "" : " ") + e;
  return s;
}

}  // namespace

namespace io_detail {

const std::vector<Format>& formats() {
  static const std::vector<Format> f = make_catalogue();
  return f;
}

const Format* format_for(const std::string& ext, bool writing) {
  if (ext.empty()) return nullptr;
  for (const auto& f : formats()) {
    const auto& list = writing ? f.about.write_ext : f.about.read_ext;
    if (std::find(list.begin(), list.end(), ext) != list.end()) return &f;
  }
  return nullptr;
}

}  // namespace io_detail

const std::vector<FileFormat>& file_formats() {
  static const std::vector<FileFormat> f = [] {
    std::vector<FileFormat> v;
    for (const auto& e : formats()) v.push_back(e.about);
    return v;
  }();
  return f;
}

const FileFormat* file_format(const std::string& path, bool writing) {
  const Format* f = format_for(lower_ext(path), writing);
  return f ? &f->about : nullptr;
}

std::string file_extension(const std::string& path) { return lower_ext(path); }

const std::vector<std::string>& video_read_extensions() { return named("video").about.read_ext; }
const std::vector<std::string>& video_write_extensions() { return named("video").about.write_ext; }
const std::vector<std::string>& raw_write_extensions() { return named("raw").about.write_ext; }

std::string formats_text(bool writing) {
  std::string s;
  for (const auto& f : formats()) {
    const auto& a = f.about;
    const auto& ext = writing ? a.write_ext : a.read_ext;
    std::string item;
    if (a.name == "video")
      item = writing && !video_enabled()
                 ? "video " + joined(ext) + " (when built with IRNUC_WITH_VIDEO)"
                 : "video " + joined(ext);
    else if (a.name == "raw")
      item = writing ? "headerless raw " + joined(ext) : "headerless raw (given its frame size)";
    else if (!ext.empty()) {
      item = a.label + (a.single_frame && writing ? " (one frame)" : "");
      // Extensions read as this format that its label does not show (.pnm as PGM).
      std::vector<std::string> more;
      for (const auto& e : ext)
        if (a.label.find(e) == std::string::npos) more.push_back(e);
      if (!more.empty()) item += " (also " + joined(more) + ")";
    } else
      continue;
    s += item + ", ";
    if (a.name == "pgm")
      s += writing ? "a folder ending in '/' (PNG frames; 'NAME.pgm/': PGM), "
                   : "a folder of PNG or PGM frames, ";
  }
  return s + (writing ? "or - (stdout)" : "or - (stdin)");
}

}  // namespace irnuc
