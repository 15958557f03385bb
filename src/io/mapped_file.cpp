// SPDX-License-Identifier: Apache-2.0
// Read-only memory mappings of whole input files.
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

#include "io_internal.hpp"

namespace irnuc::io_detail {

// ---- MappedFile ----

MappedFile::MappedFile(const std::string& path) {
  // O_NONBLOCK: a FIFO put in a regular file's place after its caller's stat must not block
  // the open (it is refused below); it changes nothing for a regular file.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw_os(path, "cannot open", errno);
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    throw_os(path, "cannot stat", e);
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw DataError("not a regular file (it is memory-mapped)", {path});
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

}  // namespace irnuc::io_detail
