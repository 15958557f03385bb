// SPDX-License-Identifier: Apache-2.0
// "Did you mean": the known name nearest a mistyped one, by edit distance (the CLI's flag and
// command hints, the unknown-method error of the library and the Python module).
#pragma once

#include <string>
#include <vector>

namespace irnuc {

/// The candidate nearest to `name` by optimal string alignment distance (insertions,
/// deletions, substitutions, transpositions of neighbours), if within a third of `name`'s
/// letters (at least 2) so that it is plausibly a typo of it; else "".
std::string nearest_name(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace irnuc
