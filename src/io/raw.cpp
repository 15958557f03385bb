// SPDX-License-Identifier: Apache-2.0
// Headerless raw frames: memory-mapped files, streams (stdin, pipes) and their writers.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "io_internal.hpp"

namespace irnuc::io_detail {

void check_raw_hints(const RawHints& h, const std::string& path) {
  if (h.width < 0 || h.height < 0)
    throw InvalidArgument("raw width and height must be positive; got " + std::to_string(h.width) +
                              "x" + std::to_string(h.height),
                          {path});
  if (h.width == 0 || h.height == 0)
    throw InvalidArgument(
        "headerless raw data needs its width and height (--width and --height; "
        "width= and height= in Python); got " +
            std::to_string(h.width) + "x" + std::to_string(h.height),
        {path});
  if (!shape_ok(h.width, h.height))
    throw InvalidArgument("raw frame shape " + std::to_string(h.width) + "x" +
                              std::to_string(h.height) + " is too large",
                          {path});
  constexpr std::uint64_t kMaxHeader = std::uint64_t{1} << 40;
  if (h.file_header > kMaxHeader || h.frame_header > kMaxHeader)
    throw InvalidArgument("raw header size is implausibly large", {path});
}

namespace {

class MappedReader final : public SequenceReader {
 public:
  static constexpr std::uint64_t kKeepFrames = 8;

  MappedReader(std::unique_ptr<MappedFile> map, SequenceInfo info, std::uint64_t first,
               std::uint64_t step, bool big_endian, std::uint64_t frame_header)
      : map_(std::move(map)),
        info_(std::move(info)),
        first_(first),
        step_(step),
        header_(frame_header),
        swap_(pixel_size(info_.type) > 1 && big_endian == kLittleHost) {}

  const SequenceInfo& info() const override { return info_; }

  // The mapping lives as long as the reader, and released pages read back from the file.
  bool views_persist() const override {
    const std::size_t ps = pixel_size(info_.type);
    return !swap_ && first_ % ps == 0 && step_ % ps == 0;
  }

  bool next(AnyConstView& frame) override {
    if (index_ >= info_.frames) return false;
    const std::size_t ps = pixel_size(info_.type);
    const std::size_t n = static_cast<std::size_t>(info_.width) * info_.height;
    const std::uint64_t off = first_ + static_cast<std::uint64_t>(index_) * step_;
    const unsigned char* p = map_->data() + off;
    // Pages are released some frames behind, so views a pipeline still holds stay resident.
    map_->release_before(off > kKeepFrames * step_ ? off - kKeepFrames * step_ : 0);
    last_header_ = {p - header_, static_cast<std::size_t>(header_)};
    if (!swap_ && reinterpret_cast<std::uintptr_t>(p) % ps == 0) {
      frame = make_view(info_.type, p, info_.width, info_.height);
    } else {
      buf_.resize(n * ps);
      copy_samples(p, buf_.data(), n, ps, swap_);
      frame = make_view(info_.type, buf_.data(), info_.width, info_.height);
    }
    ++index_;
    return true;
  }

  std::span<const unsigned char> frame_header() const override { return last_header_; }

 private:
  std::unique_ptr<MappedFile> map_;
  SequenceInfo info_;
  std::uint64_t first_, step_, header_;
  bool swap_;
  std::vector<unsigned char> buf_;
  std::span<const unsigned char> last_header_;
};

class StreamReader final : public SequenceReader {
 public:
  StreamReader(std::FILE* f, bool owned, const RawHints& h, std::string name, std::string format)
      : f_(f), owned_(owned), hints_(h), name_(std::move(name)) {
    // A stream has no size to check the frame against: only the ceiling bounds its buffer.
    check_ceiling(h.width, h.height, h.max_pixels, "raw stream frame", name_, -1);
    info_ = {h.width, h.height, h.type, -1, std::move(format)};
    frame_bytes_ = static_cast<std::size_t>(h.width) * h.height * pixel_size(h.type);
  }
  ~StreamReader() override {
    if (owned_) std::fclose(f_);
  }
  const SequenceInfo& info() const override { return info_; }

