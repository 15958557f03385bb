// SPDX-License-Identifier: Apache-2.0
// Shared io helpers: error text, path tests, mapped files, temporaries, pixel conversion and the
// writer skeleton.
#include <dirent.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <csignal>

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
#include "irnuc/output_guard.hpp"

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

void check_ceiling(std::int64_t w, std::int64_t h, std::int64_t max_pixels, const std::string& what,
                   const std::string& path, std::int64_t frame) {
  if (max_pixels < 1)
    throw InvalidArgument(
        "the frame-size ceiling (max_pixels) must be at least 1, got " + std::to_string(max_pixels),
        {path});
  if (w > 0 && h > 0 && w > max_pixels / h)
    throw DataError(what + " " + std::to_string(w) + "x" + std::to_string(h) + " = " +
                        std::to_string(w * h) + " pixels is above the frame-size ceiling of " +
                        std::to_string(max_pixels) +
                        " pixels (raise it with --max-pixels if the file is genuine)",
                    {path, frame});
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

std::string parent_of(const std::string& dest) {
  const auto slash = dest.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : dest.substr(0, slash);
}

// The signal-time cleanup table: fixed storage, lock-free, read by an async signal handler.
// state: 0 free, 1 being filled, 2 live.
struct TempSlot {
  std::atomic<int> state{0};
  bool dir = false;
  char path[4096] = {};
};
constexpr int kSlots = 64;
TempSlot g_slots[kSlots];

// Empties and removes a flat folder with system calls only (async-signal-safe).
void remove_flat_dir_raw(const char* path) noexcept {
  const int dfd = ::open(path, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (dfd >= 0) {
    alignas(8) char buf[4096];
    for (;;) {
      const long n = ::syscall(SYS_getdents64, dfd, buf, sizeof buf);
      if (n <= 0) break;
      for (long off = 0; off < n;) {
        struct Ent {
          std::uint64_t ino;
          std::int64_t off;
          unsigned short reclen;
          unsigned char type;
          char name[1];
        };
        const auto* e = reinterpret_cast<const Ent*>(buf + off);
        const char* nm = e->name;
        if (!(nm[0] == '.' && (nm[1] == 0 || (nm[1] == '.' && nm[2] == 0)))) ::unlinkat(dfd, nm, 0);
        off += e->reclen;
      }
    }
    ::close(dfd);
  }
  ::rmdir(path);
}

// The PID in a temporary name ".BASE.tmp.PID.REST", or -1 when `name` is not one.
long temp_owner(const char* name) {
  if (name[0] != '.') return -1;
  const char* p = std::strstr(name, ".tmp.");
  long pid = -1;
  while (p) {
    const char* q = p + 5;
    long v = 0;
    int digits = 0;
    while (*q >= '0' && *q <= '9' && digits < 10) v = v * 10 + (*q++ - '0'), ++digits;
    if (digits > 0 && *q == '.' && q[1] != 0) pid = v;
    p = std::strstr(p + 1, ".tmp.");
  }
  return pid;
}

}  // namespace

std::string temp_name(const std::string& dest) {
  const auto slash = dest.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : dest.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? dest : dest.substr(slash + 1);
  return dir + "." + base + ".tmp." + std::to_string(::getpid()) + "." +
         std::to_string(g_temp_counter.fetch_add(1));
}

int register_temp(const std::string& path, bool dir) noexcept {
  if (path.size() >= sizeof(TempSlot::path)) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (!g_slots[i].state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
    g_slots[i].dir = dir;
    g_slots[i].state.store(2);
    return i;
  }
  return -1;
}

void unregister_temp(int slot) noexcept {
  if (slot >= 0 && slot < kSlots) g_slots[slot].state.store(0);
}

void remove_stale_temporaries(const std::string& dest) noexcept {
  const std::string dir = parent_of(dest);
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  const long self = ::getpid();
  std::vector<std::string> stale;
  try {
    while (const dirent* e = ::readdir(d)) {
      const long pid = temp_owner(e->d_name);
      if (pid <= 0 || pid == self) continue;
      if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive (or EPERM)
      stale.push_back(dir + "/" + e->d_name);
    }
  } catch (...) {  // out of memory: skip the sweep, it is only housekeeping
  }
  ::closedir(d);
  for (const auto& p : stale) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0) continue;
    // ".BASE.tmp.PID.N.old" is a previous output folder moved aside by a commit that died
    // before it finished: put it back when nothing took its place, else it is the stale copy.
    const std::string name = p.substr(dir.size() + 1);
    if (S_ISDIR(st.st_mode) && name.size() > 4 && name.compare(name.size() - 4, 4, ".old") == 0) {
      const std::string base = dir + "/" + name.substr(1, name.rfind(".tmp.") - 1);
      struct stat bst {};
      if (::lstat(base.c_str(), &bst) != 0 && errno == ENOENT &&
          ::rename(p.c_str(), base.c_str()) == 0)
        continue;
    }
    if (S_ISDIR(st.st_mode))
      remove_flat_dir(p);
    else if (S_ISREG(st.st_mode))
      ::unlink(p.c_str());
  }
}

