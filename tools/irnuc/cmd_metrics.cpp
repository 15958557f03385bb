// SPDX-License-Identifier: Apache-2.0
// `irnuc metrics`: the metric table of the core (include/irnuc/metrics.hpp) that evaluate,
// compare, the reports and Python read; docs/metrics.md's table is this command's --markdown.
#include <memory>
#include <string>

#include <fmt/core.h>

#include "cli_options.hpp"
#include "commands.hpp"
#include "irnuc/metrics.hpp"

namespace irnuc::cli {
namespace {

struct MetricsArgs {
  bool markdown = false;
};

const char* better_text(MetricBetter b) {
  switch (b) {
    case MetricBetter::lower: return "lower";
    case MetricBetter::higher: return "higher";
    case MetricBetter::near_raw: return "near the raw's";
  }
  return "";
}

// What a metric needs besides the scored frame; `none` when nothing.
std::string needs_text(const MetricSpec& s, const char* none) {
  std::string n = s.needs == MetricNeeds::truth ? "truth"
                  : s.needs == MetricNeeds::raw ? "the raw"
                                                : "";
  if (s.temporal) n += n.empty() ? "the previous frame" : ", the previous frame";
  return n.empty() ? none : n;
}

void run(const MetricsArgs& a) {
  if (a.markdown)
    fmt::print(
        "| metric | unit | better | needs | what it says | how it is computed |\n"
        "|---|---|---|---|---|---|\n");
  for (const MetricSpec& s : metric_table()) {
    const std::string unit = *s.unit ? s.unit : a.markdown ? "—" : "no unit";
    if (a.markdown)
      fmt::print("| `{}` | {} | {} | {} | {} | {} |\n", s.name, unit, better_text(s.better),
                 needs_text(s, "—"), s.meaning, s.computed);
    else
      fmt::print("{} ({}; {} is better; needs {}): {}. {}.\n", s.name, unit, better_text(s.better),
                 needs_text(s, "nothing"), s.meaning, s.computed);
  }
}

void add(CLI::App& app) {
  auto a = std::make_shared<MetricsArgs>();
  auto* c = app.add_subcommand(
      "metrics",
      "list the metrics of evaluate and compare: unit, which way is better, what each needs");
  c->add_flag("--markdown", a->markdown, "print a Markdown table");
  c->callback([a] { run(*a); });
}

CommandRegistrar reg(57, add);

}  // namespace
}  // namespace irnuc::cli
