// SPDX-License-Identifier: Apache-2.0
// Outputs written to temporaries and renamed into place, and their cleanup on signals and
// after crashes.
#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <csignal>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>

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
