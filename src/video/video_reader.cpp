// SPDX-License-Identifier: Apache-2.0
// Reading video through libavformat/libavcodec, frame by frame, converted to gray by libswscale.
extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/avstring.h>
#include <libavutil/imgutils.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <span>
#include <utility>
#include <vector>

#include "io_internal.hpp"
#include "irnuc/video.hpp"
#include "video_internal.hpp"

namespace irnuc::video_detail {

using io_detail::make_view;

namespace {

// The demuxers of the extensions formats() lists for video (libavformat's names; one name of a
// family is enough).
constexpr const char* kDemuxers =
    "avi,mov,matroska,mpeg,mpegvideo,mpegts,asf,flv,ogg,mxf,nut,yuv4mpegpipe";
// Decoders of camera, archive and lossless video (libavcodec's names). Audio is never decoded.
constexpr const char* kDecoders =
    "rawvideo,bitpacked,v210,v210x,v308,v408,v410,yuv4,y41p,012v,r210,r10k,ffv1,ffvhuff,"
    "huffyuv,utvideo,magicyuv,png,tiff,mjpeg,mjpegb,jpegls,jpeg2000,libopenjpeg,mpeg1video,"
    "mpeg2video,mpegvideo,mpeg4,msmpeg4v1,msmpeg4v2,msmpeg4,h263,h263i,h263p,flv,h264,hevc,vp8,"
    "vp9,libvpx,libvpx-vp9,av1,libdav1d,libaom-av1,theora,wmv1,wmv2,wmv3,vc1,prores,dnxhd,cfhd,"
    "qtrle,msrle,msvideo1,cinepak,zlib,zmbv";

class VideoReader final : public SequenceReader {
 public:
  VideoReader(const std::string& path, const RawHints& hints,
              std::span<const unsigned char> memory = {}, bool from_memory = false)
      : path_(path),
        max_pixels_(hints.max_pixels),
        allow_gaps_(hints.allow_gaps),
        warn_(hints.warn),
        mem_(memory),
        from_memory_(from_memory) {
    try {
      open();
    } catch (...) {
      release();
      throw;
    }
  }
  ~VideoReader() override {
    report_gaps();
    release();
  }
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;

  const SequenceInfo& info() const override { return info_; }

  bool next(AnyConstView& frame) override {
    if (done_) return false;
    clear_av_log();
    if (!cut_) return decode(frame);
    try {
      return decode(frame);
    } catch (const DataError& e) {
      // The file's size shows it was cut: the frame at the cut is partial, not damaged.
      done_ = true;
      truncated("the frame at the cut cannot be decoded (" + e.message() + ")");
      report_gaps();
      return false;
    }
  }

 private:
  bool decode(AnyConstView& frame) {
    for (;;) {
      int r = avcodec_receive_frame(dec_, frm_);
      if (r == 0) {
        if (frm_->decode_error_flags || (frm_->flags & AV_FRAME_FLAG_CORRUPT))
          throw DataError("corrupt video frame (decode error)" + log_suffix(), {path_, index_});
        check_gap(frm_->best_effort_timestamp, frame_duration());
        convert();
        if (frm_->best_effort_timestamp != AV_NOPTS_VALUE)
          last_pts_ = std::max(last_pts_, frm_->best_effort_timestamp);
        av_frame_unref(frm_);
        frame = make_view(info_.type, buf_.data(), info_.width, info_.height);
        ++index_;
        return true;
      }
      if (r == AVERROR_EOF) {
        done_ = true;
        if (info_.frames >= 0 && index_ < info_.frames)
          truncated("the stream ended after " + std::to_string(index_) + " of " +
                    std::to_string(info_.frames) + " frames");
        else
          check_duration();
        check_size();
        report_gaps();
        return false;
      }
      if (r != AVERROR(EAGAIN)) throw DataError(av_message("cannot decode", r), {path_, index_});
      feed();
    }
  }

  static std::string log_suffix() {
    const std::string l = take_av_log();
    return l.empty() ? "" : ": " + l;
  }

