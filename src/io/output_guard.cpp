// SPDX-License-Identifier: Apache-2.0
// Refusing an output that is one of the inputs, and writing through a symlinked output.
#include "irnuc/output_guard.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <mutex>
#include <string>

#include "irnuc/error.hpp"

namespace irnuc {

namespace {

bool same_file(const struct stat& a, const struct stat& b) {
  return a.st_dev == b.st_dev && a.st_ino == b.st_ino;
}

std::string real_path(const std::string& p) {
  char* r = ::realpath(p.c_str(), nullptr);
  if (!r) return {};
  std::string out(r);
  std::free(r);
  return out;
}

std::mutex g_protected_mutex;
std::vector<std::string>& protected_inputs() {
  static std::vector<std::string> v;
  return v;
}

}  // namespace

void protect_inputs(const std::vector<std::string>& paths) {
  const std::lock_guard<std::mutex> lock(g_protected_mutex);
  for (const auto& p : paths)
    if (!p.empty() && p != "-") protected_inputs().push_back(p);
}

void check_output_is_not_protected(const std::string& output) {
  std::vector<std::string> inputs;
  {
    const std::lock_guard<std::mutex> lock(g_protected_mutex);
    inputs = protected_inputs();
  }
  if (!inputs.empty()) check_output_is_not_input(output, inputs);
}

void check_output_is_not_input(const std::string& output, const std::vector<std::string>& inputs) {
  if (output.empty() || output == "-") return;
  struct stat out {};
  if (::stat(output.c_str(), &out) != 0) return;  // not there yet: it cannot be an input
  const std::string out_real = S_ISDIR(out.st_mode) ? real_path(output) : std::string();
  for (const auto& in : inputs) {
    if (in.empty() || in == "-") continue;
    struct stat st {};
    if (::stat(in.c_str(), &st) != 0) continue;
    if (same_file(st, out))
      throw InvalidArgument("the output " + output + " is the input " + in +
                            " (the same file): it would be overwritten; choose another output");
    if (!out_real.empty()) {
      const std::string in_real = real_path(in);
      if (in_real.size() > out_real.size() && in_real.compare(0, out_real.size(), out_real) == 0 &&
          (out_real == "/" || in_real[out_real.size()] == '/'))
        throw InvalidArgument("the output folder " + output + " holds the input " + in +
                              ": writing it would replace the input; choose another output");
    }
  }
}

std::string follow_output_link(const std::string& path) {
  std::string p = path;
  for (int hops = 0; hops < 40; ++hops) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return p;
    char buf[PATH_MAX];
    const ssize_t n = ::readlink(p.c_str(), buf, sizeof buf - 1);
    if (n <= 0) return p;
    std::string target(buf, static_cast<std::size_t>(n));
    if (target.front() != '/') {
      const std::size_t slash = p.rfind('/');
      if (slash != std::string::npos) target = p.substr(0, slash + 1) + target;
    }
    p = target;
  }
  return path;
}

}  // namespace irnuc