  bool next(AnyConstView& frame) override {
    if (done_) return false;
    if (!started_) {
      started_ = true;
      const std::uint64_t got = skip(hints_.file_header);
      if (got == 0 && hints_.file_header > 0) return end();
      if (got < hints_.file_header)
        throw DataError("truncated file header: expected " + std::to_string(hints_.file_header) +
                            " bytes, got " + std::to_string(got),
                        {name_});
    }
    // The header is kept (frame_header()) rather than skipped; headers beyond 1 MiB are
    // skipped and not kept, so a huge --frame-header cannot allocate without bound.
    const bool keep = hints_.frame_header <= kKeepHeader;
    if (keep) header_.resize(static_cast<std::size_t>(hints_.frame_header));
    const std::uint64_t hgot =
        keep ? read_full(header_.data(), header_.size()) : skip(hints_.frame_header);
    if (hgot == 0 && hints_.frame_header > 0) return end();
    std::size_t got = 0;
    if (hgot == hints_.frame_header) got = read_frame();
    if (hgot + got == 0) return end();
    if (got < frame_bytes_)
      throw DataError("truncated: expected " + std::to_string(hints_.frame_header + frame_bytes_) +
                          " bytes, got " + std::to_string(hgot + got),
                      {name_, index_});
    const std::size_t ps = pixel_size(info_.type);
    if (ps > 1 && hints_.big_endian == kLittleHost)
      copy_samples(buf_.data(), buf_.data(), frame_bytes_ / ps, ps, true);
    frame = make_view(info_.type, buf_.data(), info_.width, info_.height);
    ++index_;
    return true;
  }
  std::span<const unsigned char> frame_header() const override {
    return index_ > 0 ? std::span<const unsigned char>(header_) : std::span<const unsigned char>();
  }

 private:
  static constexpr std::uint64_t kKeepHeader = std::uint64_t{1} << 20;
  bool end() {
    done_ = true;
    return false;
  }
  // Reads one frame's samples into buf_, which grows with what arrives (doubling from 1 MiB):
  // a stream declaring a huge frame and holding little costs what it holds.
  std::size_t read_frame() {
    std::size_t got = 0;
    while (got < frame_bytes_) {
      const std::size_t want = std::min(frame_bytes_, std::max(2 * got, std::size_t{1} << 20));
      if (buf_.size() < want) buf_.resize(want);
      const std::size_t k = read_full(buf_.data() + got, want - got);
      got += k;
      if (got < want) break;
    }
    return got;
  }
  std::size_t read_full(unsigned char* dst, std::size_t n) {
    std::size_t got = 0;
    while (got < n) {
      const std::size_t k = std::fread(dst + got, 1, n - got, f_);
      got += k;
      if (k == 0) {
        if (std::ferror(f_)) throw_os(name_, "read error", errno, index_);
        break;
      }
    }
    return got;
  }
  std::uint64_t skip(std::uint64_t n) {
    unsigned char tmp[4096];
    std::uint64_t got = 0;
    while (got < n) {
      const std::size_t want =
          static_cast<std::size_t>(std::min<std::uint64_t>(n - got, sizeof tmp));
      const std::size_t k = read_full(tmp, want);
      got += k;
      if (k < want) break;
    }
    return got;
  }

  std::FILE* f_;
  bool owned_;
  RawHints hints_;
  std::string name_;
  SequenceInfo info_;
  std::size_t frame_bytes_ = 0;
  std::vector<unsigned char> buf_, header_;
  bool started_ = false, done_ = false;
};

// The header bytes given for the next frame (set_frame_header), or zeros when none were.
class PendingHeader {
 public:
  void take(std::span<const unsigned char> bytes, std::uint64_t size, const std::string& path,
            std::int64_t frame) {
    if (bytes.empty()) return;
    if (bytes.size() != size)
      throw InvalidArgument("a " + std::to_string(bytes.size()) +
                                "-byte frame header was given for a raw output with " +
                                std::to_string(size) + "-byte frame headers",
                            {path, frame});
    bytes_.assign(bytes.begin(), bytes.end());
    set_ = true;
  }
  void put(std::FILE* f, std::uint64_t size, const std::string& path, std::int64_t frame) {
    if (set_)
      write_all(f, bytes_.data(), bytes_.size(), path, frame);
    else
      write_zeros(f, size, path, frame);
    set_ = false;
  }

 private:
  std::vector<unsigned char> bytes_;  // capacity kept: no allocation per frame after the first
  bool set_ = false;
};

class RawFileWriter final : public WriterBase {
 public:
  RawFileWriter(const std::string& path, int w, int h, PixelType t, const RawHints& hints)
      : WriterBase(path, w, h, t, hints.big_endian),
        hints_(hints),
        tmp_(TempPath::file(path, fd_)) {
    f_ = ::fdopen(fd_, "wb");
    if (!f_) {
      const int e = errno;
      ::close(fd_);
      throw_os(path, "cannot open temporary file", e);
    }
    write_zeros(f_, hints_.file_header, path_, -1);
  }
  ~RawFileWriter() override {
    if (!committed_) abandon();
  }
  void set_frame_header(std::span<const unsigned char> bytes) override {
    header_.take(bytes, hints_.frame_header, path_, written_);
  }

 protected:
  void put_frame(const unsigned char* bytes, std::int64_t index) override {
    header_.put(f_, hints_.frame_header, path_, index);
    write_all(f_, bytes, static_cast<std::size_t>(width_) * height_ * pixel_size(type_), path_,
              index);
  }
  void finish(std::int64_t) override { close_and_commit(f_, tmp_, path_); }
  void abandon() noexcept override { close_and_discard(f_, tmp_); }

