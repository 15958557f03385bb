// SPDX-License-Identifier: Apache-2.0
// What the jobs share with the apps: the progress line, atomically written text files, the
// number text of every CSV and the one-stdin check.
#pragma once

#include <chrono>
#include <cstdint>
#include <ostream>
#include <streambuf>
#include <string>
#include <utility>
#include <vector>

#include "irnuc/io.hpp"

namespace irnuc {

/// InvalidArgument when more than one of the (option, path) inputs is "-": stdin can feed only
/// one sequence (two readers would take alternate frames).
void check_single_stdin(const std::vector<std::pair<std::string, std::string>>& inputs);

/// Prints "\rLABEL: N/M frames, X fps" on stderr at most 5 times a second, only when stderr is a
/// terminal; finish() ends the line.
class Progress {
 public:
  explicit Progress(std::string label, std::int64_t total = -1);
  void update(std::int64_t done);
  void finish();

 private:
  std::string label_;
  std::int64_t total_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_;
  bool printed_ = false;
};

/// A text file written through an irnuc::OutputFile (an unnamed temporary where the file
/// system allows, else ".PATH.tmp.PID.N") and put over PATH by commit(); removed if never
/// committed, also when the process is killed. Throws IoError naming the path when it cannot
/// be created or written.
class AtomicTextFile {
 public:
  explicit AtomicTextFile(std::string path);
  ~AtomicTextFile();
  std::ostream& out() { return os_; }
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

/// Shortest round-trip text of a double ("nan" for NaN).
std::string num(double v);

}  // namespace irnuc
