// SPDX-License-Identifier: Apache-2.0
// The jobs' atomically written text files and the one-stdin check (see job_output.hpp).
#include "job_output.hpp"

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

void AtomicTextFile::flush() {
  if (done_) return;
  os_.flush();
  if (!os_) throw IoError("write failed", {path_, -1});
  file_.flush();
}

void AtomicTextFile::commit() {
  if (done_) return;
  os_.flush();
  if (!os_) throw IoError("write failed", {path_, -1});
  file_.commit();
  done_ = true;
}

std::string choose_output_rate(RawHints& hints, const SequenceInfo& input,
                               const std::string& out_path) {
  const auto& v = video_write_extensions();
  if (std::find(v.begin(), v.end(), file_extension(out_path)) == v.end()) return "";
  const auto fps = [](Rational r) {
    return r.den == 1 ? std::to_string(r.num)
                      : format_number(r.value()) + " (" + std::to_string(r.num) + "/" +
                            std::to_string(r.den) + ")";
  };
  // Matroska's timestamps are milliseconds: a faster rate is stored as 1000 fps.
  const bool mkv = file_extension(out_path) == ".mkv";
  const auto capped = [&](std::string note, Rational r) {
    if (mkv && r.known() && r.value() > 1000)
      note +=
          "; warning: .mkv stores at most 1000 fps (millisecond timestamps): the file will "
          "state 1000 fps, not " +
          fps(r);
    return note;
  };
  const std::string head = out_path + " at ";
  if (hints.frame_rate.known()) {
    hints.time_base = {};
    const Rational in = input.frame_rate;
    return capped(
        head + fps(hints.frame_rate) + " fps (--fps" +
            (in.known() && !(in == hints.frame_rate) ? "; the input states " + fps(in) : "") + ")",
        hints.frame_rate);
  }
  if (input.frame_rate.known()) {
    hints.frame_rate = input.frame_rate;
    hints.time_base = input.time_base;
    return capped(head + fps(input.frame_rate) + " fps (the input's)", input.frame_rate);
  }
  return head + "30 fps (default: the input states no frame rate; set one with --fps)";
}

}  // namespace irnuc
