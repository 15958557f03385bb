// SPDX-License-Identifier: Apache-2.0
// Path helpers (see paths.hpp).
#include "paths.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace irnuc::cli {

std::string extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

}  // namespace irnuc::cli
