// SPDX-License-Identifier: Apache-2.0
// "Did you mean" by edit distance (see nearest_name.hpp).
#include "irnuc/nearest_name.hpp"

#include <algorithm>
#include <cstddef>

namespace irnuc {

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

std::string nearest_name(const std::string& name, const std::vector<std::string>& candidates) {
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

}  // namespace irnuc