TempPath TempPath::file(const std::string& dest_in, int& fd) {
  // A symlinked output is written to its target; the link stays.
  const std::string dest = follow_output_link(strip_slashes(dest_in));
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
  remove_stale_temporaries(dest);
#ifdef O_TMPFILE
  // An unnamed file in the destination's folder: nothing to clean up whatever kills us. It is
  // linked in at commit through /proc/self/fd, so both must work here.
  const int own = ::open(parent_of(dest).c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0666);
  if (own >= 0) {
    const std::string proc = "/proc/self/fd/" + std::to_string(own);
    fd = ::open(proc.c_str(), O_RDWR | O_CLOEXEC);
    if (fd >= 0) {
      TempPath t(dest, proc, false);
      t.unnamed_fd_ = own;
      return t;
    }
    ::close(own);
  }
#endif
  for (int attempt = 0;; ++attempt) {
    std::string tmp = temp_name(dest);
    fd = ::open(tmp.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      TempPath t(dest, std::move(tmp), false);
      t.slot_ = register_temp(t.tmp_, false);
      return t;
    }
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
  remove_stale_temporaries(dest);
  for (int attempt = 0;; ++attempt) {
    std::string tmp = temp_name(dest);
    if (::mkdir(tmp.c_str(), 0777) == 0) {
      TempPath t(dest, std::move(tmp), true);
      t.slot_ = register_temp(t.tmp_, true);
      return t;
    }
    if (errno != EEXIST || attempt > 100)
      throw_os(dest, "cannot create temporary folder '" + tmp + "'", errno);
  }
}

TempPath::TempPath(TempPath&& o) noexcept
    : dest_(std::move(o.dest_)),
      tmp_(std::move(o.tmp_)),
      dir_(o.dir_),
      direct_(o.direct_),
      live_(o.live_),
      unnamed_fd_(o.unnamed_fd_),
      slot_(o.slot_) {
  o.live_ = false;
  o.unnamed_fd_ = -1;
  o.slot_ = -1;
}

TempPath::~TempPath() { discard(); }

void TempPath::discard() noexcept {
  if (!live_) return;
  live_ = false;
  if (direct_) return;  // written in place: nothing of ours to remove
  if (unnamed_fd_ >= 0) {
    ::close(unnamed_fd_);  // the kernel frees the unnamed file
    unnamed_fd_ = -1;
    return;
  }
  if (dir_)
    remove_flat_dir(tmp_);
  else
    ::unlink(tmp_.c_str());
  unregister_temp(slot_);
  slot_ = -1;
}

void TempPath::commit() {
  if (!live_) return;
  if (direct_) {
    live_ = false;
    return;
  }
  if (unnamed_fd_ >= 0) {
    // linkat cannot replace a file: link under a temporary name, then rename over the
    // destination (atomic). Only the instant between the two leaves a name to clean up.
    std::string named;
    for (int attempt = 0;; ++attempt) {
      named = temp_name(dest_);
      if (::linkat(AT_FDCWD, tmp_.c_str(), AT_FDCWD, named.c_str(), AT_SYMLINK_FOLLOW) == 0) break;
      if (errno != EEXIST || attempt > 100)
        throw_os(dest_, "cannot link the finished temporary into its folder", errno);
    }
    const int slot = register_temp(named, false);
    if (::rename(named.c_str(), dest_.c_str()) != 0) {
      const int e = errno;
      ::unlink(named.c_str());
      unregister_temp(slot);
      throw_os(dest_, "cannot rename '" + named + "'", e);
    }
    unregister_temp(slot);
    ::close(unnamed_fd_);
    unnamed_fd_ = -1;
    live_ = false;
    return;
  }
  if (!dir_) {
    if (::rename(tmp_.c_str(), dest_.c_str()) != 0)
      throw_os(dest_, "cannot rename '" + tmp_ + "'", errno);
    live_ = false;
    unregister_temp(slot_);
    slot_ = -1;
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
  unregister_temp(slot_);
  slot_ = -1;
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

namespace irnuc {

namespace {

void on_fatal_signal(int sig) {
  const int e = errno;
  remove_unfinished_temporaries();
  // SA_RESETHAND restored the default action and SA_NODEFER lets it act now: die of the signal.
  ::raise(sig);
  errno = e;
}

}  // namespace

void remove_unfinished_temporaries() noexcept {
  for (auto& slot : io_detail::g_slots) {
    if (slot.state.load() != 2) continue;
    if (slot.dir)
      io_detail::remove_flat_dir_raw(slot.path);
    else
      ::unlink(slot.path);
    slot.state.store(0);
  }
}

void remove_temporaries_on_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_fatal_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND | SA_NODEFER;
  for (const int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGXFSZ, SIGXCPU}) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler == SIG_IGN) continue;  // nohup
    ::sigaction(sig, &sa, nullptr);
  }
}

}  // namespace irnuc

namespace irnuc {

using io_detail::TempPath;

struct OutputFile::Impl {
  std::string path;
  int fd = -1;
  TempPath tmp;
  std::FILE* f = nullptr;
  bool committed = false;
  Impl(const std::string& p) : path(p), tmp(TempPath::file(p, fd)) {
    f = ::fdopen(fd, "wb");
    if (!f) {
      const int e = errno;
      ::close(fd);
      io_detail::throw_os(path, "cannot open temporary file", e);
    }
  }
};

OutputFile::OutputFile(const std::string& path) : impl_(std::make_unique<Impl>(path)) {}

OutputFile::~OutputFile() {
  if (impl_ && !impl_->committed) io_detail::close_and_discard(impl_->f, impl_->tmp);
}

void OutputFile::write(const void* data, std::size_t n) {
  if (impl_->committed || !impl_->f) throw InvalidArgument("write() after commit()", {impl_->path});
  io_detail::write_all(impl_->f, data, n, impl_->path, -1);
}

void OutputFile::commit() {
  if (impl_->committed) return;
  io_detail::close_and_commit(impl_->f, impl_->tmp, impl_->path);
  impl_->committed = true;
}

}  // namespace irnuc
