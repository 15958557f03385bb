// SPDX-License-Identifier: Apache-2.0
// Shared io helpers: error text, path tests, mapped files, temporaries, pixel conversion and the
// writer skeleton.
#include <dirent.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <type_traits>

#include "io_internal.hpp"

namespace irnuc {

SequenceReader::~SequenceReader() = default;
std::int64_t SequenceReader::index() const { return index_; }
SequenceWriter::~SequenceWriter() = default;

}  // namespace irnuc

namespace irnuc::io_detail {

void throw_os(const std::string& path, const std::string& what, int err, std::int64_t frame) {
  throw IoError(what + ": " + std::strerror(err), {path, frame});
}

std::string shape_str(int w, int h, PixelType t) {
  return std::to_string(w) + "x" + std::to_string(h) + " " + pixel_type_name(t);
}

std::string lower_ext(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot);
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

bool is_directory(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool is_regular_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

FilePtr open_read(const std::string& path, std::int64_t frame) {
  FilePtr f(std::fopen(path.c_str(), "rb"));
  if (!f) throw_os(path, "cannot open", errno, frame);
  return f;
}

bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  auto digit = [](char c) { return c >= '0' && c <= '9'; };
  while (i < a.size() && j < b.size()) {
    if (digit(a[i]) && digit(b[j])) {
      // Compare digit runs as numbers of any length: skip leading zeros, then length, then text.
      std::size_t ie = i, je = j;
      while (ie < a.size() && digit(a[ie])) ++ie;
      while (je < b.size() && digit(b[je])) ++je;
      std::size_t is = i, js = j;
      while (is + 1 < ie && a[is] == '0') ++is;
      while (js + 1 < je && b[js] == '0') ++js;
      if (ie - is != je - js) return ie - is < je - js;
      const int c = a.compare(is, ie - is, b, js, je - js);
      if (c != 0) return c < 0;
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
      ++i;
      ++j;
    }
  }
  if ((a.size() - i) != (b.size() - j)) return a.size() - i < b.size() - j;
  return a < b;  // "f01" vs "f1": equal as numbers, keep a total order
}

bool shape_ok(std::int64_t w, std::int64_t h) {
  constexpr std::int64_t kMax = std::int64_t{1} << 20;
  return w > 0 && h > 0 && w <= kMax && h <= kMax && w * h < (std::int64_t{1} << 31);
}

void copy_samples(const void* src, void* dst, std::size_t n, std::size_t size, bool swap) {
  if (!swap || size == 1) {
    std::memcpy(dst, src, n * size);
    return;
  }
  const auto* s = static_cast<const unsigned char*>(src);
  auto* d = static_cast<unsigned char*>(dst);
  if (size == 2) {
    for (std::size_t i = 0; i < n; ++i) {
      std::uint16_t v;
      std::memcpy(&v, s + 2 * i, 2);
      v = __builtin_bswap16(v);
      std::memcpy(d + 2 * i, &v, 2);
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t v;
      std::memcpy(&v, s + 4 * i, 4);
      v = __builtin_bswap32(v);
      std::memcpy(d + 4 * i, &v, 4);
    }
  }
}

namespace {

template <class D>
D float_to_int(float v) {
  constexpr float kMax = static_cast<float>(std::numeric_limits<D>::max());
  if (!(v > 0.0f)) return 0;  // also NaN
  if (v >= kMax) return std::numeric_limits<D>::max();
  return static_cast<D>(std::round(v));
}

template <class S, class D>
D convert_sample(S s) {
  if constexpr (std::is_same_v<S, D>)
    return s;
  else if constexpr (std::is_same_v<D, float>)
    return static_cast<float>(s);
  else if constexpr (std::is_same_v<S, float>)
    return float_to_int<D>(s);
  else if constexpr (sizeof(S) > sizeof(D))
    return static_cast<D>(std::min<S>(s, std::numeric_limits<D>::max()));
  else
    return static_cast<D>(s);
}

template <class S, class D>
void convert_rows(const AnyConstView& in, D* out) {
  const ConstView<S> v = in.as<S>();
  for (int y = 0; y < v.height; ++y) {
    const S* r = v.row(y);
    D* o = out + static_cast<std::size_t>(y) * v.width;
    if constexpr (std::is_same_v<S, D>) {
      std::memcpy(o, r, sizeof(S) * static_cast<std::size_t>(v.width));
    } else {
      for (int x = 0; x < v.width; ++x) o[x] = convert_sample<S, D>(r[x]);
    }
  }
}

template <class D>
void convert_to(const AnyConstView& in, D* out) {
  switch (in.type) {
    case PixelType::u8: convert_rows<std::uint8_t, D>(in, out); break;
    case PixelType::u16: convert_rows<std::uint16_t, D>(in, out); break;
    case PixelType::f32: convert_rows<float, D>(in, out); break;
  }
}

}  // namespace

void convert_frame(AnyConstView in, PixelType out_type, bool big_endian, void* dst) {
  switch (out_type) {
    case PixelType::u8: convert_to(in, static_cast<std::uint8_t*>(dst)); break;
    case PixelType::u16: convert_to(in, static_cast<std::uint16_t*>(dst)); break;
    case PixelType::f32: convert_to(in, static_cast<float*>(dst)); break;
  }
  const std::size_t size = pixel_size(out_type);
  if (size > 1 && big_endian == kLittleHost)
    copy_samples(dst, dst, static_cast<std::size_t>(in.width) * in.height, size, true);
}

// ---- MappedFile ----

MappedFile::MappedFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw_os(path, "cannot open", errno);
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    throw_os(path, "cannot stat", e);
  }
  size_ = static_cast<std::uint64_t>(st.st_size);
  if (size_ > 0) {
    void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
    if (p == MAP_FAILED) {
      const int e = errno;
      ::close(fd);
      throw_os(path, "cannot map", e);
    }
    data_ = static_cast<unsigned char*>(p);
    ::madvise(p, size_, MADV_SEQUENTIAL);
  }
  ::close(fd);  // the mapping keeps the file alive
}

