// SPDX-License-Identifier: Apache-2.0
// Writing .mp4/.mkv through libavcodec/libavformat: 8-bit H.264 (or MPEG-4 part 2) with a
// display stretch, or lossless 8/16-bit gray FFV1, into a temporary renamed at commit.
extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
}

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>

#include "io_internal.hpp"
#include "irnuc/video.hpp"
#include "video_internal.hpp"

namespace irnuc::video_detail {

using io_detail::TempPath;
using io_detail::WriterBase;

namespace {

// The rate of a sequence whose input states none (raw, npy, images) and no --fps was given.
constexpr Rational kDefaultRate{30, 1};

struct Choice {
  const AVCodec* codec = nullptr;
  AVPixelFormat pix = AV_PIX_FMT_YUV420P;
  bool eight_bit = true;
};

Choice choose(const std::string& path, const std::string& ext, const std::string& name, int w,
              int h, PixelType t) {
  Choice c;
  if (name == "ffv1") {
    if (ext != ".mkv")
      throw InvalidArgument("FFV1 is written in Matroska: name the output .mkv", {path});
    c.codec = avcodec_find_encoder(AV_CODEC_ID_FFV1);
    c.pix = t == PixelType::u8 ? AV_PIX_FMT_GRAY8 : AV_PIX_FMT_GRAY16LE;
    c.eight_bit = t == PixelType::u8;
  } else if (name.empty() || name == "h264") {
    c.codec = avcodec_find_encoder_by_name("libx264");
    if (!c.codec) c.codec = avcodec_find_encoder(AV_CODEC_ID_H264);
    if (c.codec && (w % 2 || h % 2)) c.pix = AV_PIX_FMT_YUV444P;
    if (!c.codec && name == "h264")
      throw InvalidArgument("this FFmpeg has no H.264 encoder: use --codec mpeg4 or ffv1", {path});
    if (!c.codec) c.codec = avcodec_find_encoder(AV_CODEC_ID_MPEG4);
  } else if (name == "mpeg4") {
    c.codec = avcodec_find_encoder(AV_CODEC_ID_MPEG4);
  } else {
    throw InvalidArgument("unknown codec '" + name + "' (h264, mpeg4 or ffv1)", {path});
  }
  if (!c.codec) throw InvalidArgument("this FFmpeg has no '" + name + "' encoder", {path});
  if (c.codec->id == AV_CODEC_ID_MPEG4 && (w % 2 || h % 2))
    throw InvalidArgument("MPEG-4 part 2 needs an even width and height (this is " +
                              std::to_string(w) + "x" + std::to_string(h) +
                              "): use --codec ffv1 in .mkv",
                          {path});
  return c;
}

class VideoWriter final : public WriterBase {
 public:
  VideoWriter(const std::string& path, int w, int h, const Choice& c, const RawHints& hints)
      : WriterBase(path, w, h, c.eight_bit ? PixelType::u8 : PixelType::u16,
                   !io_detail::kLittleHost),
        choice_(c),
        rate_(hints.frame_rate.known() ? hints.frame_rate : kDefaultRate),
        time_base_(hints.time_base) {
    DisplayStretch d = hints.display;
    if (d.mode == DisplayStretch::Mode::preset)
      d.mode =
          c.codec->id == AV_CODEC_ID_FFV1 ? DisplayStretch::Mode::none : DisplayStretch::Mode::agc;
    set_display(d);
    int fd = -1;
    tmp_.emplace(TempPath::file(path, fd));
    ::close(fd);
    try {
      open(io_detail::lower_ext(path) == ".mkv" ? "matroska" : "mp4");
    } catch (...) {
      abandon();
      throw;
    }
  }
  ~VideoWriter() override {
    if (!committed_) abandon();
  }

 protected:
  void put_frame(const unsigned char* bytes, std::int64_t index) override {
    clear_av_log();
    int r = av_frame_make_writable(frm_);
    if (r < 0) throw IoError(av_message("cannot allocate a frame", r), {path_, index});
    const std::size_t row = static_cast<std::size_t>(width_) * pixel_size(type_);
    for (int y = 0; y < height_; ++y)
      std::memcpy(frm_->data[0] + static_cast<std::ptrdiff_t>(y) * frm_->linesize[0],
                  bytes + row * static_cast<std::size_t>(y), row);
    frm_->pts = index;
    r = avcodec_send_frame(enc_, frm_);
    if (r < 0) throw IoError(av_message("cannot encode", r), {path_, index});
    drain(index);
  }

  void finish(std::int64_t frames) override {
    if (frames == 0) throw InvalidArgument("no frame was written to a video", {path_});
    clear_av_log();
    int r = avcodec_send_frame(enc_, nullptr);
    if (r < 0) throw IoError(av_message("cannot finish encoding", r), {path_});
    drain(frames);
    r = av_write_trailer(oc_);
    if (r < 0) throw IoError(av_message("cannot finish the file", r), {path_});
    r = avio_closep(&oc_->pb);
    if (r < 0) throw IoError(av_message("write failed", r), {path_});
    release();
    tmp_->commit();
  }

  void abandon() noexcept override {
    if (oc_ && oc_->pb) avio_closep(&oc_->pb);
    release();
    if (tmp_) tmp_->discard();
  }

