// SPDX-License-Identifier: Apache-2.0
// Video files cut short: y4m (the size shows a partial frame), MPEG-TS (no whole number of
// packets), Matroska (its frames end before the stated duration) are errors naming the file and
// the frame, or with allow_gaps one warning and the frames there are; an MP4 trimmed with an
// edit list is whole.
#ifdef IRNUC_HAVE_VIDEO
#include <cstdlib>
#include <fstream>

#include "av_test_video.hpp"
#include "io_test_util.hpp"
#include "irnuc/video.hpp"

using namespace irnuc;
using namespace iotest;

namespace {

constexpr int W = 32, H = 24, kRate = 30;

class VideoTruncation : public ::testing::Test {
 protected:
  void SetUp() override { enable_video(); }
};

bool have_ffmpeg() { return std::system("command -v ffmpeg >/dev/null 2>&1") == 0; }

void run_ffmpeg(const std::string& args) {
  ASSERT_EQ(std::system(("ffmpeg -v error -y " + args).c_str()), 0) << args;
}

std::size_t count_frames(const std::string& path, RawHints hints,
                         std::vector<std::string>* warnings = nullptr) {
  if (warnings) hints.warn = [warnings](const std::string& m) { warnings->push_back(m); };
  auto r = open_sequence(path, hints);
  std::size_t n = 0;
  AnyConstView v;
  while (r->next(v)) ++n;
  return n;
}

// A gray y4m of n frames with the pattern of avtest::sample.
std::string write_y4m(const std::string& path, int n) {
  std::string s = "YUV4MPEG2 W" + std::to_string(W) + " H" + std::to_string(H) + " F" +
                  std::to_string(kRate) + ":1 Ip A1:1 Cmono\n";
  for (int k = 0; k < n; ++k) {
    s += "FRAME\n";
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) s += static_cast<char>(avtest::sample(x, y, k));
  }
  std::ofstream(path, std::ios::binary) << s;
  return s;
}

void cut(const std::string& from, const std::string& to, std::size_t size) {
  auto b = read_bytes(from);
  ASSERT_LT(size, b.size());
  b.resize(size);
  write_bytes(to, b);
}

// Cuts between 50 % and 92 % of `whole` (frames frames long) is refused, naming the file,
// or read with one warning under allow_gaps.
void expect_cuts_refused(const std::string& whole, const std::string& ext, std::size_t frames) {
  const std::size_t size = read_bytes(whole).size();
  ASSERT_EQ(count_frames(whole, {}), frames);
  for (int pct = 50; pct < 99; pct += 7) {
    const std::size_t n = size * static_cast<std::size_t>(pct) / 100;
    const std::string p = whole.substr(0, whole.rfind('/')) + "/cut" + std::to_string(pct) + ext;
    cut(whole, p, n);
    expect_error<DataError>([&] { count_frames(p, {}); },
                            {p, "frame ", "truncated", "--allow-gaps"});
    RawHints h;
    h.allow_gaps = true;
    std::vector<std::string> warnings;
    const std::size_t got = count_frames(p, h, &warnings);
    EXPECT_LT(got, frames) << p;
    ASSERT_EQ(warnings.size(), 1u) << p;
    EXPECT_NE(warnings[0].find("truncated"), std::string::npos) << warnings[0];
  }
}

}  // namespace

TEST_F(VideoTruncation, Y4mOneByteShortIsAnError) {
  const std::string d = scratch();
  const std::string whole = write_y4m(d + "/whole.y4m", 60);
  EXPECT_EQ(count_frames(d + "/whole.y4m", {}), 60u);
  cut(d + "/whole.y4m", d + "/short.y4m", whole.size() - 1);
  expect_error<DataError>([&] { count_frames(d + "/short.y4m", {}); },
                          {d + "/short.y4m", "frame 59", "partial frame", "--allow-gaps"});
  RawHints h;
  h.allow_gaps = true;
  std::vector<std::string> warnings;
  EXPECT_EQ(count_frames(d + "/short.y4m", h, &warnings), 59u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("short.y4m"), std::string::npos) << warnings[0];
  expect_cuts_refused(d + "/whole.y4m", ".y4m", 60);
}

TEST_F(VideoTruncation, CutMatroskaIsAnError) {
  const std::string p = scratch() + "/whole.mkv";
  avtest::write_ffv1_mkv(p, W, H, kRate, avtest::timestamps(60), 100);
  expect_cuts_refused(p, ".mkv", 60);
}

TEST_F(VideoTruncation, CutMpegTsIsAnError) {
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg is not installed";
  const std::string d = scratch();
  write_y4m(d + "/src.y4m", 60);
  run_ffmpeg("-i " + d + "/src.y4m -c:v mpeg2video -q:v 2 " + d + "/whole.ts");
  expect_cuts_refused(d + "/whole.ts", ".ts", 60);
}

TEST_F(VideoTruncation, Mp4TrimmedWithAnEditListIsWhole) {
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg is not installed";
  const std::string d = scratch();
  write_y4m(d + "/src.y4m", 60);
  // Key frames every 25 frames: a cut at 1.1 s keeps the samples from frame 25 and an edit list
  // that skips 8 of them.
  run_ffmpeg("-i " + d + "/src.y4m -c:v mpeg4 -g 25 -bf 0 -q:v 2 " + d + "/whole.mp4");
  run_ffmpeg("-ss 1.1 -i " + d + "/whole.mp4 -c copy " + d + "/trim.mp4");
  auto r = open_sequence(d + "/trim.mp4", {});
  const std::int64_t announced = r->info().frames;
  std::int64_t n = 0;
  AnyConstView v;
  while (r->next(v)) ++n;
  EXPECT_GT(n, 20);
  EXPECT_LT(n, 35);
  EXPECT_EQ(announced, n);
}

#endif  // IRNUC_HAVE_VIDEO
