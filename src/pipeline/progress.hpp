// SPDX-License-Identifier: Apache-2.0
// The progress line of long runs on stderr, and -q/--quiet.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace irnuc {

/// -q/--quiet: no progress line and no summary or note on stderr; errors are still printed.
void set_quiet(bool q);
bool quiet();

/// "LABEL: N/M frames (P %), X fps, ETA m:ss" (or "LABEL: N frames, X fps" when the total is
/// unknown, total < 0) after `seconds` of work.
std::string progress_text(const std::string& label, std::int64_t done, std::int64_t total,
                          double seconds);

/// Prints progress_text() on stderr, overwriting itself, at most 5 times a second, only when
/// stderr is a terminal and not quiet(); finish() ends the line.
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

}  // namespace irnuc
