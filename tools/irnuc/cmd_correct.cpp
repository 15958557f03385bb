// SPDX-License-Identifier: Apache-2.0
// `irnuc correct`: run a NUC method over a sequence, file to file, with per-frame diagnostics.
#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "correct_args.hpp"
#include "correct_job.hpp"

namespace irnuc::cli {
namespace {

void run(const CorrectArgs& a) {
  // The job's method: with --state-in and no --method it is the state's.
  const CorrectJob job = make_correct_job(a);
  const CorrectSummary s = run_correct_job(job, /*progress=*/true);
  std::fprintf(stderr, "irnuc correct: %lld frames %dx%d with %s in %.2f s (%.1f Mpix/s) -> %s\n",
               static_cast<long long>(s.frames), s.width, s.height, job.method.c_str(), s.seconds,
               s.mpix_per_s, a.out.c_str());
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