MappedFile::~MappedFile() {
  if (data_) ::munmap(data_, size_);
}

void MappedFile::release_before(std::uint64_t offset) noexcept {
  constexpr std::uint64_t kChunk = std::uint64_t{2} << 20;
  if (!data_ || offset <= released_ + kChunk) return;
  const std::uint64_t page = static_cast<std::uint64_t>(::sysconf(_SC_PAGESIZE));
  const std::uint64_t end = std::min(offset, size_) / page * page;
  if (end <= released_) return;
  ::madvise(data_ + released_, end - released_, MADV_DONTNEED);
  released_ = end;
}

void close_and_commit(std::FILE*& f, TempPath& tmp, const std::string& path) {
  const int rc = std::fflush(f) | std::ferror(f);
  const int e = errno;
  const int rc2 = std::fclose(f);
  f = nullptr;
  if (rc || rc2) throw_os(path, "write failed", rc ? e : errno);
  tmp.commit();
}

void close_and_discard(std::FILE*& f, TempPath& tmp) noexcept {
  if (f) std::fclose(f);
  f = nullptr;
  tmp.discard();
}

// ---- TempPath ----

namespace {

std::atomic<unsigned> g_temp_counter{0};

std::string strip_slashes(std::string p) {
  while (p.size() > 1 && p.back() == '/') p.pop_back();
  return p;
}

std::string temp_name(const std::string& dest) {
  const auto slash = dest.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : dest.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? dest : dest.substr(slash + 1);
  return dir + "." + base + ".tmp." + std::to_string(::getpid()) + "." +
         std::to_string(g_temp_counter.fetch_add(1));
}

}  // namespace

TempPath TempPath::file(const std::string& dest_in, int& fd) {
  const std::string dest = strip_slashes(dest_in);
  // A device or pipe (/dev/null, a FIFO) cannot be replaced by renaming a file over it — that
  // would destroy the device node: write to it directly instead.
  struct stat st {};
  if (::stat(dest.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode)) {
    fd = ::open(dest.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) throw_os(dest, "cannot open for writing", errno);
    TempPath t(dest, dest, false);
    t.direct_ = true;
    return t;
  }
  for (int attempt = 0;; ++attempt) {
    std::string tmp = temp_name(dest);
    fd = ::open(tmp.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) return TempPath(dest, std::move(tmp), false);
    if (errno != EEXIST || attempt > 100)
      throw_os(dest, "cannot create temporary file '" + tmp + "'", errno);
  }
}

