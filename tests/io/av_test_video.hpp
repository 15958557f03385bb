// SPDX-License-Identifier: Apache-2.0
// Writes FFV1 Matroska test videos with libav directly, with any presentation timestamps (the
// irnuc writer always places frame i at i / rate) and small clusters, for the gap tests.
#pragma once

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
}

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace avtest {

/// The gray value of pixel (x, y) in frame k of write_ffv1_mkv's files.
inline std::uint8_t sample(int x, int y, int k) {
  return static_cast<std::uint8_t>(x * 3 + y * 5 + k * 7);
}

/// Writes pts.size() gray8 FFV1 frames of w x h to the Matroska file `path`: frame k (values
/// sample(x, y, k)) at timestamp pts[k] in units of 1 / tick (default: 1 / rate), each frame
/// stated as 1 / rate long; cluster_ms > 0 starts a new cluster every cluster_ms milliseconds
/// (ffmpeg's default is 5 s).
inline void write_ffv1_mkv(const std::string& path, int w, int h, int rate,
                           const std::vector<std::int64_t>& pts, int cluster_ms = 0, int tick = 0) {
  if (tick <= 0) tick = rate;
  auto check = [&](int r, const char* what) {
    if (r < 0) throw std::runtime_error(path + ": " + what + " failed (" + std::to_string(r) + ")");
  };
  AVFormatContext* oc = nullptr;
  check(avformat_alloc_output_context2(&oc, nullptr, "matroska", path.c_str()), "muxer");
  const AVCodec* codec = avcodec_find_encoder(AV_CODEC_ID_FFV1);
  AVCodecContext* enc = avcodec_alloc_context3(codec);
  AVStream* st = avformat_new_stream(oc, nullptr);
  AVFrame* frame = av_frame_alloc();
  AVPacket* pkt = av_packet_alloc();
  enc->width = w;
  enc->height = h;
  enc->pix_fmt = AV_PIX_FMT_GRAY8;
  enc->time_base = {1, tick};
  enc->framerate = {rate, 1};
  if (oc->oformat->flags & AVFMT_GLOBALHEADER) enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  check(avcodec_open2(enc, codec, nullptr), "encoder");
  check(avcodec_parameters_from_context(st->codecpar, enc), "parameters");
  st->time_base = enc->time_base;
  st->avg_frame_rate = enc->framerate;
  check(avio_open(&oc->pb, path.c_str(), AVIO_FLAG_WRITE), "open");
  AVDictionary* opts = nullptr;
  if (cluster_ms > 0) av_dict_set_int(&opts, "cluster_time_limit", cluster_ms, 0);
  const int hr = avformat_write_header(oc, &opts);
  av_dict_free(&opts);
  check(hr, "header");
  auto drain = [&] {
    for (;;) {
      const int r = avcodec_receive_packet(enc, pkt);
      if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return;
      check(r, "encode");
      pkt->duration = tick / rate;
      av_packet_rescale_ts(pkt, enc->time_base, st->time_base);
      pkt->stream_index = st->index;
      check(av_interleaved_write_frame(oc, pkt), "write");
    }
  };
  frame->format = AV_PIX_FMT_GRAY8;
  frame->width = w;
  frame->height = h;
  check(av_frame_get_buffer(frame, 0), "frame");
  for (std::size_t k = 0; k < pts.size(); ++k) {
    check(av_frame_make_writable(frame), "frame");
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        frame->data[0][y * frame->linesize[0] + x] = sample(x, y, static_cast<int>(k));
    frame->pts = pts[k];
    check(avcodec_send_frame(enc, frame), "encode");
    drain();
  }
  check(avcodec_send_frame(enc, nullptr), "flush");
  drain();
  check(av_write_trailer(oc), "trailer");
  avio_closep(&oc->pb);
  av_packet_free(&pkt);
  av_frame_free(&frame);
  avcodec_free_context(&enc);
  avformat_free_context(oc);
}

/// 0, 1, ..., n-1 with `skip` added from frame `at` on: a step of skip + 1 periods there.
inline std::vector<std::int64_t> timestamps(int n, int at = -1, int skip = 0) {
  std::vector<std::int64_t> t(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) t[static_cast<std::size_t>(k)] = k + (at >= 0 && k >= at ? skip : 0);
  return t;
}

}  // namespace avtest
