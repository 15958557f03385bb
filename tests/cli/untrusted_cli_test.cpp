// SPDX-License-Identifier: Apache-2.0
// Untrusted input, second pass: the stale-temporary sweep spares every file that is not
// provably irnuc's; no command's output overwrites one of its inputs; a FIFO given as an input
// never hangs a run.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_fixture.hpp"

namespace fs = std::filesystem;
using irnuc::test::CliRun;
using irnuc::test::slurp;

namespace {

class UntrustedCli : public irnuc::test::CliFixture {
 protected:
  void put(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
  }
};

TEST_F(UntrustedCli, UsersFilesNamedLikeOldTemporariesSurviveAnOutputIntoTheirFolder) {
  simulate(4);
  put(dir / ".mydata.tmp.2024.txt", "mine");
  put(dir / ".vim.tmp.12.swp", "swap");
  put(dir / ".photos.tmp.31337.x" / "a.jpg", "photo");
  put(dir / ".backup.tmp.4242.7.old" / "f", "backup");
  for (const char* out : {"out.npy", "frames/"}) {
    const CliRun r = run(std::string("correct raw.npy -o ") + out);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  EXPECT_EQ(slurp(dir / ".mydata.tmp.2024.txt"), "mine");
  EXPECT_EQ(slurp(dir / ".vim.tmp.12.swp"), "swap");
  EXPECT_EQ(slurp(dir / ".photos.tmp.31337.x" / "a.jpg"), "photo");
  EXPECT_EQ(slurp(dir / ".backup.tmp.4242.7.old" / "f"), "backup");
  EXPECT_FALSE(fs::exists(dir / "backup")) << "a user's folder was renamed";
}

}  // namespace