TempPath TempPath::directory(const std::string& dest_in) {
  std::string dest = strip_slashes(dest_in);
  // Replace the folder a symlink points to, not the link itself.
  struct stat st {};
  if (::lstat(dest.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
    if (char* real = ::realpath(dest.c_str(), nullptr)) {
      dest = real;
      std::free(real);
    }
  }
  for (int attempt = 0;; ++attempt) {
    std::string tmp = temp_name(dest);
    if (::mkdir(tmp.c_str(), 0777) == 0) return TempPath(dest, std::move(tmp), true);
    if (errno != EEXIST || attempt > 100)
      throw_os(dest, "cannot create temporary folder '" + tmp + "'", errno);
  }
}

TempPath::TempPath(TempPath&& o) noexcept
    : dest_(std::move(o.dest_)),
      tmp_(std::move(o.tmp_)),
      dir_(o.dir_),
      direct_(o.direct_),
      live_(o.live_) {
  o.live_ = false;
}

TempPath::~TempPath() { discard(); }

void TempPath::discard() noexcept {
  if (!live_) return;
  live_ = false;
  if (direct_) return;  // written in place: nothing of ours to remove
  if (dir_)
    remove_flat_dir(tmp_);
  else
    ::unlink(tmp_.c_str());
}

void TempPath::commit() {
  if (!live_) return;
  if (direct_) {
    live_ = false;
    return;
  }
  if (!dir_) {
    if (::rename(tmp_.c_str(), dest_.c_str()) != 0)
      throw_os(dest_, "cannot rename '" + tmp_ + "'", errno);
    live_ = false;
    return;
  }
  // A folder cannot be renamed over a non-empty one: move the old folder aside, put the new one
  // in its place, then delete the old one.
  std::string old;
  if (is_directory(dest_)) {
    old = tmp_ + ".old";
    if (::rename(dest_.c_str(), old.c_str()) != 0)
      throw_os(dest_, "cannot move the existing folder aside", errno);
  }
  if (::rename(tmp_.c_str(), dest_.c_str()) != 0) {
    const int e = errno;
    if (!old.empty()) ::rename(old.c_str(), dest_.c_str());
    throw_os(dest_, "cannot rename '" + tmp_ + "'", e);
  }
  live_ = false;
  if (!old.empty()) remove_flat_dir(old);
}

void remove_flat_dir(const std::string& path) noexcept {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return;  // never follow links
  if (DIR* d = ::opendir(path.c_str())) {
    while (const dirent* e = ::readdir(d)) {
      if (std::strcmp(e->d_name, ".") == 0 || std::strcmp(e->d_name, "..") == 0) continue;
      ::unlink((path + "/" + e->d_name).c_str());
    }
    ::closedir(d);
  }
  ::rmdir(path.c_str());
}

void write_all(std::FILE* f, const void* data, std::size_t n, const std::string& path,
               std::int64_t frame) {
  if (n && std::fwrite(data, 1, n, f) != n) throw_os(path, "write failed", errno, frame);
}

void write_zeros(std::FILE* f, std::uint64_t n, const std::string& path, std::int64_t frame) {
  static const unsigned char zeros[4096] = {};
  while (n) {
    const std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(n, sizeof zeros));
    write_all(f, zeros, k, path, frame);
    n -= k;
  }
}

// ---- WriterBase ----

WriterBase::WriterBase(std::string path, int width, int height, PixelType type, bool big_endian)
    : path_(std::move(path)), width_(width), height_(height), type_(type), big_endian_(big_endian) {
  if (!shape_ok(width, height))
    throw InvalidArgument("invalid frame shape " + std::to_string(width) + "x" +
                              std::to_string(height) + " (each side 1..1048576)",
                          {path_});
}

void WriterBase::write(AnyConstView frame) {
  if (committed_) throw InvalidArgument("write() after commit()", {path_, written_});
  if (failed_) throw InvalidArgument("write() after an earlier failure", {path_, written_});
  if (frame.data == nullptr || frame.width != width_ || frame.height != height_ ||
      frame.stride < frame.width)
    throw InvalidArgument("frame is " + std::to_string(frame.width) + "x" +
                              std::to_string(frame.height) + ", the sequence is " +
                              std::to_string(width_) + "x" + std::to_string(height_),
                          {path_, written_});
  if (display_) frame = display_->apply(frame, display_buf_);
  const bool native = pixel_size(type_) == 1 || big_endian_ != kLittleHost;
  const unsigned char* bytes;
  if (frame.type == type_ && frame.stride == frame.width && native) {
    bytes = static_cast<const unsigned char*>(frame.data);
  } else {
    buf_.resize(static_cast<std::size_t>(frame.width) * frame.height * pixel_size(type_));
    convert_frame(frame, type_, big_endian_, buf_.data());
    bytes = buf_.data();
  }
  try {
    put_frame(bytes, written_);
  } catch (...) {
    failed_ = true;
    abandon();
    throw;
  }
  ++written_;
}

void WriterBase::set_display(const DisplayStretch& s) {
  if (s.mode == DisplayStretch::Mode::preset || s.mode == DisplayStretch::Mode::none) {
    display_.reset();
    return;
  }
  if (type_ == PixelType::f32)
    throw InvalidArgument(
        "a display stretch needs 8 or 16-bit output, not float32 (give "
        "--out-dtype u8 or u16, or --display none)",
        {path_});
  display_ = std::make_unique<DisplayMapper>(s, type_ == PixelType::u8 ? 255.0 : 65535.0);
}

void check_no_display(const RawHints& hints, const std::string& path, const char* format) {
  if (hints.display.mode != DisplayStretch::Mode::preset &&
      hints.display.mode != DisplayStretch::Mode::none)
    throw InvalidArgument(std::string("a display stretch is for viewing: ") + format +
                              " output stores the values as they are (--display applies to "
                              "video, PNG, PGM and 8/16-bit TIFF)",
                          {path});
}

void WriterBase::commit() {
  if (committed_) return;
  if (failed_) throw InvalidArgument("commit() after an earlier failure", {path_});
  try {
    finish(written_);
  } catch (...) {
    failed_ = true;
    abandon();
    throw;
  }
  committed_ = true;
}

}  // namespace irnuc::io_detail
