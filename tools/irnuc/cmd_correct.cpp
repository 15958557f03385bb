// SPDX-License-Identifier: Apache-2.0
// `irnuc correct`: run a NUC method over a sequence, file to file, with per-frame diagnostics.
#include <fmt/core.h>
#include <memory>

#include "commands.hpp"
#include "correct_args.hpp"
#include "irnuc/pipeline.hpp"
#include "progress.hpp"

namespace irnuc::cli {
namespace {

void run(const CorrectArgs& a) {
  const CorrectJob job = make_correct_job(a);
  const CorrectSummary s = run_correct_job(job, /*progress=*/true);
  if (quiet()) return;
  for (const auto& n : s.notes) fmt::print(stderr, "irnuc correct: note: {}\n", n);
  // With --frames A:B the filter also runs over the frames before A: Mpix/s counts them.
  const std::string corrected =
      s.corrected != s.frames
          ? fmt::format(" ({} corrected: the range and the frames learned before it)", s.corrected)
          : "";
  // The wall time holds reading (decoding) the input and writing the output too: an encoded
  // video's encoder can take longer than the correction. Say so, and give the correcting part.
  const FileFormat* f = a.out == "-" ? nullptr : file_format(a.out, /*writing=*/true);
  const bool encodes = f && f->name == "video";
  // The method's set-up (its state allocated and filled) is part of the whole run too.
  std::string split;
  if (s.correct_seconds > 0)
    split = fmt::format(
        "; setting up the method {:.2f} s of it, correcting {:.2f} s, {:.1f} Mpix/s; the rest "
        "opening and reading the input and {}",
        s.setup_seconds, s.correct_seconds,
        static_cast<double>(s.corrected) * s.width * s.height / s.correct_seconds / 1e6,
        encodes ? "encoding the video" : "writing the output");
  fmt::print(stderr,
             "irnuc correct: {} frames{} {}x{} with {} in {:.2f} s ({:.1f} Mpix/s over the "
             "whole run{}) -> {}\n",
             s.frames, corrected, s.width, s.height, s.method, s.seconds, s.mpix_per_s, split,
             a.out);
  if (!s.rate_note.empty()) fmt::print(stderr, "irnuc correct: {}\n", s.rate_note);
}

void add(CLI::App& app) {
  auto a = std::make_shared<CorrectArgs>();
  auto* c = app.add_subcommand("correct", "correct the nonuniformity of a sequence (scene-based)");
  add_correct_options(c, *a);
  c->callback([a] { run(*a); });
}

CommandRegistrar reg(10, add);

}  // namespace
}  // namespace irnuc::cli
