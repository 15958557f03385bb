// SPDX-License-Identifier: Apache-2.0
// A text output (CSV, JSON) that appears only once complete.
#pragma once

#include <ostream>
#include <streambuf>
#include <string>

#include "irnuc/io.hpp"

namespace irnuc::cli {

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

}  // namespace irnuc::cli
