// SPDX-License-Identifier: Apache-2.0
// A full disk, simulated by RLIMIT_FSIZE with SIGXFSZ ignored (writes fail with EFBIG, no root
// or mount needed): exit 2, the message names the output (not its temporary), nothing is left.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "cli_fixture.hpp"

namespace fs = std::filesystem;
using irnuc::test::CliRun;
using irnuc::test::slurp;

namespace {

class FullDiskCli : public irnuc::test::CliFixture {
 protected:
  FullDiskCli() : CliFixture("full_disk_cli") {}
  // `irnuc ARGS` with files limited to `kib` KiB.
  CliRun run_limited(const std::string& args, int kib) {
    const std::string cmd = "cd '" + dir.string() + "' && bash -c \"ulimit -f " +
                            std::to_string(kib) + "; trap '' XFSZ; exec '" IRNUC_CLI "' " + args +
                            "\" </dev/null >stdout.txt 2>stderr.txt";
    const int rc = std::system(cmd.c_str());
    return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(dir / "stdout.txt"),
            slurp(dir / "stderr.txt")};
  }
  // The files in dir but the captured streams and `keep`.
  std::vector<std::string> listing(const std::vector<std::string>& keep = {}) {
    std::vector<std::string> v;
    for (auto& e : fs::directory_iterator(dir)) {
      const std::string n = e.path().filename().string();
      if (n != "stdout.txt" && n != "stderr.txt" &&
          std::find(keep.begin(), keep.end(), n) == keep.end())
        v.push_back(n);
    }
    return v;
  }
};

}  // namespace

TEST_F(FullDiskCli, WriteErrorNamesTheOutputAndLeavesNothing) {
  ASSERT_EQ(run("simulate --size 64x48 --frames 40 --seed 2 -o raw.npy --truth t.npy").status, 0);
  const auto inputs = listing();
  for (const std::string out : {"out.npy", "out.tif", "out.f32"}) {
    CliRun r = run_limited(
        "correct raw.npy --method kalman -o " + out + " --stats s.csv --state-out s.irnuc", 64);
    EXPECT_EQ(r.status, 2) << out << "\n" << r.err;
    EXPECT_NE(r.err.find(out + ": "), std::string::npos) << out << ": " << r.err;
    EXPECT_EQ(r.err.find(".irnuc-tmp."), std::string::npos) << out << ": " << r.err;
    EXPECT_NE(r.err.find("File too large"), std::string::npos) << out << ": " << r.err;
    EXPECT_TRUE(listing(inputs).empty()) << out << " left " << listing(inputs).front();
  }
}

// A sidecar that cannot be written (/dev/full: ENOSPC on every write) fails the run before any
// output is committed: exit 2 naming the sidecar, and neither the sequence nor the other
// sidecars are left.
TEST_F(FullDiskCli, FailingSidecarLeavesNoOutput) {
  ASSERT_EQ(run("simulate --size 32x24 --frames 6 --seed 2 -o raw.npy --truth t.npy").status, 0);
  const auto inputs = listing();
  for (const std::string side :
       {"--stats /dev/full --meta m.json", "--meta /dev/full --stats s.csv"}) {
    CliRun r = run("correct raw.npy --method kalman -o o.npy --state-out s.irnuc " + side);
    EXPECT_EQ(r.status, 2) << side << "\n" << r.err;
    EXPECT_NE(r.err.find("/dev/full"), std::string::npos) << side << ": " << r.err;
    EXPECT_TRUE(listing(inputs).empty()) << side << " left " << listing(inputs).front();
  }
}
