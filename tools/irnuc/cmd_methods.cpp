// SPDX-License-Identifier: Apache-2.0
// `irnuc methods`: the registered NUC methods with their parameter tables (name, default, range)
// and the diagnostics they declare (column, unit, meaning).
#include <memory>

#include <fmt/core.h>

#include "cli_options.hpp"
#include "commands.hpp"
#include "irnuc/number_text.hpp"

namespace irnuc::cli {
namespace {

struct MethodsArgs {
  std::string name;
  bool markdown = false;
};

// "0 or 1" for switches, "MIN .. MAX" (", odd" for window sides) otherwise.
std::string range_of(const ParamSpec& p) {
  if (p.kind == ParamSpec::Kind::boolean) return "0 or 1";
  return format_number(p.min) + " .. " + format_number(p.max) + (p.odd ? ", odd" : "");
}

// A Markdown table cell: pipes escaped.
std::string cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

void run(const MethodsArgs& a) {
  for (const auto& m : methods()) {
    if (!a.name.empty() && m.name != a.name) continue;
    if (a.markdown) {
      fmt::print("### `{}`\n\n{}.\n\n*{}*\n\n", m.name, m.summary, m.citation);
      if (m.params.empty()) {
        fmt::print("No parameters.\n\n");
      } else {
        fmt::print("| flag | default | range | meaning |\n|---|---|---|---|\n");
        for (const auto& p : m.params)
          fmt::print(
              "| `--{}` | {} | {} | {} |\n", p.name,
              cell(p.default_value ? format_number(*p.default_value) : "auto: " + p.auto_rule),
              range_of(p), cell(p.help));
        fmt::print("\n");
      }
      if (m.diagnostics.empty()) {
        fmt::print("No per-frame diagnostics.\n\n");
        continue;
      }
      fmt::print("| diagnostic (`--stats` column) | unit | meaning |\n|---|---|---|\n");
      for (const auto& d : m.diagnostics)
        fmt::print("| `{}` | {} | {}{} |\n", d.column(), cell(std::string(d.unit)),
                   cell(std::string(d.meaning)), d.probe_only ? " (with --probe)" : "");
      fmt::print("\n");
    } else {
      fmt::print("{}: {}\n  {}\n", m.name, m.summary, m.citation);
      for (const auto& p : m.params)
        fmt::print("  --{:<20} {:<10} [{}, {}]{}  {}\n", p.name,
                   p.default_value ? format_number(*p.default_value) : "auto", format_number(p.min),
                   format_number(p.max), p.odd ? " odd" : "", p.help);
      if (!m.diagnostics.empty()) fmt::print("  diagnostics (--stats columns):\n");
      for (const auto& d : m.diagnostics)
        fmt::print("    {:<20} {:<10} {}{}\n", d.column(), d.unit, d.meaning,
                   d.probe_only ? " (with --probe)" : "");
      fmt::print("\n");
    }
  }
}

void add(CLI::App& app) {
  auto a = std::make_shared<MethodsArgs>();
  auto* c = app.add_subcommand("methods", "list the NUC methods and their parameters");
  c->add_option("NAME", a->name, "only this method");
  c->add_flag("--markdown", a->markdown, "print Markdown tables");
  c->callback([a] {
    if (!a->name.empty()) method(a->name);  // unknown names are a usage error
    run(*a);
  });
}

CommandRegistrar reg(55, add);

}  // namespace
}  // namespace irnuc::cli