 private:
  RawHints hints_;
  PendingHeader header_;
  int fd_ = -1;
  TempPath tmp_;
  std::FILE* f_ = nullptr;
};

class StreamWriter final : public WriterBase {
 public:
  StreamWriter(std::FILE* f, const std::string& name, int w, int h, PixelType t,
               const RawHints& hints)
      : WriterBase(name, w, h, t, hints.big_endian), hints_(hints), f_(f) {}
  void set_frame_header(std::span<const unsigned char> bytes) override {
    header_.take(bytes, hints_.frame_header, path_, written_);
  }

 protected:
  void put_frame(const unsigned char* bytes, std::int64_t index) override {
    if (index == 0) write_zeros(f_, hints_.file_header, path_, -1);
    header_.put(f_, hints_.frame_header, path_, index);
    write_all(f_, bytes, static_cast<std::size_t>(width_) * height_ * pixel_size(type_), path_,
              index);
  }
  void finish(std::int64_t frames) override {
    if (frames == 0) write_zeros(f_, hints_.file_header, path_, -1);
    if (std::fflush(f_) != 0) throw_os(path_, "write failed", errno);
  }
  void abandon() noexcept override {}  // bytes already sent down a stream cannot be taken back

 private:
  RawHints hints_;
  PendingHeader header_;
  std::FILE* f_;
};

}  // namespace

std::unique_ptr<SequenceReader> make_mapped_reader(std::unique_ptr<MappedFile> map,
                                                   SequenceInfo info, std::uint64_t first,
                                                   std::uint64_t step, bool big_endian,
                                                   std::uint64_t frame_header) {
  return std::make_unique<MappedReader>(std::move(map), std::move(info), first, step, big_endian,
                                        frame_header);
}

std::unique_ptr<SequenceReader> make_stream_reader(std::FILE* in, bool owned, const RawHints& hints,
                                                   const std::string& name,
                                                   const std::string& format) {
  return std::make_unique<StreamReader>(in, owned, hints, name, format);
}

std::unique_ptr<SequenceReader> open_raw_file(const std::string& path, const RawHints& hints) {
  check_raw_hints(hints, path);
  if (!is_regular_file(path)) {  // FIFO, /dev/stdin, process substitution: read as a stream
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw_os(path, "cannot open", errno);
    return make_stream_reader(f, true, hints, path, "stream");
  }
  auto map = std::make_unique<MappedFile>(path);
  const std::uint64_t size = map->size();
  const std::uint64_t frame_bytes =
      static_cast<std::uint64_t>(hints.width) * hints.height * pixel_size(hints.type);
  const std::uint64_t step = hints.frame_header + frame_bytes;
  if (hints.file_header > size)
    throw DataError("file is " + std::to_string(size) + " bytes, shorter than its " +
                        std::to_string(hints.file_header) + "-byte file header",
                    {path});
  const std::uint64_t body = size - hints.file_header;
  const auto frames = static_cast<std::int64_t>(body / step);
  if (const std::uint64_t rest = body % step; rest != 0) {
    std::string layout = std::to_string(size) + "-byte file = ";
    if (hints.file_header) layout += std::to_string(hints.file_header) + "-byte file header + ";
    layout +=
        std::to_string(frames) + " whole frames of " + std::to_string(step) + " bytes (" +
        shape_str(hints.width, hints.height, hints.type) +
        (hints.frame_header ? " after a " + std::to_string(hints.frame_header) + "-byte header"
                            : std::string()) +
        ") + " + std::to_string(rest) + " bytes";
    // Said so: the frame named is the last, but the size told it before any frame was read.
    throw DataError("truncated: expected " + std::to_string(step) + " bytes, got " +
                        std::to_string(rest) +
                        ": the file size is no whole number of frames, refused before reading "
                        "any (" +
                        layout + "; check width, height, type and headers)",
                    {path, frames});
  }
  SequenceInfo info{hints.width, hints.height, hints.type, frames, "raw"};
  return make_mapped_reader(std::move(map), std::move(info), hints.file_header + hints.frame_header,
                            step, hints.big_endian, hints.frame_header);
}

std::unique_ptr<SequenceWriter> create_raw_file(const std::string& path, int w, int h, PixelType t,
                                                const RawHints& hints) {
  return std::make_unique<RawFileWriter>(path, w, h, t, hints);
}

}  // namespace irnuc::io_detail

namespace irnuc {

std::unique_ptr<SequenceReader> open_raw_stream(std::FILE* in, const RawHints& hints,
                                                const std::string& name) {
  if (!in) throw InvalidArgument("open_raw_stream: null stream", {name});
  io_detail::check_raw_hints(hints, name);
  return io_detail::make_stream_reader(in, false, hints, name, "stream");
}

std::unique_ptr<SequenceWriter> create_raw_stream(std::FILE* out, int width, int height,
                                                  PixelType type, const RawHints& hints,
                                                  const std::string& name) {
  if (!out) throw InvalidArgument("create_raw_stream: null stream", {name});
  return std::make_unique<io_detail::StreamWriter>(out, name, width, height, type, hints);
}

}  // namespace irnuc