  // Without a frame count (Matroska), a cut file is noticed by its frames ending well before the
  // duration the container's header states (written at the end of a complete file).
  void check_duration() {
    const AVStream* st = fmt_->streams[stream_];
    const AVRational fr = st->avg_frame_rate;
    if (info_.frames >= 0 || fr.num <= 0 || fr.den <= 0 || last_pts_ == AV_NOPTS_VALUE) return;
    double stated = -1;
    if (st->duration > 0)
      stated = static_cast<double>(st->duration) * av_q2d(st->time_base);
    else if (fmt_->nb_streams == 1 && fmt_->duration > 0)
      stated = static_cast<double>(fmt_->duration) / AV_TIME_BASE;
    if (stated <= 0) return;
    const double start = st->start_time != AV_NOPTS_VALUE
                             ? static_cast<double>(st->start_time) * av_q2d(st->time_base)
                             : 0.0;
    const double frame_s = 1.0 / av_q2d(fr);
    const double got = static_cast<double>(last_pts_) * av_q2d(st->time_base) - start + frame_s;
    if (got < stated - 0.5 * frame_s)
      truncated("its frames end at " + std::to_string(got) + " s, the container states " +
                std::to_string(stated) + " s");
  }

  // Containers that state neither a frame count nor a duration: a file cut inside a frame shows
  // in its size. y4m: bytes after the last whole frame (the demuxer drops a partial one
  // quietly); MPEG-TS: a size that is no whole number of transport packets.
  void check_size() const {
    const std::int64_t size = file_size();
    if (size <= 0) return;
    const std::string name = fmt_->iformat->name;
    if (name == "yuv4mpegpipe" && last_end_ >= 0 && size > last_end_)
      truncated("a partial frame at the end (" + std::to_string(size - last_end_) +
                " bytes after the last whole frame)");
    if (cut_)
      truncated("its size, " + std::to_string(size) +
                " bytes, is no whole number of transport packets (the file was cut)");
  }
  std::int64_t file_size() const {
    if (!fmt_->pb || !(fmt_->pb->seekable & AVIO_SEEKABLE_NORMAL)) return -1;
    return avio_size(fmt_->pb);
  }
  // MPEG-TS of a size no whole number of 188-, 192- or 204-byte packets: cut.
  bool ts_cut() const {
    const std::int64_t size = file_size();
    return std::string(fmt_->iformat->name) == "mpegts" && size > 0 && size % 188 != 0 &&
           size % 192 != 0 && size % 204 != 0;
  }

  // A truncated file: an error naming the frame where the frames stop, or with allow_gaps one
  // warning and the frames there are.
  void truncated(const std::string& what) const {
    if (!allow_gaps_)
      throw DataError("truncated video: " + what +
                          " (frames are missing at the end; "
                          "--allow-gaps reads on)",
                      {path_, index_});
    if (warn_)
      warn_(path_ + ": truncated video: " + what + " after frame " + std::to_string(index_) +
            ": read on as --allow-gaps asks");
  }

  // Samples an edit list leaves out (MP4 trimmed with ffmpeg -ss ... -c copy: the frames from
  // the key frame before the cut are stored, marked discard, and never output).
  static std::int64_t edit_list_discards(const AVStream* st) {
    const int n = avformat_index_get_entries_count(st);
    std::int64_t d = 0;
    for (int i = 0; i < n; ++i) {
      const AVIndexEntry* e = avformat_index_get_entry(const_cast<AVStream*>(st), i);
      if (e && (e->flags & AVINDEX_DISCARD_FRAME)) ++d;
    }
    return d < st->nb_frames ? d : 0;
  }

  std::int64_t frame_duration() const {
#if LIBAVUTIL_VERSION_INT >= AV_VERSION_INT(57, 30, 100)
    return frm_->duration;
#else
    return frm_->pkt_duration;
#endif
  }