 private:
  void open(const char* muxer) {
    const std::string& tmp = tmp_->path();
    int r = avformat_alloc_output_context2(&oc_, nullptr, muxer, tmp.c_str());
    if (r < 0 || !oc_) throw IoError(av_message("cannot start the container", r), {path_});
    enc_ = avcodec_alloc_context3(choice_.codec);
    if (!enc_) throw std::bad_alloc();
    enc_->width = width_;
    enc_->height = height_;
    enc_->pix_fmt = choice_.pix;
    // Frame i is at i / rate: the encoder counts frames, the stream keeps the input's ticks.
    enc_->framerate = AVRational{rate_.num, rate_.den};
    enc_->time_base = av_inv_q(enc_->framerate);
    enc_->thread_count = 0;
    const bool ffv1 = choice_.codec->id == AV_CODEC_ID_FFV1;
    if (!ffv1) enc_->color_range = AVCOL_RANGE_JPEG;  // gray 0..255 in luma, full range
    if (choice_.codec->id == AV_CODEC_ID_MPEG4) {
      enc_->gop_size = std::max(1, static_cast<int>(std::lround(rate_.value())));
      enc_->qmin = enc_->qmax = 2;  // near transparent
    }
    if (oc_->oformat->flags & AVFMT_GLOBALHEADER) enc_->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    AVDictionary* opts = nullptr;
    if (std::strcmp(choice_.codec->name, "libx264") == 0) {
      av_dict_set(&opts, "crf", "18", 0);
      av_dict_set(&opts, "preset", "medium", 0);
    }
    if (ffv1) {
      av_dict_set(&opts, "level", "3", 0);
      av_dict_set(&opts, "slicecrc", "1", 0);
    }
    r = avcodec_open2(enc_, choice_.codec, &opts);
    av_dict_free(&opts);
    if (r < 0) throw InvalidArgument(av_message("cannot open the encoder", r), {path_});
    st_ = avformat_new_stream(oc_, nullptr);
    if (!st_) throw std::bad_alloc();
    st_->time_base =
        time_base_.known() ? AVRational{time_base_.num, time_base_.den} : enc_->time_base;
    st_->avg_frame_rate = enc_->framerate;
    r = avcodec_parameters_from_context(st_->codecpar, enc_);
    if (r < 0) throw IoError(av_message("cannot set the stream parameters", r), {path_});
    r = avio_open(&oc_->pb, tmp.c_str(), AVIO_FLAG_WRITE);
    if (r < 0) throw IoError(av_message("cannot open '" + tmp + "'", r), {path_});
    r = avformat_write_header(oc_, nullptr);
    if (r < 0) throw IoError(av_message("cannot write the header", r), {path_});
    frm_ = av_frame_alloc();
    pkt_ = av_packet_alloc();
    if (!frm_ || !pkt_) throw std::bad_alloc();
    frm_->format = choice_.pix;
    frm_->width = width_;
    frm_->height = height_;
    frm_->color_range = enc_->color_range;
    r = av_frame_get_buffer(frm_, 0);
    if (r < 0) throw IoError(av_message("cannot allocate a frame", r), {path_});
    // Chroma planes stay neutral: the picture is gray.
    if (!ffv1) {
      const int ch = choice_.pix == AV_PIX_FMT_YUV444P ? height_ : (height_ + 1) / 2;
      for (int p = 1; p < 3; ++p)
        std::memset(frm_->data[p], 128, static_cast<std::size_t>(frm_->linesize[p]) * ch);
    }
  }

  void drain(std::int64_t index) {
    for (;;) {
      int r = avcodec_receive_packet(enc_, pkt_);
      if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return;
      if (r < 0) throw IoError(av_message("cannot encode", r), {path_, index});
      av_packet_rescale_ts(pkt_, enc_->time_base, st_->time_base);
      pkt_->stream_index = st_->index;
      r = av_interleaved_write_frame(oc_, pkt_);
      if (r < 0) throw IoError(av_message("write failed", r), {path_, index});
    }
  }

  void release() noexcept {
    av_frame_free(&frm_);
    av_packet_free(&pkt_);
    avcodec_free_context(&enc_);
    if (oc_) {
      if (oc_->pb) avio_closep(&oc_->pb);
      avformat_free_context(oc_);
      oc_ = nullptr;
    }
  }

  Choice choice_;
  Rational rate_;
  Rational time_base_;
  std::optional<TempPath> tmp_;
  AVFormatContext* oc_ = nullptr;
  AVCodecContext* enc_ = nullptr;
  AVStream* st_ = nullptr;
  AVFrame* frm_ = nullptr;
  AVPacket* pkt_ = nullptr;
};

}  // namespace

std::unique_ptr<SequenceWriter> create_video_impl(const std::string& path, int w, int h,
                                                  PixelType t, const RawHints& hints) {
  const std::string ext = io_detail::lower_ext(path);
  if (ext != ".mp4" && ext != ".mkv")
    throw InvalidArgument("irnuc writes video as .mp4 or .mkv, not '" + ext + "'", {path});
  if (!io_detail::shape_ok(w, h))
    throw InvalidArgument("invalid frame shape " + std::to_string(w) + "x" + std::to_string(h),
                          {path});
  const Choice c = choose(path, ext, hints.codec, w, h, t);
  return std::make_unique<VideoWriter>(path, w, h, c, hints);
}

}  // namespace irnuc::video_detail
