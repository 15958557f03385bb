// SPDX-License-Identifier: Apache-2.0
// `irnuc evaluate`: per-frame RMSE, Q, UQI, PSNR, roughness, row/column noise and sharpness of a
// sequence, beside the raw input's when given.
#include <cmath>
#include <memory>
#include <optional>

#include <fmt/core.h>

#include "cli_options.hpp"
#include "commands.hpp"
#include "irnuc/output_guard.hpp"
#include "irnuc/pipeline.hpp"

namespace irnuc::cli {
namespace {

struct EvaluateArgs {
  std::string truth, test, csv, raw_in;
  std::optional<double> peak;
  RawOptions raw;
  FramesOption frames;
};

// A number with `decimals` places, "-" when it is not finite (the first frame's sharpness).
std::string cell(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  return fmt::format("{:.{}f}", v, decimals);
}

void print_row(const std::string& label, const FrameMetrics& m, bool with_truth) {
  if (with_truth)
    fmt::print(
        "{:<22} {:>10.3f} {:>10.5f} {:>8.5f} {:>8.5f} {:>8.2f} {:>10.5f} {:>9.3f} {:>9.3f} "
        "{:>9}\n",
        label, m.rmse, m.rmse_paper, m.q, m.uqi, m.psnr, m.roughness, m.colnoise, m.rownoise,
        cell(m.sharpness, 3));
  else
    fmt::print("{:<22} {:>10.5f} {:>9.3f} {:>9.3f} {:>9}\n", label, m.roughness, m.colnoise,
               m.rownoise, cell(m.sharpness, 3));
}

// The no-reference measures of raw and corrected side by side, with their ratio.
void print_raw_beside(const MetricsTable& raw, const MetricsTable& cor, const std::string& label) {
  const FrameMetrics r0 = raw.first(), c0 = cor.first(), rl = raw.last_tenth(),
                     cl = cor.last_tenth();
  fmt::print(
      "\nraw beside corrected (no-reference measures; ratio = corrected / raw over the {})\n",
      label);
  fmt::print("{:<12} {:>11} {:>11} {:>11} {:>11} {:>9}\n", "metric", "raw first", "corr first",
             "raw last", "corr last", "ratio");
  auto line = [&](const char* name, double FrameMetrics::*f, int d) {
    const double ratio = rl.*f != 0 ? cl.*f / (rl.*f) : std::nan("");
    fmt::print("{:<12} {:>11} {:>11} {:>11} {:>11} {:>9}\n", name, cell(r0.*f, d), cell(c0.*f, d),
               cell(rl.*f, d), cell(cl.*f, d), cell(ratio, 3));
  };
  line("roughness", &FrameMetrics::roughness, 5);
  line("colnoise", &FrameMetrics::colnoise, 3);
  line("rownoise", &FrameMetrics::rownoise, 3);
  line("sharpness", &FrameMetrics::sharpness, 3);
  // The leak is already relative (the correction's change over the raw's sharpness, as
  // compare's leak column): it belongs under "corr last", and has no raw value to divide by.
  const double leak = sharpness_ratio(cl.scene_leak, rl.sharpness);
  fmt::print("{:<12} {:>11} {:>11} {:>11} {:>11} {:>9}\n", "scene leak", "-", "-", "-",
             cell(leak, 3), "-");
  fmt::print(
      "roughness and column/row noise also fall when a correction blurs the scene or burns it "
      "in;\nthe sharpness ratio does not: about 1 = scene detail kept, below 1 = blurred or "
      "burned in,\nabove 1 = flicker added (band-pass of frame-to-frame differences, where the "
      "static\nfixed pattern cancels).\nScene leak: the same band-pass of the correction's "
      "(corrected - raw) frame-to-frame change,\nover the raw's sharpness (as compare's leak): "
      "about 0 = the "
      "correction learned only the static pattern, larger =\nit follows the scene (blur, burn-in "
      "while the scene moves).\n");
}

void run(const EvaluateArgs& a) {
  protect_inputs({a.truth, a.test, a.raw_in});
  MetricsTable raw;
  const MetricsTable t =
      evaluate_sequences(a.truth, a.test, a.raw.hints(), a.peak, a.frames.range(), a.raw_in,
                         a.raw_in.empty() ? nullptr : &raw);
  const bool wt = !a.truth.empty();
  if (wt)
    fmt::print("{:<22} {:>10} {:>10} {:>8} {:>8} {:>8} {:>10} {:>9} {:>9} {:>9}\n", "frames",
               "rmse", "rmse_paper", "q", "uqi", "psnr", "roughness", "colnoise", "rownoise",
               "sharpness");
  else
    fmt::print("{:<22} {:>10} {:>9} {:>9} {:>9}\n", "frames", "roughness", "colnoise", "rownoise",
               "sharpness");
  print_row("frame " + std::to_string(t.first_frame), t.first(), wt);
  const std::size_t k = std::max<std::size_t>(1, t.rows.size() / 10);
  const std::string label = "last 10% (" + std::to_string(k) + ")";
  print_row(label, t.last_tenth(), wt);
  if (!a.raw_in.empty())
    print_raw_beside(raw, t, "last 10% of the frames (" + std::to_string(k) + ")");
  if (!a.csv.empty()) t.write_csv(a.csv, a.raw_in.empty() ? nullptr : &raw);
}

void add(CLI::App& app) {
  auto a = std::make_shared<EvaluateArgs>();
  auto* c = app.add_subcommand(
      "evaluate", "per-frame quality of a corrected sequence, against a truth when given");
  c->add_option("--truth", a->truth, "reference sequence (blackbody-corrected or simulated truth)");
  c->add_option("--test", a->test, "sequence to evaluate (corrected or raw)")->required();
  c->add_option("--raw", a->raw_in,
                "the raw input the test was corrected from: prints its no-reference measures "
                "beside the test's, with the ratios (sharpness ratio < 1: blurred or burned in)");
  c->add_option("--csv", a->csv,
                "per-frame CSV: frame, rmse, rmse_paper, q, uqi, psnr, roughness, colnoise, "
                "rownoise, sharpness (+ raw_roughness, raw_colnoise, raw_rownoise, "
                "raw_sharpness, sharpness_ratio with --raw)");
  c->add_option("--peak", a->peak, "PSNR peak (default: 2^bits - 1 of the reference's data type)");
  a->frames.add(c, "of the test and of the truth alike (the CSV numbers them as in the input)");
  a->raw.add(c);
  c->callback([a] { run(*a); });
}

CommandRegistrar reg(30, add);

}  // namespace
}  // namespace irnuc::cli
