// SPDX-License-Identifier: Apache-2.0
// Text outputs written to a temporary and renamed into place (see atomic_text_file.hpp).
#include "atomic_text_file.hpp"

#include "irnuc/error.hpp"

namespace irnuc::cli {

int AtomicTextFile::Buf::sync() {
  const auto n = static_cast<std::size_t>(pptr() - pbase());
  try {
    f_.write(pbase(), n);
  } catch (const std::exception&) {
    return -1;  // the stream's badbit; commit() reports it
  }
  setp(buf_, buf_ + sizeof buf_);
  return 0;
}

AtomicTextFile::Buf::int_type AtomicTextFile::Buf::overflow(int_type c) {
  if (sync() != 0) return traits_type::eof();
  if (!traits_type::eq_int_type(c, traits_type::eof())) {
    *pptr() = traits_type::to_char_type(c);
    pbump(1);
  }
  return traits_type::not_eof(c);
}

AtomicTextFile::AtomicTextFile(std::string path)
    : path_(std::move(path)), file_(path_), buf_(file_), os_(&buf_) {}

AtomicTextFile::~AtomicTextFile() = default;  // file_ discards an uncommitted temporary

void AtomicTextFile::commit() {
  if (done_) return;
  os_.flush();
  if (!os_) throw IoError("write failed", {path_, -1});
  file_.commit();
  done_ = true;
}

}  // namespace irnuc::cli
