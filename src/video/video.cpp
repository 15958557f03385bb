// SPDX-License-Identifier: Apache-2.0
// Enabling irnuc::video in open_sequence/create_sequence, and FFmpeg's log kept per thread for
// error messages.
#include <cstdarg>
#include <mutex>

extern "C" {
#include <libavutil/log.h>
}

#include "io_internal.hpp"
#include "irnuc/video.hpp"
#include "video_internal.hpp"

namespace irnuc::video_detail {

namespace {

thread_local std::string t_last_error;

void log_cb(void* avcl, int level, const char* fmt, va_list vl) {
  if (level > AV_LOG_ERROR) return;
  char line[512];
  int prefix = 1;
  av_log_format_line2(avcl, level, fmt, vl, line, sizeof line, &prefix);
  std::string s = line;
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  if (!s.empty()) t_last_error = s;
}

}  // namespace

std::string take_av_log() {
  std::string s;
  s.swap(t_last_error);
  return s;
}

void clear_av_log() { t_last_error.clear(); }

std::string av_message(const std::string& what, int err) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = "";
  av_strerror(err, buf, sizeof buf);
  std::string m = what + ": " + buf;
  const std::string log = take_av_log();
  if (!log.empty()) m += " (" + log + ")";
  return m;
}

}  // namespace irnuc::video_detail

namespace irnuc {

namespace video_detail {
std::unique_ptr<SequenceReader> open_video_impl(const std::string& path, const RawHints& hints);
std::unique_ptr<SequenceReader> open_video_memory_impl(std::span<const unsigned char> data,
                                                       const std::string& name,
                                                       std::int64_t max_pixels);
std::unique_ptr<SequenceWriter> create_video_impl(const std::string& path, int w, int h,
                                                  PixelType t, const RawHints& hints);
}  // namespace video_detail

std::unique_ptr<SequenceReader> open_video(const std::string& path, std::int64_t max_pixels) {
  RawHints hints;
  hints.max_pixels = max_pixels;
  return video_detail::open_video_impl(path, hints);
}

std::unique_ptr<SequenceReader> open_video(const std::string& path, const RawHints& hints) {
  return video_detail::open_video_impl(path, hints);
}

std::unique_ptr<SequenceReader> open_video_memory(std::span<const unsigned char> data,
                                                  const std::string& name,
                                                  std::int64_t max_pixels) {
  return video_detail::open_video_memory_impl(data, name, max_pixels);
}

std::unique_ptr<SequenceWriter> create_video(const std::string& path, int width, int height,
                                             PixelType type, const RawHints& hints) {
  return video_detail::create_video_impl(path, width, height, type, hints);
}

void enable_video() {
  static std::once_flag once;
  static const io_detail::VideoBackend backend{
      static_cast<std::unique_ptr<SequenceReader> (*)(const std::string&, const RawHints&)>(
          &open_video),
      &create_video};
  std::call_once(once, [] {
    av_log_set_callback(video_detail::log_cb);
    io_detail::set_video_backend(&backend);
  });
}

}  // namespace irnuc
