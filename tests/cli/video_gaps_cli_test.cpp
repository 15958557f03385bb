// SPDX-License-Identifier: Apache-2.0
// Frames missing between two video timestamps through the CLI: exit 2 naming the file and the
// frame with no output left, or with --allow-gaps one warning and every frame there is.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_fixture.hpp"
#include "irnuc/io.hpp"
#ifdef IRNUC_HAVE_VIDEO
#include "io/av_test_video.hpp"
#include "irnuc/video.hpp"
#endif

namespace fs = std::filesystem;
using namespace irnuc;
using irnuc::test::CliRun;

#ifdef IRNUC_HAVE_VIDEO

namespace {

class GapsCli : public irnuc::test::CliFixture {
 protected:
  GapsCli() : CliFixture("gaps_cli") {}
  void SetUp() override {
    CliFixture::SetUp();
    enable_video();
    // 30 frames, the last 20 shifted by 18 periods: 0.6 s missing before frame 10.
    avtest::write_ffv1_mkv((dir / "gap.mkv").string(), 32, 24, 30, avtest::timestamps(30, 10, 18));
  }
  // The files in dir besides the input and the captured streams.
  std::vector<std::string> outputs() {
    std::vector<std::string> v;
    for (auto& e : fs::directory_iterator(dir)) {
      const std::string n = e.path().filename().string();
      if (n != "stdout.txt" && n != "stderr.txt" && n != "gap.mkv") v.push_back(n);
    }
    return v;
  }
  std::int64_t frames_of(const std::string& name) {
    auto r = open_sequence((dir / name).string());
    AnyConstView v;
    std::int64_t n = 0;
    while (r->next(v)) ++n;
    return n;
  }
  static std::size_t count(const std::string& s, const std::string& part) {
    std::size_t n = 0;
    for (auto p = s.find(part); p != std::string::npos; p = s.find(part, p + 1)) ++n;
    return n;
  }
};

}  // namespace

TEST_F(GapsCli, EveryReadingCommandRefusesAGapWithExitTwoAndNoOutput) {
  for (const std::string cmd :
       {"correct gap.mkv -o out.npy --stats s.csv --meta m.json", "convert gap.mkv -o out.npy",
        "info gap.mkv", "evaluate --test gap.mkv --csv e.csv",
        "compare gap.mkv --methods kalman --csv c.csv", "badpixels gap.mkv -o bad.npy"}) {
    CliRun r = run(cmd);
    EXPECT_EQ(r.status, 2) << cmd << "\n" << r.err;
    for (const char* part : {"gap.mkv", "frame 10", "0.600 s", "missing", "--allow-gaps"})
      EXPECT_NE(r.err.find(part), std::string::npos)
          << cmd << ": '" << part << "' not in " << r.err;
    EXPECT_TRUE(outputs().empty()) << cmd << " left " << outputs().front();
  }
}

TEST_F(GapsCli, AllowGapsWarnsOnceAndKeepsEveryFrame) {
  CliRun r = run("correct gap.mkv -o out.npy --allow-gaps");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(count(r.err, "warning"), 1u) << r.err;
  for (const char* part : {"irnuc: warning: ", "gap.mkv", "1 gap", "0.600 s", "frame 10"})
    EXPECT_NE(r.err.find(part), std::string::npos) << "'" << part << "' not in " << r.err;
  EXPECT_EQ(frames_of("out.npy"), 30);
  // --quiet silences notes, not this warning.
  r = run("--quiet convert gap.mkv -o conv.npy --allow-gaps");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(count(r.err, "warning"), 1u) << r.err;
  EXPECT_EQ(frames_of("conv.npy"), 30);
  r = run("info gap.mkv --allow-gaps");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("frames:  30"), std::string::npos) << r.out;
  for (const std::string cmd :
       {"evaluate --test gap.mkv --allow-gaps", "compare gap.mkv --methods kalman --allow-gaps"}) {
    r = run(cmd);
    EXPECT_EQ(r.status, 0) << cmd << "\n" << r.err;
    EXPECT_NE(r.err.find("1 gap"), std::string::npos) << cmd << "\n" << r.err;
  }
}

TEST_F(GapsCli, BatchAndCalibrateTakeTheFlag) {
  for (const char* cmd : {"batch", "calibrate", "simulate", "report", "badpixels"}) {
    CliRun r = run(std::string(cmd) + " --help");
    EXPECT_NE(r.out.find("--allow-gaps"), std::string::npos) << cmd;
  }
}

#endif  // IRNUC_HAVE_VIDEO
