// SPDX-License-Identifier: Apache-2.0
// Runs the Python report generator (python/irnuc/report.py) from the CLI.
#pragma once

#include <string>
#include <vector>

namespace irnuc::cli {

/// Runs `/usr/bin/python3 -m irnuc.report ...` with the module's folder on PYTHONPATH and returns
/// the path of the HTML page, or "" when Python or the module is not available (quiet: no
/// error then, only a note on stderr); `extra` are more arguments (--frames, --show-frames).
/// Throws DataError when the report itself fails.
/// Runs `/usr/bin/python3 -m MODULE ARGS...` the same way; returns false (after a note on
/// stderr) when Python or the package is missing and `quiet`; throws DataError naming
/// `context` when the module fails.
/// The folder put first on PYTHONPATH for the irnuc package: $IRNUC_PYTHONPATH, else the
/// configured install location next to this executable (IRNUC_PYTHON_INSTALL_DIR), else the
/// build tree's python/, else "" (whatever sys.path finds).
std::string python_dir();

/// Runs `/usr/bin/python3 -m MODULE ARGS...` with python_dir() on PYTHONPATH, stdin/stdout/
/// stderr inherited; returns its exit status (-1 when killed by a signal).
int spawn_python_module(const std::string& module, const std::vector<std::string>& args);

bool run_python_module(const std::string& module, const std::vector<std::string>& args,
                       const std::string& context, bool quiet);

/// `extra` is appended to the module's arguments (e.g. {"--show-frames", "100,500"}).
std::string run_report(const std::string& raw, const std::string& corrected,
                       const std::string& stats, const std::string& truth,
                       const std::string& out_dir, const std::string& meta, bool quiet,
                       const std::vector<std::string>& extra = {}, const std::string& state = "");

}  // namespace irnuc::cli
