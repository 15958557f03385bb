// SPDX-License-Identifier: Apache-2.0
// What a path argument names, from its text alone.
#pragma once

#include <string>

namespace irnuc::cli {

/// The file extension of `path`, lower-case, with the dot ("" if none).
std::string extension(const std::string& path);

}  // namespace irnuc::cli
