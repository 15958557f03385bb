// SPDX-License-Identifier: Apache-2.0
// Mistakes the input and output paths reveal up front are refused before a frame is corrected:
// a raw file whose size is no multiple of the frame size, a single image for many frames, and
// --width/--height that contradict a self-describing file.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_fixture.hpp"

namespace fs = std::filesystem;
using irnuc::test::CliRun;

namespace {

class EarlyChecks : public irnuc::test::CliFixture {
 protected:
  // Nothing of the run may be left: no output, no stats, no state.
  void expect_nothing_written() {
    for (const char* f : {"out.npy", "stats.csv", "s.irnuc", "one.png"})
      EXPECT_FALSE(fs::exists(dir / f)) << f;
  }
};

}  // namespace

TEST_F(EarlyChecks, RawSizeNoMultipleOfTheFrameIsRefusedAtOpen) {
  ASSERT_EQ(run("simulate --size 32x24 --frames 30 -o in.u16 --truth t.npy").status, 0);
  // 30 * 32 * 24 * 2 bytes is no multiple of a 33-wide frame: known from the file size alone.
  CliRun r =
      run("correct in.u16 --width 33 --height 24 -o out.npy --stats stats.csv "
          "--state-out s.irnuc");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("in.u16"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("check width, height, type and headers"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no whole number of frames, refused before reading any"), std::string::npos)
      << r.err;
  // Refused before the run: no frame was corrected, so no progress or summary line.
  EXPECT_EQ(r.err.find("frames 32x24"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("Mpix/s"), std::string::npos) << r.err;
  expect_nothing_written();
  EXPECT_EQ(run("correct in.u16 --width 32 --height 24 -o out.npy").status, 0);
}

TEST_F(EarlyChecks, OneImageFileForManyFramesIsRefusedBeforeStarting) {
  simulate(20);
  CliRun r = run("correct raw.npy -o one.png --stats stats.csv");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("one.png: a .png file holds one frame and the run would write 20: give a "
                       "folder path ending in '/' (e.g. one/)"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("frame 1"), std::string::npos) << "found before frame 1: " << r.err;
  expect_nothing_written();
  // Frames before the range are learnt, not written: one frame out is fine.
  r = run("correct raw.npy -o one.png --frames 19:20");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "one.png"));
  r = run("convert raw.npy -o two.pgm");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("two.pgm: a .pgm file holds one frame and the run would write 20"),
            std::string::npos)
      << r.err;
}

// A self-describing file states its shape; --width that contradicts it is refused, not ignored
// (the user believes something of the file that is not so). The same width is harmless.
TEST_F(EarlyChecks, RawShapeFlagsContradictingTheFileAreRefused) {
  simulate(10);
  CliRun r = run("correct raw.npy --width 161 -o out.npy");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("raw.npy: --width 161 contradicts the file: it is npy of 32x24 frames"),
            std::string::npos)
      << r.err;
  expect_nothing_written();
  EXPECT_EQ(run("correct raw.npy --width 32 --height 24 -o out.npy").status, 0);
#ifdef IRNUC_HAVE_VIDEO
  ASSERT_EQ(run("convert raw.npy --out-dtype u8 -o v.mkv --codec ffv1").status, 0);
  r = run("correct v.mkv --width 161 --height 120 -o o.npy");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("v.mkv: --width 161 --height 120 contradicts the file"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("of 32x24 frames"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "o.npy"));
#endif
}
