// SPDX-License-Identifier: Apache-2.0
// `irnuc evaluate`: the per-frame metrics of metric_table() of a sequence, beside the raw input's
// when given.
#include <cctype>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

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

// A number with `decimals` places, "-" when it is not finite (a temporal metric's first frame).
std::string cell(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  return fmt::format("{:.{}f}", v, decimals);
}

// The metrics of evaluate's table: all that need no raw with a truth, else the truth-free ones.
bool shown(const MetricSpec& s, bool with_truth) {
  return s.needs == MetricNeeds::none || (with_truth && s.needs == MetricNeeds::truth);
}

// One cell of evaluate's table; a temporal metric (NaN for the first frame) shows "-".
std::string value_cell(const MetricSpec& s, double v) {
  if (s.temporal) return fmt::format("{:>{}}", cell(v, s.decimals), s.width);
  return fmt::format("{:>{}.{}f}", v, s.width, s.decimals);
}

void print_header(bool with_truth) {
  std::string line = fmt::format("{:<22}", "frames");
  for (const MetricSpec& s : metric_table())
    if (shown(s, with_truth)) line += fmt::format(" {:>{}}", s.name, s.width);
  fmt::print("{}\n", line);
}

void print_row(const std::string& label, const FrameMetrics& m, bool with_truth) {
  std::string line = fmt::format("{:<22}", label);
  for (const MetricSpec& s : metric_table())
    if (shown(s, with_truth)) line += " " + value_cell(s, m.*s.field);
  fmt::print("{}\n", line);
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
  for (const MetricSpec& s : metric_table()) {
    const int d = s.decimals;
    if (s.needs == MetricNeeds::none) {
      const double ratio = rl.*s.field != 0 ? cl.*s.field / (rl.*s.field) : std::nan("");
      fmt::print("{:<12} {:>11} {:>11} {:>11} {:>11} {:>9}\n", s.name, cell(r0.*s.field, d),
                 cell(c0.*s.field, d), cell(rl.*s.field, d), cell(cl.*s.field, d), cell(ratio, 3));
    } else if (s.needs == MetricNeeds::raw) {
      // Already relative (over the raw's MetricSpec::over, as compare's column): it belongs
      // under "corr last", and has no raw value to divide by.
      const double v = ratio_to_raw(cl.*s.field, rl.*find_metric(s.over)->field);
      fmt::print("{:<12} {:>11} {:>11} {:>11} {:>11} {:>9}\n", s.label, "-", "-", "-", cell(v, d),
                 "-");
    }
  }
  // What the roles say, named by the table: the truth-free metrics where lower is better
  // reward blur and burn-in, the detail ratio and the leak do not.
  std::string lower;
  std::vector<const MetricSpec*> pattern;
  for (const MetricSpec& s : metric_table())
    if (s.needs == MetricNeeds::none && s.better == MetricBetter::lower) pattern.push_back(&s);
  for (std::size_t i = 0; i < pattern.size(); ++i)
    lower += (i == 0                    ? ""
              : i + 1 == pattern.size() ? " and "
                                        : ", ") +
             std::string(pattern[i]->name);
  const MetricSpec& detail = metric_of_role(MetricRole::detail);
  const MetricSpec& leak = metric_of_role(MetricRole::leak);
  std::string leak_label = leak.label;
  if (!leak_label.empty()) leak_label[0] = static_cast<char>(std::toupper(leak_label[0]));
  fmt::print(
      "{} also fall when a correction blurs the scene or burns it "
      "in;\nthe {} ratio does not: about 1 = scene detail kept, below 1 = blurred or "
      "burned in,\nabove 1 = flicker added (band-pass of frame-to-frame differences, where the "
      "static\nfixed pattern cancels).\n{}: the same band-pass of the correction's "
      "(corrected - raw) frame-to-frame change,\nover the raw's {} (as compare's {}): "
      "about 0 = the "
      "correction learned only the static pattern, larger =\nit follows the scene (blur, burn-in "
      "while the scene moves).\n",
      lower, detail.name, leak_label, leak.over, leak.compare);
}

void run(const EvaluateArgs& a) {
  protect_inputs({a.truth, a.test, a.raw_in});
  MetricsTable raw;
  const MetricsTable t =
      evaluate_sequences(a.truth, a.test, a.raw.hints(), a.peak, a.frames.range(), a.raw_in,
                         a.raw_in.empty() ? nullptr : &raw);
  const bool wt = !a.truth.empty();
  print_header(wt);
  print_row("frame " + std::to_string(t.first_frame), t.first(), wt);
  const std::size_t k = std::max<std::size_t>(1, t.rows.size() / 10);
  const std::string label = "last 10% (" + std::to_string(k) + ")";
  print_row(label, t.last_tenth(), wt);
  if (!a.raw_in.empty())
    print_raw_beside(raw, t, "last 10% of the frames (" + std::to_string(k) + ")");
  if (!a.csv.empty()) t.write_csv(a.csv, a.raw_in.empty() ? nullptr : &raw);
}

// "a, b, c" of the columns, from the second (the first is the frame).
std::string column_list(const std::vector<std::string>& c, std::size_t from) {
  std::string s;
  for (std::size_t k = from; k < c.size(); ++k) s += (s.empty() ? "" : ", ") + c[k];
  return s;
}

void add(CLI::App& app) {
  auto a = std::make_shared<EvaluateArgs>();
  auto* c = app.add_subcommand(
      "evaluate", "per-frame quality of a corrected sequence, against a truth when given");
  c->add_option("--truth", a->truth, "reference sequence (blackbody-corrected or simulated truth)");
  c->add_option("--test", a->test, "sequence to evaluate (corrected or raw)")->required();
  c->add_option("--raw", a->raw_in,
                std::string("the raw input the test was corrected from: prints its no-reference "
                            "measures beside the test's, with the ratios (") +
                    metric_of_role(MetricRole::detail).name + " ratio < 1: blurred or burned in)");
  const auto plain = evaluate_columns(false), with_raw = evaluate_columns(true);
  c->add_option("--csv", a->csv,
                "per-frame CSV: " + column_list(plain, 0) + " (+ " +
                    column_list(with_raw, plain.size()) + " with --raw)");
  c->add_option("--peak", a->peak, "PSNR peak (default: 2^bits - 1 of the reference's data type)");
  a->frames.add(c, "of the test and of the truth alike (the CSV numbers them as in the input)");
  a->raw.add(c);
  c->callback([a] { run(*a); });
}

CommandRegistrar reg(30, add);

}  // namespace
}  // namespace irnuc::cli
