// SPDX-License-Identifier: Apache-2.0
// "Did you mean" hints for mistyped subcommands and flags (see typo_hints.hpp).
#include "typo_hints.hpp"

#include <algorithm>
#include <vector>

namespace irnuc::cli {

// Optimal string alignment distance: insertions, deletions, substitutions and transpositions
// of neighbours ("widht" is one step from "width").
static std::size_t edit_distance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

// The candidate nearest to `name`, if it is close enough to be a typo of it (a third of its
// letters, at least 2), else "".
static std::string nearest(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const std::string& c : candidates) {
    const std::size_t dist = edit_distance(name, c);
    if (dist < best_d) {
      best_d = dist;
      best = c;
    }
  }
  return best_d <= std::max<std::size_t>(2, name.size() / 3) ? best : "";
}

std::string suggest_flag(CLI::App& app) {
  CLI::App* cmd = &app;
  for (CLI::App* sub : app.get_subcommands()) cmd = sub;
  for (const std::string& arg : cmd->remaining()) {
    if (arg.size() < 3 || arg.compare(0, 2, "--") != 0) continue;
    const std::string name = arg.substr(2, arg.find('=') - 2);
    std::vector<std::string> flags;
    for (const CLI::Option* o : cmd->get_options())
      for (const std::string& l : o->get_lnames()) flags.push_back(l);
    const std::string best = nearest(name, flags);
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
  const std::string best = nearest(word, names);
  if (!best.empty()) return "irnuc: unknown command '" + word + "'; did you mean " + best + "?";
  return "irnuc: unknown command '" + word + "' (see irnuc --help)";
}

}  // namespace irnuc::cli
