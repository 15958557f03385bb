// SPDX-License-Identifier: Apache-2.0
// `irnuc evaluate`: per-frame RMSE, Q, UQI, PSNR, roughness and row/column noise of a sequence.
#include <memory>
#include <optional>

#include <fmt/core.h>

#include "cli_common.hpp"
#include "commands.hpp"
#include "evaluate.hpp"

namespace irnuc::cli {
namespace {

struct EvaluateArgs {
  std::string truth, test, csv;
  std::optional<double> peak;
  RawOptions raw;
  FramesOption frames;
};

void print_row(const std::string& label, const FrameMetrics& m, bool with_truth) {
  if (with_truth)
    fmt::print(
        "{:<22} {:>10.3f} {:>10.5f} {:>8.5f} {:>8.5f} {:>8.2f} {:>10.5f} {:>9.3f} {:>9.3f}\n",
        label, m.rmse, m.rmse_paper, m.q, m.uqi, m.psnr, m.roughness, m.colnoise, m.rownoise);
  else
    fmt::print("{:<22} {:>10.5f} {:>9.3f} {:>9.3f}\n", label, m.roughness, m.colnoise, m.rownoise);
}

void run(const EvaluateArgs& a) {
  const MetricsTable t =
      evaluate_sequences(a.truth, a.test, a.raw.hints(), a.peak, a.frames.range());
  const bool wt = !a.truth.empty();
  if (wt)
    fmt::print("{:<22} {:>10} {:>10} {:>8} {:>8} {:>8} {:>10} {:>9} {:>9}\n", "frames", "rmse",
               "rmse_paper", "q", "uqi", "psnr", "roughness", "colnoise", "rownoise");
  else
    fmt::print("{:<22} {:>10} {:>9} {:>9}\n", "frames", "roughness", "colnoise", "rownoise");
  print_row("frame " + std::to_string(t.first_frame), t.first(), wt);
  const std::size_t k = std::max<std::size_t>(1, t.rows.size() / 10);
  const std::string label = "last 10% (" + std::to_string(k) + ")";
  print_row(label, t.last_tenth(), wt);
  if (!a.csv.empty()) t.write_csv(a.csv);
}

void add(CLI::App& app) {
  auto a = std::make_shared<EvaluateArgs>();
  auto* c = app.add_subcommand(
      "evaluate", "per-frame quality of a corrected sequence, against a truth when given");
  c->add_option("--truth", a->truth, "reference sequence (blackbody-corrected or simulated truth)");
  c->add_option("--test", a->test, "sequence to evaluate (corrected or raw)")->required();
  c->add_option(
      "--csv", a->csv,
      "per-frame CSV: frame, rmse, rmse_paper, q, uqi, psnr, roughness, colnoise, rownoise");
  c->add_option("--peak", a->peak, "PSNR peak (default: 2^bits - 1 of the reference's data type)");
  a->frames.add(c, "of the test and of the truth alike (the CSV numbers them as in the input)");
  a->raw.add(c);
  c->callback([a] { run(*a); });
}

CommandRegistrar reg(30, add);

}  // namespace
}  // namespace irnuc::cli
