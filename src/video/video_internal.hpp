// SPDX-License-Identifier: Apache-2.0
// Pieces shared by the FFmpeg reader and writer: error text from FFmpeg's codes and log.
#pragma once

extern "C" {
#include <libavutil/error.h>
}

#include <string>

namespace irnuc::video_detail {

/// "WHAT: FFmpeg's text for `err`" plus the last FFmpeg log error of this thread, if any
/// (which is then cleared).
std::string av_message(const std::string& what, int err);
/// The last error FFmpeg logged on this thread ("" if none), cleared by the call.
std::string take_av_log();
/// Clears the thread's logged error before an operation.
void clear_av_log();

}  // namespace irnuc::video_detail