  // The decoder returns frames in presentation order (B-frames reordered), so consecutive
  // timestamps step by one frame's duration; a clearly longer step (1.5 durations: a coarse
  // time base rounds them) means frames between the two are missing, which is what a demuxer
  // resyncing past a damaged Matroska cluster does without a word. The duration is the
  // container's for that frame when it states one (variable-rate MP4/MOV: a long frame is not a
  // gap), else one period of the average rate. Steps backwards and unknown timestamps prove
  // nothing here.
  void check_gap(std::int64_t ts, std::int64_t duration) {
    const std::int64_t prev = prev_ts_, prev_duration = prev_duration_;
    prev_ts_ = ts;
    prev_duration_ = duration;
    if (ts == AV_NOPTS_VALUE || prev == AV_NOPTS_VALUE || ts <= prev) return;
    const double tb = av_q2d(fmt_->streams[stream_]->time_base);
    if (!(tb > 0) || (prev_duration <= 0 && !info_.frame_rate.known())) return;
    const double expected = prev_duration > 0 ? static_cast<double>(prev_duration) * tb
                                              : 1.0 / info_.frame_rate.value();
    const double step = (static_cast<double>(ts) - static_cast<double>(prev)) * tb;
    if (!(step > 1.5 * expected)) return;
    const double missing = step - expected;
    if (!allow_gaps_)
      throw DataError("frames are missing before this one: its timestamp " +
                          seconds(static_cast<double>(ts) * tb) + " is " + seconds(step) +
                          " after the previous frame's, which lasts " + seconds(expected) + " (" +
                          seconds(missing) + ", about " +
                          std::to_string(std::llround(missing / expected)) +
                          " frames, missing: a damaged file the demuxer read past; "
                          "--allow-gaps reads on)",
                      {path_, index_});
    if (gaps_ == 0) first_gap_ = index_;
    ++gaps_;
    gap_seconds_ += missing;
  }

  static std::string seconds(double s) {
    char b[48];
    std::snprintf(b, sizeof b, "%.3f s", s);
    return b;
  }

  // The gaps allow_gaps read past, said once (at the end, or when reading stops early).
  void report_gaps() noexcept {
    if (gaps_ == 0 || reported_ || !warn_) return;
    reported_ = true;
    try {
      warn_(path_ + ": " + std::to_string(gaps_) + (gaps_ == 1 ? " gap" : " gaps") +
            " in the frame timestamps, " + seconds(gap_seconds_) +
            " missing in all (the first before frame " + std::to_string(first_gap_) +
            "): read on as --allow-gaps asks");
    } catch (...) {  // a warning must not turn into a failure (or escape a destructor)
    }
  }

  // libavformat reads a memory buffer through these (custom AVIO).
  static int mem_read(void* opaque, uint8_t* dst, int n) {
    auto* self = static_cast<VideoReader*>(opaque);
    const std::size_t left = self->mem_.size() - self->mem_pos_;
    const std::size_t k = std::min(left, static_cast<std::size_t>(std::max(n, 0)));
    if (k == 0) return AVERROR_EOF;
    std::memcpy(dst, self->mem_.data() + self->mem_pos_, k);
    self->mem_pos_ += k;
    return static_cast<int>(k);
  }
  static int64_t mem_seek(void* opaque, int64_t off, int whence) {
    auto* self = static_cast<VideoReader*>(opaque);
    const auto size = static_cast<int64_t>(self->mem_.size());
    if (whence & AVSEEK_SIZE) return size;
    int64_t base = 0;
    switch (whence & ~AVSEEK_FORCE) {
      case SEEK_SET: base = 0; break;
      case SEEK_CUR: base = static_cast<int64_t>(self->mem_pos_); break;
      case SEEK_END: base = size; break;
      default: return AVERROR(EINVAL);
    }
    if (off > size || off < -size) return AVERROR(EINVAL);
    const int64_t to = base + off;
    if (to < 0 || to > size) return AVERROR(EINVAL);
    self->mem_pos_ = static_cast<std::size_t>(to);
    return to;
  }

  // The decoders that avformat_find_stream_info opens for its probe obey the same ceiling and
  // thread count as ours: without it a header declaring 16384x16384 made the probe allocate
  // gigabytes before the ceiling was checked. Returns each stream's size as its container
  // claimed it before the probe: a probe decoder refused for its size leaves the stream 0x0.
  std::vector<std::pair<int, int>> find_stream_info() {
    std::vector<AVDictionary*> per_stream(fmt_->nb_streams, nullptr);
    std::vector<std::pair<int, int>> declared;
    for (unsigned i = 0; i < fmt_->nb_streams; ++i)
      declared.emplace_back(fmt_->streams[i]->codecpar->width, fmt_->streams[i]->codecpar->height);
    for (AVDictionary*& d : per_stream) {
      av_dict_set_int(&d, "max_pixels", max_pixels_, 0);
      av_dict_set(&d, "threads", "1", 0);
    }
    const int r = avformat_find_stream_info(fmt_, per_stream.empty() ? nullptr : per_stream.data());
    for (AVDictionary*& d : per_stream) av_dict_free(&d);
    if (r < 0) throw DataError(av_message("cannot read the stream information", r), {path_});
    return declared;
  }

