// SPDX-License-Identifier: Apache-2.0
// Outputs written to temporaries and renamed into place, and their cleanup on signals and
// after crashes.
#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <csignal>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>

#include "io_internal.hpp"
#include "irnuc/output_guard.hpp"

namespace irnuc::io_detail {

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

// Every named temporary is a folder ".BASE.irnuc-tmp.HEX" (HEX: 128 random bits) holding
// kMarker, which names the folder and is flock'ed by its creator for the folder's whole life.
// A folder is ours to remove only when its marker can be locked (its creator is gone: the
// kernel drops a dead process's locks, in any PID namespace) and says what we wrote into it;
// a name pattern or a PID alone proves nothing (a user's ".notes.tmp.12.txt", another
// container's live run). Any file temporary that needs a name lives inside such a folder.
constexpr const char* kMarker = ".irnuc-temporary";
constexpr const char* kInfix = ".irnuc-tmp.";
constexpr std::size_t kHex = 32;
// What the marker of the folder NAME holds; a folder holding a destination moved aside at
// commit adds "aside BASE\n" (the destination's name in the same parent).
std::string marker_text(const std::string& name) { return "irnuc temporary\n" + name + "\n"; }

std::string random_hex() {
  unsigned char b[kHex / 2] = {};
  std::size_t got = 0;
  while (got < sizeof b) {
    const long n = ::syscall(SYS_getrandom, b + got, sizeof b - got, 0);
    if (n > 0) {
      got += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      break;
    }
  }
  if (got < sizeof b) {  // no getrandom (old kernel, seccomp): urandom, else the clock and pid
    const int fd = ::open("/dev/urandom", O_RDONLY | O_CLOEXEC);
    if (fd >= 0) {
      got = std::max<long>(0, ::read(fd, b, sizeof b));
      ::close(fd);
    }
    if (got < sizeof b) {
      struct timespec ts {};
      ::clock_gettime(CLOCK_REALTIME, &ts);
      std::uint64_t x = static_cast<std::uint64_t>(ts.tv_nsec) ^
                        (static_cast<std::uint64_t>(ts.tv_sec) << 30) ^
                        (static_cast<std::uint64_t>(::getpid()) << 48) ^ g_temp_counter.load();
      for (auto& c : b) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        c ^= static_cast<unsigned char>(x);
      }
    }
  }
  static const char digits[] = "0123456789abcdef";
  std::string s;
  for (const unsigned char c : b) s += digits[c >> 4], s += digits[c & 15];
  return s;
}

// Whether `name` has the shape of our temporary folders (necessary, never sufficient).
bool temp_shaped(const std::string& name) {
  if (name.size() < 1 + std::strlen(kInfix) + kHex || name[0] != '.') return false;
  const std::size_t at = name.size() - kHex - std::strlen(kInfix);
  if (name.compare(at, std::strlen(kInfix), kInfix) != 0) return false;
  for (std::size_t i = name.size() - kHex; i < name.size(); ++i)
    if (!((name[i] >= '0' && name[i] <= '9') || (name[i] >= 'a' && name[i] <= 'f'))) return false;
  return true;
}

std::string base_of(const std::string& dest) {
  const auto slash = dest.find_last_of('/');
  return slash == std::string::npos ? dest : dest.substr(slash + 1);
}

// Creates the marked folder beside `dest` and locks its marker (lock_fd: the lock's descriptor,
// held until the folder is gone or committed). `aside` names a destination it will hold.
std::string make_marked_dir(const std::string& dest, int& lock_fd, const std::string& aside = {}) {
  for (int attempt = 0;; ++attempt) {
    std::string tmp = temp_name(dest);
    if (::mkdir(tmp.c_str(), 0777) != 0) {
      if (errno == EEXIST && attempt < 100) continue;
      throw_os(dest, "cannot create a temporary folder beside it", errno);
    }
    const int fd = ::open((tmp + "/" + kMarker).c_str(),
                          O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    int e = errno;
    // Locked before it says anything: a sweep that sees the text sees a held lock.
    if (fd >= 0 && ::flock(fd, LOCK_EX) == 0) {
      std::string text = marker_text(base_of(tmp));
      if (!aside.empty()) text += "aside " + aside + "\n";
      if (::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size())) {
        lock_fd = fd;
        return tmp;
      }
      e = errno ? errno : ENOSPC;
    } else if (fd >= 0) {
      e = errno;
    }
    if (fd >= 0) ::close(fd);
    ::unlink((tmp + "/" + kMarker).c_str());
    ::rmdir(tmp.c_str());
    throw_os(dest, "cannot create a temporary folder beside it", e);
  }
}

// Removes a marked folder we hold (its marker last, then the folder) and drops the lock.
void remove_marked_dir(const std::string& tmp, int& lock_fd) noexcept {
  remove_flat_dir(tmp);
  if (lock_fd >= 0) ::close(lock_fd);
  lock_fd = -1;
}

