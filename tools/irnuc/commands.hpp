// SPDX-License-Identifier: Apache-2.0
// The irnuc subcommands: each file cmd_NAME.cpp registers one with a static CommandRegistrar.
#pragma once

#include <CLI/CLI.hpp>

namespace irnuc::cli {

/// Adds a subcommand to the app; `order` sets its place in `irnuc --help`.
using AddCommand = void (*)(CLI::App& app);

struct CommandRegistrar {
  CommandRegistrar(int order, AddCommand add);
};

/// Exit statuses shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitUsage = 1;  ///< bad usage or parameters (irnuc::InvalidArgument)
inline constexpr int kExitData = 2;   ///< bad or unreadable data (irnuc::DataError, IoError)

}  // namespace irnuc::cli
