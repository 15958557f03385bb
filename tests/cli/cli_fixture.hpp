// SPDX-License-Identifier: Apache-2.0
// Test fixture for running the irnuc CLI in a scratch folder per test and reading its output.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

namespace irnuc::test {

namespace fs = std::filesystem;

struct CliRun {
  int status;  ///< exit status, -1 if killed
  std::string out, err;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Each test gets IRNUC_TEST_TMP/PREFIX_TESTNAME (PREFIX: the test suite's name unless given),
/// emptied first; run() executes the CLI there.
class CliFixture : public ::testing::Test {
 protected:
  CliFixture() = default;
  explicit CliFixture(std::string prefix) : prefix_(std::move(prefix)) {}
  fs::path dir;
  void SetUp() override {
    const auto* t = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string prefix = prefix_.empty() ? t->test_suite_name() : prefix_;
    dir = fs::path(IRNUC_TEST_TMP) / (prefix + "_" + t->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  /// Simulates a 32×24 sequence of `frames` frames into raw.npy and truth.npy in dir.
  void simulate(int frames, int seed = 3) {
    CliRun r = run("simulate --size 32x24 --frames " + std::to_string(frames) + " --seed " +
                   std::to_string(seed) + " -o raw.npy --truth truth.npy");
    ASSERT_EQ(r.status, 0) << r.err;
  }
  /// Runs `irnuc ARGS` in dir with stdin from `stdin_file` (default /dev/null).
  CliRun run(const std::string& args, const std::string& stdin_file = "") {
    const std::string cmd = "cd '" + dir.string() + "' && '" IRNUC_CLI "' " + args +
                            (stdin_file.empty() ? " </dev/null" : " <'" + stdin_file + "'") +
                            " >stdout.txt 2>stderr.txt";
    const int rc = std::system(cmd.c_str());
    return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(dir / "stdout.txt"),
            slurp(dir / "stderr.txt")};
  }
  /// Whether the ffmpeg CLI is on PATH (tests that make their input with it skip without it).
  static bool have_ffmpeg() { return std::system("command -v ffmpeg >/dev/null 2>&1") == 0; }
  /// Runs `ffmpeg -v error -y ARGS` in dir; its exit status as std::system gives it.
  int ffmpeg(const std::string& args) {
    return std::system(("cd '" + dir.string() + "' && ffmpeg -v error -y " + args).c_str());
  }
  std::size_t lines(const fs::path& p) {
    std::ifstream in(p);
    std::string l;
    std::size_t n = 0;
    while (std::getline(in, l)) ++n;
    return n;
  }

 private:
  std::string prefix_;
};

}  // namespace irnuc::test