// Whether the marked folder `dfd` (named `name`) is a dead irnuc's: its marker locks now (kept
// in `lock_fd` while the caller removes it) and holds our text. `aside` receives the name of a
// destination it holds. A FIFO or anything else in the marker's place is not opened blocking.
bool provably_stale(int dfd, const std::string& name, int& lock_fd, std::string& aside) {
  const int fd = ::openat(dfd, kMarker, O_RDWR | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return false;
  struct stat st {};
  char buf[512];
  const std::string want = marker_text(name);
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size < static_cast<off_t>(sizeof buf) &&
      ::flock(fd, LOCK_EX | LOCK_NB) == 0) {
    const ssize_t n = ::pread(fd, buf, sizeof buf, 0);
    if (n >= static_cast<ssize_t>(want.size()) && std::memcmp(buf, want.data(), want.size()) == 0) {
      const std::string rest(buf + want.size(), static_cast<std::size_t>(n) - want.size());
      if (rest.rfind("aside ", 0) == 0 && rest.back() == '\n' &&
          rest.find('/') == std::string::npos)
        aside = rest.substr(6, rest.size() - 7);
      lock_fd = fd;
      return true;
    }
  }
  ::close(fd);
  return false;
}

}  // namespace

std::string temp_name(const std::string& dest) {
  const auto slash = dest.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : dest.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? dest : dest.substr(slash + 1);
  g_temp_counter.fetch_add(1);
  return dir + "." + base + kInfix + random_hex();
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

std::function<void(const std::string&)>& warning_handler() {
  static std::function<void(const std::string&)> h;
  return h;
}

// Whether `name` is what irnuc before the locked markers named `dest` moved aside at commit,
// ".BASE.tmp.PID.N.old". Such a folder may well be the user's previous output, but a name proves
// nothing, so it is only reported.
bool legacy_moved_aside(const std::string& name, const std::string& base) {
  const std::string head = "." + base + ".tmp.";
  if (name.size() <= head.size() + 4 || name.compare(0, head.size(), head) != 0 ||
      name.compare(name.size() - 4, 4, ".old") != 0)
    return false;
  const std::string mid = name.substr(head.size(), name.size() - head.size() - 4);
  const auto dot = mid.find('.');
  if (dot == 0 || dot == std::string::npos || dot + 1 == mid.size()) return false;
  return mid.find_first_not_of("0123456789.") == std::string::npos &&
         mid.find('.', dot + 1) == std::string::npos;
}

void remove_stale_temporaries(const std::string& dest) noexcept {
  const std::string dir = parent_of(dest);
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  std::vector<std::string> candidates, legacy;
  try {
    const std::string base = base_of(dest);
    while (const dirent* e = ::readdir(d)) {
      if (temp_shaped(e->d_name)) candidates.emplace_back(e->d_name);
      if (warning_handler() && legacy_moved_aside(e->d_name, base)) legacy.emplace_back(e->d_name);
    }
  } catch (...) {  // out of memory: skip the sweep, it is only housekeeping
  }
  ::closedir(d);
  for (const auto& name : legacy) {
    struct stat st {
    }, dst{};
    if (::lstat((dir + "/" + name).c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) continue;
    if (::lstat(dest.c_str(), &dst) == 0) continue;  // an output took its place: not news
    try {
      warning_handler()(dir + "/" + name + " looks like a previous " + dest +
                        " moved aside by an older irnuc whose commit died; it cannot be proven "
                        "irnuc's, so it is left as it is (rename it back yourself if it is)");
    } catch (...) {
    }
  }
  for (const auto& name : candidates) {
    const std::string p = dir + "/" + name;
    const int dfd = ::open(p.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (dfd < 0) continue;
    int lock_fd = -1;
    std::string aside;
    const bool stale = provably_stale(dfd, name, lock_fd, aside);
    ::close(dfd);
    if (!stale) continue;
    try {
      if (!aside.empty()) {
        // A commit died between moving the destination aside and putting the new one in its
        // place: the aside copy is the user's previous output. Put it back when nothing took
        // its place; else it is the stale copy of an output since replaced.
        const std::string old = p + "/old", back = dir + "/" + aside;
        struct stat st {
        }, bst{};
        if (::lstat(old.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
          if (::lstat(back.c_str(), &bst) != 0 && errno == ENOENT)
            ::rename(old.c_str(), back.c_str());
          else
            remove_flat_dir(old);
        }
        if (::lstat(old.c_str(), &st) == 0) {  // it held more than frames: leave it marked
          ::close(lock_fd);
          continue;
        }
      }
      remove_flat_dir(p);
    } catch (...) {
    }
    ::close(lock_fd);
  }
}

TempPath TempPath::file(const std::string& dest_in, int& fd) {
  // A symlinked output is written to its target; the link stays.
  const std::string dest = follow_output_link(strip_slashes(dest_in));
  check_output_is_not_protected(dest);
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
  int lock_fd = -1;
  std::string box = make_marked_dir(dest, lock_fd);
  const std::string tmp = box + "/" + base_of(dest);
  fd = ::open(tmp.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int e = errno;
    remove_marked_dir(box, lock_fd);
    throw_os(dest, "cannot create temporary file '" + tmp + "'", e);
  }
  TempPath t(dest, tmp, false);
  t.box_ = std::move(box);
  t.lock_fd_ = lock_fd;
  t.slot_ = register_temp(t.box_, true);
  return t;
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
  check_output_is_not_protected(dest);
  remove_stale_temporaries(dest);
  int lock_fd = -1;
  std::string tmp = make_marked_dir(dest, lock_fd);
  TempPath t(dest, tmp, true);
  t.box_ = std::move(tmp);
  t.lock_fd_ = lock_fd;
  t.slot_ = register_temp(t.box_, true);
  return t;
}

TempPath::TempPath(TempPath&& o) noexcept
    : dest_(std::move(o.dest_)),
      tmp_(std::move(o.tmp_)),
      box_(std::move(o.box_)),
      dir_(o.dir_),
      direct_(o.direct_),
      live_(o.live_),
      unnamed_fd_(o.unnamed_fd_),
      lock_fd_(o.lock_fd_),
      slot_(o.slot_) {
  o.live_ = false;
  o.unnamed_fd_ = -1;
  o.lock_fd_ = -1;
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
  remove_marked_dir(box_, lock_fd_);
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
    // linkat cannot replace a file: link under a name inside a marked folder of ours, then
    // rename over the destination (atomic). Only the instant between the two leaves a name.
    int lock_fd = -1;
    std::string box = make_marked_dir(dest_, lock_fd);
    const int slot = register_temp(box, true);
    const std::string named = box + "/" + base_of(dest_);
    int e = 0;
    if (::linkat(AT_FDCWD, tmp_.c_str(), AT_FDCWD, named.c_str(), AT_SYMLINK_FOLLOW) != 0)
      e = errno;
    else if (::rename(named.c_str(), dest_.c_str()) != 0)
      e = errno;
    remove_marked_dir(box, lock_fd);
    unregister_temp(slot);
    if (e) throw_os(dest_, "cannot put the finished temporary in place", e);
    ::close(unnamed_fd_);
    unnamed_fd_ = -1;
    live_ = false;
    return;
  }
  if (!dir_) {
    if (::rename(tmp_.c_str(), dest_.c_str()) != 0)
      throw_os(dest_, "cannot rename '" + tmp_ + "'", errno);
    live_ = false;
    remove_marked_dir(box_, lock_fd_);
    unregister_temp(slot_);
    slot_ = -1;
    return;
  }
  // A folder cannot be renamed over a non-empty one: move the old folder aside into a marked
  // folder of ours that names it (so a sweep after a crash here can put it back), put the new
  // one in its place, then delete the old one.
  std::string aside;
  int aside_lock = -1;
  if (is_directory(dest_)) {
    aside = make_marked_dir(dest_, aside_lock, base_of(dest_));
    if (::rename(dest_.c_str(), (aside + "/old").c_str()) != 0) {
      const int e = errno;
      remove_marked_dir(aside, aside_lock);
      throw_os(dest_, "cannot move the existing folder aside", e);
    }
  }
  // The marker must not end up in the output; from here until the rename the folder is not
  // provably ours, so a crash in between leaves it (never someone else's) behind.
  ::unlink((tmp_ + "/" + kMarker).c_str());
  if (::rename(tmp_.c_str(), dest_.c_str()) != 0) {
    const int e = errno;
    if (!aside.empty() && ::rename((aside + "/old").c_str(), dest_.c_str()) == 0)
      remove_marked_dir(aside, aside_lock);
    else if (aside_lock >= 0)
      ::close(aside_lock);  // still marked: a later sweep puts it back
    throw_os(dest_, "cannot rename '" + tmp_ + "'", e);
  }
  live_ = false;
  if (lock_fd_ >= 0) ::close(lock_fd_);
  lock_fd_ = -1;
  unregister_temp(slot_);
  slot_ = -1;
  if (!aside.empty()) {
    remove_flat_dir(aside + "/old");
    struct stat st {};
    if (::lstat((aside + "/old").c_str(), &st) == 0)
      ::close(aside_lock);  // it held more than plain files: leave it marked, never half-deleted
    else
      remove_marked_dir(aside, aside_lock);
  }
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

}  // namespace irnuc::io_detail

namespace irnuc {

void set_output_warning_handler(std::function<void(const std::string&)> handler) {
  io_detail::warning_handler() = std::move(handler);
}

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

void OutputFile::flush() {
  if (impl_->committed || !impl_->f) return;
  if (std::fflush(impl_->f) != 0 || std::ferror(impl_->f))
    io_detail::throw_os(impl_->path, "write failed", errno);
}

void OutputFile::commit() {
  if (impl_->committed) return;
  io_detail::close_and_commit(impl_->f, impl_->tmp, impl_->path);
  impl_->committed = true;
}

}  // namespace irnuc
