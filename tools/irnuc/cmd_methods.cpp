// `irnuc methods`: the registered NUC methods with their parameter tables (name, default, range).
#include <cstdio>
#include <memory>

#include "cli_common.hpp"
#include "commands.hpp"

namespace irnuc::cli {
namespace {

struct MethodsArgs {
  std::string name;
  bool markdown = false;
};

// "0 or 1" for switches, "MIN .. MAX" (", odd" for window sides) otherwise.
std::string range_of(const ParamSpec& p) {
  if (p.kind == ParamSpec::Kind::boolean) return "0 or 1";
  return num(p.min) + " .. " + num(p.max) + (p.odd ? ", odd" : "");
}

// A Markdown table cell: pipes escaped.
std::string cell(std::string s) {
  for (std::size_t i = 0; (i = s.find('|', i)) != std::string::npos; i += 2) s.insert(i, "\\");
  return s;
}

void run(const MethodsArgs& a) {
  for (const auto& m : methods()) {
    if (!a.name.empty() && m.name != a.name) continue;
    if (a.markdown) {
      std::printf("### `%s`\n\n%s.\n\n*%s*\n\n", m.name.c_str(), m.summary.c_str(), m.citation.c_str());
      if (m.params.empty()) {
        std::printf("No parameters.\n\n");
        continue;
      }
      std::printf("| flag | default | range | meaning |\n|---|---|---|---|\n");
      for (const auto& p : m.params)
        std::printf("| `--%s` | %s | %s | %s |\n", p.name.c_str(),
                    cell(p.default_value ? num(*p.default_value) : "auto: " + p.auto_rule).c_str(),
                    range_of(p).c_str(), cell(p.help).c_str());
      std::printf("\n");
    } else {
      std::printf("%s: %s\n  %s\n", m.name.c_str(), m.summary.c_str(), m.citation.c_str());
      for (const auto& p : m.params)
        std::printf("  --%-20s %-10s [%s, %s]%s  %s\n", p.name.c_str(),
                    p.default_value ? num(*p.default_value).c_str() : "auto", num(p.min).c_str(),
                    num(p.max).c_str(), p.odd ? " odd" : "", p.help.c_str());
      std::printf("\n");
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
