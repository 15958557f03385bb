// SPDX-License-Identifier: Apache-2.0
// Frames missing between two timestamps of a video (a demuxer resyncing past a damaged cluster):
// an error naming the file and the frame, or with allow_gaps one warning and the frames there are.
#ifdef IRNUC_HAVE_VIDEO
#include "av_test_video.hpp"
#include "io_test_util.hpp"
#include "irnuc/video.hpp"

using namespace irnuc;
using namespace iotest;

namespace {

constexpr int W = 32, H = 24, kRate = 30;

class VideoGaps : public ::testing::Test {
 protected:
  void SetUp() override { enable_video(); }
};

// Every frame of `path` read with `hints`; the warnings it gave in `warnings`.
std::vector<std::vector<std::uint8_t>> read_all(const std::string& path, RawHints hints,
                                                std::vector<std::string>* warnings = nullptr) {
  if (warnings) hints.warn = [warnings](const std::string& m) { warnings->push_back(m); };
  auto r = open_sequence(path, hints);
  std::vector<std::vector<std::uint8_t>> frames;
  AnyConstView v;
  while (r->next(v)) frames.push_back(frame_values<std::uint8_t>(v));
  return frames;
}

bool is_frame(const std::vector<std::uint8_t>& f, int k) {
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      if (f[static_cast<std::size_t>(y * W + x)] != avtest::sample(x, y, k)) return false;
  return true;
}

}  // namespace

TEST_F(VideoGaps, TimestampJumpIsAnErrorNamingFileFrameAndTime) {
  // 30 frames, the last 20 moved 18 periods (0.6 s) later: the stated duration covers the last
  // frame, so only the timestamps show the loss.
  const std::string p = scratch() + "/jump.mkv";
  avtest::write_ffv1_mkv(p, W, H, kRate, avtest::timestamps(30, 10, 18));
  expect_error<DataError>([&] { read_all(p, {}); },
                          {p, "frame 10", "missing", "0.600 s", "18 frames", "--allow-gaps"});
}

TEST_F(VideoGaps, AllowGapsReadsEveryFrameWithOneWarning) {
  const std::string p = scratch() + "/two.mkv";
  auto t = avtest::timestamps(30, 10, 18);
  for (int k = 20; k < 30; ++k) t[static_cast<std::size_t>(k)] += 3;  // a second gap, 0.1 s
  avtest::write_ffv1_mkv(p, W, H, kRate, t);
  RawHints h;
  h.allow_gaps = true;
  std::vector<std::string> warnings;
  const auto frames = read_all(p, h, &warnings);
  ASSERT_EQ(frames.size(), 30u);
  for (int k = 0; k < 30; ++k) EXPECT_TRUE(is_frame(frames[static_cast<std::size_t>(k)], k)) << k;
  ASSERT_EQ(warnings.size(), 1u);
  for (const char* part : {"two.mkv", "2 gaps", " 0.70", "frame 10"})
    EXPECT_NE(warnings[0].find(part), std::string::npos) << part << " not in: " << warnings[0];
}

TEST_F(VideoGaps, WarningAlsoWhenReadingStopsEarly) {
  const std::string p = scratch() + "/early.mkv";
  avtest::write_ffv1_mkv(p, W, H, kRate, avtest::timestamps(30, 10, 18));
  RawHints h;
  h.allow_gaps = true;
  std::vector<std::string> warnings;
  h.warn = [&](const std::string& m) { warnings.push_back(m); };
  {
    auto r = open_sequence(p, h);
    AnyConstView v;
    for (int k = 0; k < 15; ++k) ASSERT_TRUE(r->next(v));
  }
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("1 gap"), std::string::npos) << warnings[0];
}

TEST_F(VideoGaps, DamagedClusterTheDemuxerSkipsIsAnError) {
  // Clusters of ~0.1 s; zeros over a stretch in the middle: libavformat resyncs at the next
  // cluster and returns the frames after it, the last one included, without an error.
  const std::string d = scratch();
  avtest::write_ffv1_mkv(d + "/whole.mkv", W, H, kRate, avtest::timestamps(30), 100);
  auto bytes = read_bytes(d + "/whole.mkv");
  for (std::size_t i = bytes.size() * 3 / 10; i < bytes.size() * 6 / 10; ++i) bytes[i] = 0;
  write_bytes(d + "/damaged.mkv", bytes);
  expect_error<DataError>([&] { read_all(d + "/damaged.mkv", {}); },
                          {d + "/damaged.mkv", "frame ", "missing"});
  RawHints h;
  h.allow_gaps = true;
  std::vector<std::string> warnings;
  const auto frames = read_all(d + "/damaged.mkv", h, &warnings);
  EXPECT_GT(frames.size(), 5u);
  EXPECT_LT(frames.size(), 25u);
  EXPECT_TRUE(is_frame(frames.back(), 29));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("1 gap"), std::string::npos) << warnings[0];
}

TEST_F(VideoGaps, JitterWithinHalfAPeriodIsNoGap) {
  // Timestamps in 1/300 s, 10 ticks a frame, each off by up to 2 ticks: steps of 6..14 ticks.
  const std::string p = scratch() + "/steady.mkv";
  std::vector<std::int64_t> t;
  for (int k = 0; k < 20; ++k) t.push_back(10 * k + (k % 3 == 1 ? 2 : k % 3 == 2 ? -2 : 0));
  avtest::write_ffv1_mkv(p, W, H, kRate, t, 100, 300);
  std::vector<std::string> warnings;
  RawHints h;
  h.allow_gaps = true;
  EXPECT_EQ(read_all(p, {}).size(), 20u);
  EXPECT_EQ(read_all(p, h, &warnings).size(), 20u);
  EXPECT_TRUE(warnings.empty());
}

#endif  // IRNUC_HAVE_VIDEO
