// SPDX-License-Identifier: Apache-2.0
// Launches the Python report generator as a child process (see report_runner.hpp).
#include "report_runner.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/core.h>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "irnuc/error.hpp"

extern char** environ;

namespace irnuc::cli {

namespace fs = std::filesystem;

// The two places CMake configures (python/CMakeLists.txt): the package installed with this
// executable (relative to its folder, or absolute) and the build tree's python/. Absent when
// the Python module is not built.
#ifndef IRNUC_PYTHON_INSTALLED
#define IRNUC_PYTHON_INSTALLED ""
#endif
#ifndef IRNUC_PYTHON_BUILD_DIR
#define IRNUC_PYTHON_BUILD_DIR ""
#endif

std::string python_dir() {
  if (const char* e = std::getenv("IRNUC_PYTHONPATH")) return e;
  std::error_code ec;
  const fs::path installed = std::string(IRNUC_PYTHON_INSTALLED);
  if (!installed.empty()) {
    const fs::path exe_dir = fs::canonical("/proc/self/exe", ec).parent_path();
    const fs::path site = installed.is_absolute() ? installed : exe_dir / installed;
    if (!ec && fs::exists(site / "irnuc" / "report.py", ec))
      return site.lexically_normal().string();
  }
  const fs::path build = std::string(IRNUC_PYTHON_BUILD_DIR);
  if (!build.empty() && fs::exists(build / "irnuc" / "report.py", ec)) return build.string();
  return "";
}

int spawn_python_module(const std::string& module, const std::vector<std::string>& module_args) {
  const char* py = "/usr/bin/python3";
  std::vector<std::string> args = {py, "-m", module};
  args.insert(args.end(), module_args.begin(), module_args.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  std::vector<std::string> env_s;
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, "PYTHONPATH=", 11) != 0) env_s.emplace_back(*e);
  const std::string dir = python_dir();
  std::string pp = dir;
  if (const char* old = std::getenv("PYTHONPATH")) pp = pp.empty() ? old : pp + ":" + old;
  if (!pp.empty()) env_s.push_back("PYTHONPATH=" + pp);
  env_s.push_back("MPLBACKEND=Agg");
  std::vector<char*> envp;
  for (auto& e : env_s) envp.push_back(e.data());
  envp.push_back(nullptr);

  pid_t pid = 0;
  if (posix_spawn(&pid, py, nullptr, nullptr, argv.data(), envp.data()) != 0)
    throw IoError(std::string("cannot start python3: ") + std::strerror(errno));
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool run_python_module(const std::string& module, const std::vector<std::string>& module_args,
                       const std::string& context, bool quiet) {
  if (access("/usr/bin/python3", X_OK) != 0) {
    if (quiet) {
      fmt::print(stderr, "irnuc: note: /usr/bin/python3 not found, no figures written\n");
      return false;
    }
    throw IoError("cannot run the report: /usr/bin/python3 is not installed");
  }
  const int status = spawn_python_module(module, module_args);
  if (status != 0) {
    if (quiet && python_dir().empty()) {
      fmt::print(stderr, "irnuc: note: the irnuc Python package is not available, no figures\n");
      return false;
    }
    throw DataError(module + " failed (exit status " + std::to_string(status) + ")", {context, -1});
  }
  return true;
}

std::string run_report(const std::string& raw, const std::string& corrected,
                       const std::string& stats, const std::string& truth,
                       const std::string& out_dir, const std::string& meta, bool quiet,
                       const std::vector<std::string>& extra, const std::string& state) {
  std::vector<std::string> args = {"--raw",   raw,   "--corrected", corrected,
                                   "--stats", stats, "-o",          out_dir};
  if (!truth.empty()) args.insert(args.end(), {"--truth", truth});
  if (!meta.empty()) args.insert(args.end(), {"--meta", meta});
  args.insert(args.end(), extra.begin(), extra.end());
  if (!state.empty()) args.insert(args.end(), {"--state", state});
  if (!run_python_module("irnuc.report", args, out_dir, quiet)) return "";
  return (fs::path(out_dir) / "index.html").string();
}

}  // namespace irnuc::cli
