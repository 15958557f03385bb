// SPDX-License-Identifier: Apache-2.0
// "Did you mean" hints for a mistyped subcommand or flag, by edit distance.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace irnuc::cli {

/// For a CLI11 "arguments were not expected" error: "unknown option --widht; did you mean
/// --width?" (the nearest flag of the subcommand given, by edit distance), or "" when no
/// unexpected argument is a flag.
std::string suggest_flag(CLI::App& app);

/// For a first argument that names no subcommand: "unknown command 'corect'; did you mean
/// correct?" (the nearest subcommand), or a pointer to --help when none is close.
std::string suggest_command(CLI::App& app, const std::string& word);

}  // namespace irnuc::cli