  void open() {
    clear_av_log();
    if (from_memory_) {
      constexpr int kChunk = 1 << 16;
      auto* chunk = static_cast<unsigned char*>(av_malloc(kChunk));
      if (!chunk) throw std::bad_alloc();
      avio_ = avio_alloc_context(chunk, kChunk, 0, this, &mem_read, nullptr, &mem_seek);
      if (!avio_) {
        av_free(chunk);
        throw std::bad_alloc();
      }
      fmt_ = avformat_alloc_context();
      if (!fmt_) throw std::bad_alloc();
      fmt_->pb = avio_;
      fmt_->flags |= AVFMT_FLAG_CUSTOM_IO;
    }
    // A file is untrusted: only the containers of the extensions we claim, no protocol but a
    // local file (an HLS playlist or concat list named .avi would open other files), and the
    // decoders a camera's video plausibly holds.
    AVDictionary* opts = nullptr;
    av_dict_set(&opts, "format_whitelist", kDemuxers, 0);
    av_dict_set(&opts, "protocol_whitelist", "file", 0);
    av_dict_set(&opts, "codec_whitelist", kDecoders, 0);
    // On failure avformat_open_input frees fmt_ (not a custom avio_, released below).
    int r = avformat_open_input(&fmt_, path_.c_str(), nullptr, &opts);
    av_dict_free(&opts);
    if (r < 0) {
      if (r == AVERROR(ENOENT) || r == AVERROR(EACCES) || r == AVERROR(EISDIR))
        throw IoError(av_message("cannot open", r), {path_});
      throw DataError(av_message("not a readable video", r), {path_});
    }
    const std::vector<std::pair<int, int>> declared = find_stream_info();
    r = av_find_best_stream(fmt_, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
    if (r < 0) throw DataError("holds no video stream", {path_});
    stream_ = r;
    const AVStream* st = fmt_->streams[stream_];
    const AVCodecParameters* par = st->codecpar;
    const AVCodec* codec = avcodec_find_decoder(par->codec_id);
    if (!codec)
      throw DataError(std::string("no decoder for its codec '") + avcodec_get_name(par->codec_id) +
                          "' in this FFmpeg",
                      {path_});
    if (!av_match_list(codec->name, kDecoders, ','))
      throw DataError(std::string("its codec '") + codec->name +
                          "' is not among the video decoders irnuc reads (camera, archive and "
                          "lossless codecs)",
                      {path_});
    dec_ = avcodec_alloc_context3(codec);
    if (!dec_) throw std::bad_alloc();
    r = avcodec_parameters_to_context(dec_, par);
    if (r < 0) throw DataError(av_message("bad codec parameters", r), {path_});
    // One decoding thread: FFmpeg 5.1 aborts in frame-threaded decoding after an AV_EF_EXPLODE
    // error, and one thread decodes 640x480 MPEG-4 at about 800 frames/s.
    dec_->thread_count = 1;
    // The container's size is only a claim: bound it, and the decoder's buffers with it.
    if (static_cast<std::size_t>(stream_) < declared.size())
      io_detail::check_ceiling(declared[static_cast<std::size_t>(stream_)].first,
                               declared[static_cast<std::size_t>(stream_)].second, max_pixels_,
                               "video frame", path_, -1);
    io_detail::check_ceiling(par->width, par->height, max_pixels_, "video frame", path_, -1);
    dec_->max_pixels = max_pixels_;
    dec_->err_recognition = AV_EF_CRCCHECK | AV_EF_BITSTREAM | AV_EF_EXPLODE;
    r = avcodec_open2(dec_, codec, nullptr);
    if (r < 0) throw DataError(av_message("cannot open the decoder", r), {path_});
    if (!io_detail::shape_ok(par->width, par->height))
      throw DataError("unsupported video size " + std::to_string(par->width) + "x" +
                          std::to_string(par->height),
                      {path_});
    const AVPixFmtDescriptor* d = av_pix_fmt_desc_get(static_cast<AVPixelFormat>(par->format));
    const bool deep = d && d->comp[0].depth > 8;
    info_.width = par->width;
    info_.height = par->height;
    info_.type = deep ? PixelType::u16 : PixelType::u8;
    info_.frames = st->nb_frames > 0 ? st->nb_frames - edit_list_discards(st) : -1;
    info_.format = std::string("video:") + fmt_->iformat->name;
    // The rate and time base a writer keeps (avg_frame_rate: what ffprobe reports as the
    // stream's rate; r_frame_rate as a fallback for containers that state only that).
    AVRational rate = st->avg_frame_rate;
    if (rate.num <= 0 || rate.den <= 0) rate = st->r_frame_rate;
    if (rate.num > 0 && rate.den > 0) info_.frame_rate = {rate.num, rate.den};
    if (st->time_base.num > 0 && st->time_base.den > 0)
      info_.time_base = {st->time_base.num, st->time_base.den};
    gray_ = deep ? AV_PIX_FMT_GRAY16 : AV_PIX_FMT_GRAY8;
    cut_ = ts_cut();
    pkt_ = av_packet_alloc();
    frm_ = av_frame_alloc();
    if (!pkt_ || !frm_) throw std::bad_alloc();
  }

  // Sends the next packet of our stream to the decoder (or the flush at the end).
  void feed() {
    if (flushed_) {
      // Nothing more to send yet the decoder wants input: treat as the end.
      throw DataError("the decoder stalled at the end of the stream", {path_, index_});
    }
    for (;;) {
      int r = av_read_frame(fmt_, pkt_);
      if (r == AVERROR_EOF) {
        flushed_ = true;
        r = avcodec_send_packet(dec_, nullptr);
        if (r < 0 && r != AVERROR_EOF)
          throw DataError(av_message("cannot flush", r), {path_, index_});
        return;
      }
      if (r < 0) throw DataError(av_message("cannot read the video", r), {path_, index_});
      if (pkt_->stream_index != stream_) {
        av_packet_unref(pkt_);
        continue;
      }
      if (pkt_->pos >= 0) last_end_ = pkt_->pos + pkt_->size;
      if (pkt_->flags & AV_PKT_FLAG_CORRUPT) {
        av_packet_unref(pkt_);
        throw DataError("corrupt video packet" + log_suffix(), {path_, index_});
      }
      r = avcodec_send_packet(dec_, pkt_);
      av_packet_unref(pkt_);
      if (r < 0 && r != AVERROR(EAGAIN))
        throw DataError(av_message("cannot decode", r), {path_, index_});
      return;
    }
  }

  void convert() {
    if (frm_->width != info_.width || frm_->height != info_.height)
      throw DataError("the video changes size to " + std::to_string(frm_->width) + "x" +
                          std::to_string(frm_->height) + " (it starts " +
                          std::to_string(info_.width) + "x" + std::to_string(info_.height) + ")",
                      {path_, index_});
    // Allocated on the first decoded frame: a header declaring a huge size costs nothing until
    // the file holds such a frame.
    if (buf_.empty())
      buf_.resize(static_cast<std::size_t>(info_.width) * info_.height * pixel_size(info_.type));
    const auto fmt = static_cast<AVPixelFormat>(frm_->format);
    if (luma_is_gray(fmt)) {
      // Planar YUV or gray in native order: the luma plane is the gray image, values as stored
      // (no range or depth rescaling, as the other formats keep stored sample values).
      const std::size_t row = static_cast<std::size_t>(info_.width) * pixel_size(info_.type);
      for (int y = 0; y < info_.height; ++y)
        std::memcpy(buf_.data() + row * static_cast<std::size_t>(y),
                    frm_->data[0] + static_cast<std::ptrdiff_t>(y) * frm_->linesize[0], row);
      return;
    }
    sws_ = sws_getCachedContext(sws_, frm_->width, frm_->height,
                                static_cast<AVPixelFormat>(frm_->format), info_.width, info_.height,
                                gray_, SWS_POINT | SWS_ACCURATE_RND | SWS_BITEXACT, nullptr,
                                nullptr, nullptr);
    if (!sws_)
      throw DataError(std::string("cannot convert pixel format '") +
                          av_get_pix_fmt_name(static_cast<AVPixelFormat>(frm_->format)) +
                          "' to gray",
                      {path_, index_});
    // swscale stores whole SIMD vectors: given rows packed tight it writes past the end of a
    // narrow image (a 4-pixel-wide pal8 AVI overran buf_ and broke the heap). It gets its own
    // image, 64-byte aligned rows with padding, and the rows are copied out.
    if (!sws_img_[0]) {
      if (av_image_alloc(sws_img_, sws_stride_, info_.width, info_.height + 1, gray_, 64) < 0)
        throw std::bad_alloc();
    }
    sws_scale(sws_, frm_->data, frm_->linesize, 0, frm_->height, sws_img_, sws_stride_);
    const int row = info_.width * static_cast<int>(pixel_size(info_.type));
    av_image_copy_plane(buf_.data(), row, sws_img_[0], sws_stride_[0], row, info_.height);
  }

  // True when plane 0 holds the luma (or gray) samples alone, one native sample per pixel, of
  // the depth the output type takes.
  bool luma_is_gray(AVPixelFormat f) const {
    const AVPixFmtDescriptor* d = av_pix_fmt_desc_get(f);
    if (!d) return false;
    constexpr auto kBad = AV_PIX_FMT_FLAG_RGB | AV_PIX_FMT_FLAG_PAL | AV_PIX_FMT_FLAG_BE |
                          AV_PIX_FMT_FLAG_BITSTREAM | AV_PIX_FMT_FLAG_HWACCEL |
                          AV_PIX_FMT_FLAG_FLOAT | AV_PIX_FMT_FLAG_BAYER;
    if (d->flags & kBad) return false;
    const AVComponentDescriptor& c = d->comp[0];
    const int bytes = info_.type == PixelType::u16 ? 2 : 1;
    const bool planar = d->nb_components == 1 || (d->flags & AV_PIX_FMT_FLAG_PLANAR);
    return planar && c.plane == 0 && c.offset == 0 && c.shift == 0 && c.step == bytes &&
           (bytes == 1 ? c.depth == 8 : c.depth > 8);
  }

  void release() noexcept {
    sws_freeContext(sws_);
    sws_ = nullptr;
    av_freep(&sws_img_[0]);
    av_frame_free(&frm_);
    av_packet_free(&pkt_);
    avcodec_free_context(&dec_);
    avformat_close_input(&fmt_);
    if (avio_) {
      av_freep(&avio_->buffer);
      avio_context_free(&avio_);
    }
  }

  std::string path_;
  SequenceInfo info_;
  AVFormatContext* fmt_ = nullptr;
  AVCodecContext* dec_ = nullptr;
  SwsContext* sws_ = nullptr;
  uint8_t* sws_img_[4] = {};  // swscale's output image (av_image_alloc; plane 0 only)
  int sws_stride_[4] = {};
  AVPacket* pkt_ = nullptr;
  AVFrame* frm_ = nullptr;
  AVPixelFormat gray_ = AV_PIX_FMT_GRAY8;
  int stream_ = -1;
  bool flushed_ = false, done_ = false;
  bool cut_ = false;  // the file's size shows it was cut (MPEG-TS)
  std::int64_t last_pts_ = AV_NOPTS_VALUE;
  std::int64_t last_end_ = -1;  // file offset after the last packet of our stream
  std::int64_t max_pixels_;
  bool allow_gaps_ = false;
  std::function<void(const std::string&)> warn_;
  std::int64_t prev_ts_ = AV_NOPTS_VALUE, prev_duration_ = 0;
  std::int64_t gaps_ = 0, first_gap_ = -1;
  double gap_seconds_ = 0;
  bool reported_ = false;
  std::vector<unsigned char> buf_;
  std::span<const unsigned char> mem_;
  bool from_memory_ = false;
  std::size_t mem_pos_ = 0;
  AVIOContext* avio_ = nullptr;
};

}  // namespace

std::unique_ptr<SequenceReader> open_video_impl(const std::string& path, const RawHints& hints) {
  return std::make_unique<VideoReader>(path, hints);
}

std::unique_ptr<SequenceReader> open_video_memory_impl(std::span<const unsigned char> data,
                                                       const std::string& name,
                                                       std::int64_t max_pixels) {
  RawHints hints;
  hints.max_pixels = max_pixels;
  return std::make_unique<VideoReader>(name, hints, data, true);
}

}  // namespace irnuc::video_detail
