// SPDX-License-Identifier: Apache-2.0
// What the jobs share with the apps: the progress line (progress.hpp), atomically written text
// files, the number text of every CSV (irnuc/number_text.hpp) and the one-stdin check.
#pragma once

#include <chrono>
#include <cstdint>
#include <ostream>
#include <streambuf>
#include <string>
#include <utility>
#include <vector>

#include "irnuc/io.hpp"
#include "irnuc/number_text.hpp"
#include "progress.hpp"

namespace irnuc {

/// InvalidArgument when more than one of the (option, path) inputs is "-": stdin can feed only
/// one sequence (two readers would take alternate frames).
void check_single_stdin(const std::vector<std::pair<std::string, std::string>>& inputs);

/// A text file written through an irnuc::OutputFile (an unnamed temporary where the file
/// system allows, else ".PATH.tmp.PID.N") and put over PATH by commit(); removed if never
/// committed, also when the process is killed. Throws IoError naming the path when it cannot
/// be created or written.
class AtomicTextFile {
 public:
  explicit AtomicTextFile(std::string path);
  ~AtomicTextFile();
  std::ostream& out() { return os_; }
  /// Writes out the buffered text (to the temporary) and throws IoError on a write error, so a
  /// failing sidecar is seen before any output is committed.
  void flush();
  void commit();
  AtomicTextFile(const AtomicTextFile&) = delete;
  AtomicTextFile& operator=(const AtomicTextFile&) = delete;

 private:
  // Buffers the stream's text and hands it to the OutputFile in blocks.
  class Buf : public std::streambuf {
   public:
    explicit Buf(OutputFile& f) : f_(f) { setp(buf_, buf_ + sizeof buf_); }
    int sync() override;
    int_type overflow(int_type c) override;

   private:
    OutputFile& f_;
    char buf_[1 << 14];
  };
  std::string path_;
  OutputFile file_;
  Buf buf_;
  std::ostream os_;
  bool done_ = false;
};

/// For a video output at `out_path`: keeps the input's frame rate and time base unless --fps set
/// a rate in `hints` (then its time base is 1/rate); without either, the writer's 30 frames/s.
/// Returns what was chosen, e.g. "OUT at 60 fps (the input's)", or "" for a non-video output.
std::string choose_output_rate(RawHints& hints, const SequenceInfo& input,
                               const std::string& out_path);

}  // namespace irnuc
