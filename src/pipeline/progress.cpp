// SPDX-License-Identifier: Apache-2.0
// The progress line on stderr (see progress.hpp).
#include "progress.hpp"

#include <unistd.h>

#include <fmt/core.h>
#include <algorithm>
#include <atomic>
#include <cmath>

namespace irnuc {

namespace {
std::atomic<bool> g_quiet{false};

std::string clock_text(double seconds) {
  const auto s = static_cast<long long>(std::llround(std::max(seconds, 0.0)));
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60);
  return fmt::format("{}:{:02}", s / 60, s % 60);
}
}  // namespace

void set_quiet(bool q) { g_quiet = q; }
bool quiet() { return g_quiet; }

std::string progress_text(const std::string& label, std::int64_t done, std::int64_t total,
                          double seconds) {
  const double fps = static_cast<double>(done) / std::max(seconds, 1e-9);
  if (total <= 0) return fmt::format("{}: {} frames, {:.0f} fps", label, done, fps);
  const double pct = 100.0 * static_cast<double>(done) / static_cast<double>(total);
  std::string eta = "?";
  if (done > 0 && fps > 0) eta = clock_text(static_cast<double>(total - done) / fps);
  return fmt::format("{}: {}/{} frames ({:.0f} %), {:.0f} fps, ETA {}", label, done, total, pct,
                     fps, eta);
}

Progress::Progress(std::string label, std::int64_t total)
    : label_(std::move(label)),
      total_(total),
      tty_(isatty(2) != 0),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

void Progress::update(std::int64_t done) {
  if (!tty_ || quiet()) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(200)) return;
  last_ = now;
  const double s = std::chrono::duration<double>(now - start_).count();
  // Trailing blanks wipe what a longer previous line left (e.g. a longer ETA).
  fmt::print(stderr, "\r{}   ", progress_text(label_, done, total_, s));
  printed_ = true;
}

void Progress::finish() {
  if (tty_ && printed_) fmt::print(stderr, "\n");
  printed_ = false;
}

}  // namespace irnuc
