// SPDX-License-Identifier: Apache-2.0
// Video sequences through FFmpeg's libraries (the optional irnuc::video, IRNUC_WITH_VIDEO):
// reading any container FFmpeg demuxes, writing H.264/MPEG-4 .mp4/.mkv and lossless FFV1 .mkv.
#pragma once

#include <memory>
#include <span>
#include <string>

#include "irnuc/io.hpp"

namespace irnuc {

/// Makes open_sequence and create_sequence handle video extensions in this process (idempotent,
/// thread-safe). Also routes FFmpeg's log to irnuc's error messages instead of stderr (errors are
/// reported in the DataError/IoError thrown, nothing is printed). O(1).
void enable_video();

/// Opens a video for reading frame by frame through libavformat/libavcodec (first video stream),
/// each frame converted to gray by libswscale: u16 (GRAY16) when the source has more than 8 bits
/// per sample, else u8 (GRAY8); colour becomes its luma. info().frames is the container's count
/// (nb_frames) or -1 when it has none (Matroska...); format "video:NAME" (NAME: FFmpeg's
/// demuxer); frame_rate the stream's average rate and time_base its time base. Reads headers only;
/// memory about two frames plus the decoder's own. A frame above `max_pixels` (width × height) is
/// refused (DataError) before the decoder allocates for it. Throws IoError (cannot open), DataError
/// (not a video, no video stream, no decoder; and from next(): a decode error, a stream shorter
/// than its frame count or frames missing between two timestamps, naming path and frame).
std::unique_ptr<SequenceReader> open_video(const std::string& path,
                                           std::int64_t max_pixels = kDefaultMaxPixels);
/// As above with the reader's hints: max_pixels, and allow_gaps and warn for frames missing
/// between two timestamps (RawHints::allow_gaps: a DataError from next() naming the frame after
/// the gap, or one warning at the end). The raw fields are ignored.
std::unique_ptr<SequenceReader> open_video(const std::string& path, const RawHints& hints);

/// As open_video, from the bytes of a video file in memory (read through a custom AVIO; the
/// container is probed from the content). `data` must outlive the reader; `name` is used in
/// error messages. For fuzzing and embedding.
std::unique_ptr<SequenceReader> open_video_memory(std::span<const unsigned char> data,
                                                  const std::string& name,
                                                  std::int64_t max_pixels = kDefaultMaxPixels);

/// Creates a video writer at `path` (.mp4 or .mkv, by extension), written to a temporary and
/// renamed by commit(), at hints.frame_rate (30 frames/s when unknown) with frame i at i / rate,
/// in the stream time base hints.time_base (refined by the container, as in FFmpeg; unknown:
/// 1 / rate): pass a reader's info().frame_rate and time_base to keep its timing. hints.codec: ""
/// or "h264" (libx264 CRF 18 when available, else MPEG-4 part 2 at high quality), "mpeg4", or
/// "ffv1" (lossless, .mkv only: GRAY8 for u8 `type`, GRAY16 for u16/f32). The 8-bit codecs store
/// YUV 4:2:0 (4:4:4 for odd sizes with H.264; MPEG-4 needs even sizes) with the gray in luma;
/// hints.display (preset: auto for 8-bit codecs, none for FFV1) maps values to 0..255, or 0..65535
/// for 16-bit FFV1. Cost per frame O(W·H) plus the encoder's. Throws InvalidArgument (bad codec or
/// extension, ffv1 in .mp4, odd size for MPEG-4, codec not in this FFmpeg) or IoError.
std::unique_ptr<SequenceWriter> create_video(const std::string& path, int width, int height,
                                             PixelType type, const RawHints& hints = {});

}  // namespace irnuc
