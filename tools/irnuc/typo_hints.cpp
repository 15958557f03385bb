// SPDX-License-Identifier: Apache-2.0
// "Did you mean" hints for mistyped subcommands and flags (see typo_hints.hpp).
#include "typo_hints.hpp"

#include <string>
#include <vector>

#include "irnuc/nearest_name.hpp"

namespace irnuc::cli {

std::string suggest_flag(CLI::App& app) {
  CLI::App* cmd = &app;
  for (CLI::App* sub : app.get_subcommands()) cmd = sub;
  for (const std::string& arg : cmd->remaining()) {
    if (arg.size() < 3 || arg.compare(0, 2, "--") != 0) continue;
    const std::string name = arg.substr(2, arg.find('=') - 2);
    std::vector<std::string> flags;
    for (const CLI::Option* o : cmd->get_options())
      for (const std::string& l : o->get_lnames()) flags.push_back(l);
    const std::string best = nearest_name(name, flags);
    const std::string where = cmd == &app ? "irnuc" : "irnuc " + cmd->get_name();
    if (!best.empty())
      return where + ": unknown option --" + name + "; did you mean --" + best + "?";
    return where + ": unknown option --" + name + " (see " + where + " --help)";
  }
  return "";
}

std::string suggest_command(CLI::App& app, const std::string& word) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
  const std::string best = nearest_name(word, names);
  if (!best.empty()) return "irnuc: unknown command '" + word + "'; did you mean " + best + "?";
  return "irnuc: unknown command '" + word + "' (see irnuc --help)";
}

}  // namespace irnuc::cli
