// SPDX-License-Identifier: Apache-2.0
// The jobs' progress line, text files and number text (see job_output.hpp).
#include "job_output.hpp"

#include <unistd.h>

#include <fmt/core.h>
#include <algorithm>
#include <cmath>

#include "irnuc/error.hpp"

namespace irnuc {

void check_single_stdin(const std::vector<std::pair<std::string, std::string>>& inputs) {
  std::string first;
  for (const auto& [option, path] : inputs) {
    if (path != "-") continue;
    if (!first.empty())
      throw InvalidArgument(first + " and " + option +
                            " both read stdin ('-'): it can feed only one sequence; give one of "
                            "them as a file");
    first = option;
  }
}

Progress::Progress(std::string label, std::int64_t total)
    : label_(std::move(label)),
      total_(total),
      tty_(isatty(2) != 0),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

void Progress::update(std::int64_t done) {
  if (!tty_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(200)) return;
  last_ = now;
  const double s = std::chrono::duration<double>(now - start_).count();
  if (total_ > 0)
    fmt::print(stderr, "\r{}: {}/{} frames, {:.0f} fps   ", label_, done, total_,
               static_cast<double>(done) / std::max(s, 1e-9));
  else
    fmt::print(stderr, "\r{}: {} frames, {:.0f} fps   ", label_, done,
               static_cast<double>(done) / std::max(s, 1e-9));
  printed_ = true;
}

void Progress::finish() {
  if (tty_ && printed_) fmt::print(stderr, "\n");
  printed_ = false;
}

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

std::string num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.9g}", v);
}

}  // namespace irnuc
