// SPDX-License-Identifier: Apache-2.0
// Error text and path tests shared by the format modules, and the reader/writer interfaces'
// out-of-line members.
#include <sys/stat.h>

#include <cctype>
#include <cerrno>
#include <cstring>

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

}  // namespace irnuc::io_detail
