// SPDX-License-Identifier: Apache-2.0
// Video through irnuc::video (FFmpeg): FFV1 and H.264 round trips, colour and 16-bit sources made
// with the ffmpeg CLI, cut and corrupt files, the display stretch, refused output extensions,
// the real Lynred video; without IRNUC_WITH_VIDEO, the error that says so.
#include <cmath>
#include <cstdlib>
#include <numeric>

#include "io_test_util.hpp"
#ifdef IRNUC_HAVE_VIDEO
#include "irnuc/video.hpp"
#endif

using namespace irnuc;
using namespace iotest;

namespace {

constexpr int W = 64, H = 48;

template <class T>
std::vector<std::vector<T>> read_all(const std::string& path, SequenceInfo* info = nullptr) {
  auto r = open_sequence(path);
  if (info) *info = r->info();
  std::vector<std::vector<T>> frames;
  AnyConstView v;
  while (r->next(v)) {
    EXPECT_EQ(v.type, pixel_type_of<T>());
    frames.push_back(frame_values<T>(v));
  }
  return frames;
}

}  // namespace

TEST(VideoOut, UnknownExtensionIsRefusedAndLeavesNothing) {
  const std::string d = scratch();
  for (const char* name : {"/out.xyz", "/out.avi", "/out.jpg", "/noext", "/out.pnm"}) {
    const std::string p = d + name;
    expect_error<InvalidArgument>([&] { create_sequence(p, W, H, PixelType::u16); },
                                  {p, ".npy", ".raw", ".mp4"});
  }
  expect_error<InvalidArgument>([&] { create_sequence(d + "/x.xyz", W, H, PixelType::u16); },
                                {"unknown output extension '.xyz'"});
  EXPECT_TRUE(list_dir(d).empty());
  // The raw extensions stay raw.
  for (const auto& ext : raw_write_extensions()) {
    auto w = create_sequence(d + "/r" + ext, W, H, PixelType::u8);
    const auto f = pattern<std::uint8_t>(W, H, 0);
    w->write(view_of(f, W, H));
    w->commit();
    EXPECT_EQ(read_bytes(d + "/r" + ext).size(), static_cast<std::size_t>(W * H)) << ext;
  }
}

TEST(VideoOut, DisplayAndCodecOnlyWhereTheyApply) {
  const std::string d = scratch();
  RawHints h;
  h.display = parse_display("auto");
  expect_error<InvalidArgument>([&] { create_sequence(d + "/a.npy", W, H, PixelType::u16, h); },
                                {"a.npy", "display"});
  expect_error<InvalidArgument>([&] { create_sequence(d + "/a.raw", W, H, PixelType::u16, h); },
                                {"a.raw", "display"});
  expect_error<InvalidArgument>([&] { create_sequence(d + "/a.tif", W, H, PixelType::f32, h); },
                                {"a.tif", "float32"});
  RawHints c;
  c.codec = "ffv1";
  expect_error<InvalidArgument>([&] { create_sequence(d + "/a.npy", W, H, PixelType::u16, c); },
                                {"a.npy", "codec"});
  EXPECT_TRUE(list_dir(d).empty());
  for (const char* bad : {"fixed:5:5", "fixed:1", "agc", "fixed:a:b", "fixed:0:nan"})
    expect_error<InvalidArgument>([&] { parse_display(bad); }, {bad});
  EXPECT_EQ(parse_display("fixed:-2.5:1e3").mode, DisplayStretch::Mode::fixed);
  EXPECT_EQ(parse_display("fixed:-2.5:1e3").hi, 1000.0);
}

TEST(VideoOut, FixedDisplayOnPngAndTiff) {
  const std::string d = scratch();
  RawHints h;
  h.display = parse_display("fixed:1000:2000");
  std::vector<float> f(W * H);
  for (int i = 0; i < W * H; ++i) f[i] = 900.0f + static_cast<float>(i % 13) * 100.0f;  // 900..2100
  for (const char* name : {"/a.png", "/a.tif"}) {
    auto w = create_sequence(d + name, W, H, PixelType::u8, h);
    w->write(view_of(f, W, H));
    w->commit();
    const auto v = read_all<std::uint8_t>(d + name).at(0);
    for (int i = 0; i < W * H; ++i) {
      const double want = std::clamp((f[i] - 1000.0) / 1000.0 * 255.0, 0.0, 255.0);
      ASSERT_NEAR(v[i], want, 0.51) << name << " " << i;
    }
  }
}

#ifdef IRNUC_HAVE_VIDEO

namespace {

struct EnableVideo : ::testing::Environment {
  void SetUp() override { enable_video(); }
};
const auto* const g_env = ::testing::AddGlobalTestEnvironment(new EnableVideo);

bool have_ffmpeg() { return std::system("command -v ffmpeg >/dev/null 2>&1") == 0; }

void run_ffmpeg(const std::string& args) {
  ASSERT_EQ(std::system(("ffmpeg -v error -y " + args).c_str()), 0) << args;
}

}  // namespace

TEST(Video, Ffv1SixteenBitRoundTripIsBitExact) {
  const std::string p = scratch() + "/a.mkv";
  RawHints h;
  h.codec = "ffv1";
  std::vector<std::vector<std::uint16_t>> in;
  {
    auto w = create_sequence(p, W, H, PixelType::u16, h);
    for (int k = 0; k < 7; ++k) {
      in.push_back(pattern<std::uint16_t>(W, H, k));
      in.back()[0] = 65535;
      in.back()[1] = 0;
      w->write(view_of(in.back(), W, H));
    }
    EXPECT_FALSE(fs::exists(p));  // still a temporary
    w->commit();
  }
  SequenceInfo info;
  const auto out = read_all<std::uint16_t>(p, &info);
  EXPECT_EQ(info.width, W);
  EXPECT_EQ(info.height, H);
  EXPECT_EQ(info.type, PixelType::u16);
  EXPECT_EQ(info.format.rfind("video:matroska", 0), 0u) << info.format;
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t k = 0; k < in.size(); ++k) EXPECT_EQ(out[k], in[k]) << "frame " << k;
}

TEST(Video, Ffv1EightBitAndFloatInput) {
  const std::string d = scratch();
  RawHints h;
  h.codec = "ffv1";
  const auto f8 = pattern<std::uint8_t>(W, H, 3);
  {
    auto w = create_sequence(d + "/b.mkv", W, H, PixelType::u8, h);
    w->write(view_of(f8, W, H));
    w->commit();
  }
  EXPECT_EQ(read_all<std::uint8_t>(d + "/b.mkv").at(0), f8);
  // float frames round and clamp into 16 bits (no stretch by default for FFV1).
  std::vector<float> ff(W * H, 1234.4f);
  ff[0] = -5.0f;
  ff[1] = 70000.0f;
  {
    auto w = create_sequence(d + "/c.mkv", W, H, PixelType::f32, h);
    w->write(view_of(ff, W, H));
    w->commit();
  }
  const auto back = read_all<std::uint16_t>(d + "/c.mkv").at(0);
  EXPECT_EQ(back[0], 0);
  EXPECT_EQ(back[1], 65535);
  EXPECT_EQ(back[2], 1234);
}

TEST(Video, H264EightBitRoundTripHasSmallError) {
  const std::string d = scratch();
  for (const char* codec : {"", "mpeg4"}) {
    const std::string p = d + "/s" + codec + ".mp4";
    RawHints h;
    h.codec = codec;
    h.display = parse_display("none");
    std::vector<std::vector<std::uint8_t>> in;
    auto w = create_sequence(p, W, H, PixelType::u8, h);
    for (int k = 0; k < 12; ++k) {
      std::vector<std::uint8_t> f(W * H);
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
          f[y * W + x] = static_cast<std::uint8_t>(128 + 60 * std::sin(x / 9.0 + k / 5.0) +
                                                   50 * std::cos(y / 7.0));
      in.push_back(f);
      w->write(view_of(f, W, H));
    }
    w->commit();
    SequenceInfo info;
    const auto out = read_all<std::uint8_t>(p, &info);
    EXPECT_EQ(info.frames, 12) << codec;
    EXPECT_EQ(info.type, PixelType::u8);
    ASSERT_EQ(out.size(), in.size());
    double err = 0;
    int worst = 0;
    for (std::size_t k = 0; k < in.size(); ++k)
      for (int i = 0; i < W * H; ++i) {
        const int e = std::abs(int(out[k][i]) - int(in[k][i]));
        err += e;
        worst = std::max(worst, e);
      }
    err /= static_cast<double>(in.size()) * W * H;
    EXPECT_LT(err, 1.5) << codec;
    EXPECT_LE(worst, 12) << codec;
  }
}

TEST(Video, AutoDisplayStretchesSixteenBitToFullRange) {
  const std::string p = scratch() + "/agc.mp4";
  auto w = create_sequence(p, W, H, PixelType::u16);  // H.264, display auto by default
  std::vector<std::uint16_t> f(W * H);
  for (int k = 0; k < 20; ++k) {
    for (int i = 0; i < W * H; ++i) f[i] = static_cast<std::uint16_t>(3000 + (i * 7 + k) % 400);
    w->write(view_of(f, W, H));
  }
  w->commit();
  const auto out = read_all<std::uint8_t>(p);
  ASSERT_EQ(out.size(), 20u);
  const auto [lo, hi] = std::minmax_element(out.back().begin(), out.back().end());
  EXPECT_LE(*lo, 10);  // 3000..3399 DN spread over 0..255, not clamped to 255
  EXPECT_GE(*hi, 245);
}

TEST(Video, OddSizeH264AndMpeg4Refusal) {
  const std::string d = scratch();
  const auto f = pattern<std::uint8_t>(33, 17, 0);
  auto w = create_sequence(d + "/odd.mp4", 33, 17, PixelType::u8);
  w->write(view_of(f, 33, 17));
  w->write(view_of(f, 33, 17));
  w->commit();
  SequenceInfo info;
  EXPECT_EQ(read_all<std::uint8_t>(d + "/odd.mp4", &info).size(), 2u);
  EXPECT_EQ(info.width, 33);
  RawHints h;
  h.codec = "mpeg4";
  expect_error<InvalidArgument>([&] { create_sequence(d + "/odd4.mp4", 33, 17, PixelType::u8, h); },
                                {"odd4.mp4", "even"});
  h.codec = "ffv1";
  expect_error<InvalidArgument>([&] { create_sequence(d + "/f.mp4", 32, 16, PixelType::u8, h); },
                                {"f.mp4", ".mkv"});
  h.codec = "vp9";
  expect_error<InvalidArgument>([&] { create_sequence(d + "/v.mkv", 32, 16, PixelType::u8, h); },
                                {"v.mkv", "vp9"});
}

TEST(Video, AbandonedWriterLeavesNothing) {
  const std::string d = scratch();
  {
    auto w = create_sequence(d + "/gone.mp4", W, H, PixelType::u8);
    const auto f = pattern<std::uint8_t>(W, H, 0);
    w->write(view_of(f, W, H));
  }
  {
    auto w = create_sequence(d + "/empty.mkv", W, H, PixelType::u8);
    expect_error<InvalidArgument>([&] { w->commit(); }, {"empty.mkv", "no frame"});
  }
  EXPECT_TRUE(list_dir(d).empty());
}

TEST(Video, ColourAndDeepSourcesFromTheFfmpegCli) {
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg is not installed";
  const std::string d = scratch();
  run_ffmpeg("-f lavfi -i testsrc=size=64x48:rate=10 -frames:v 12 '" + d + "/c.mp4'");
  SequenceInfo info;
  const auto c = read_all<std::uint8_t>(d + "/c.mp4", &info);
  EXPECT_EQ(info.frames, 12);
  EXPECT_EQ(info.width, 64);
  ASSERT_EQ(c.size(), 12u);
  const auto [lo, hi] = std::minmax_element(c[0].begin(), c[0].end());
  EXPECT_GT(*hi - *lo, 100);  // the colour bars became gray levels
  // RGB through libswscale: pure red becomes its luma.
  run_ffmpeg("-f lavfi -i color=c=red:size=32x16:rate=10 -frames:v 3 -c:v ffv1 -pix_fmt rgb24 '" +
             d + "/red.mkv'");
  const auto red = read_all<std::uint8_t>(d + "/red.mkv");
  ASSERT_EQ(red.size(), 3u);
  for (auto v : red[0]) ASSERT_NEAR(v, 0.299 * 255, 8.0);
  // More than 8 bits per sample: read as u16, values as stored.
  run_ffmpeg("-f lavfi -i testsrc=size=32x16:rate=10 -frames:v 4 -c:v ffv1 -pix_fmt gray16le '" +
             d + "/g16.mkv'");
  run_ffmpeg("-i '" + d + "/g16.mkv' -f rawvideo -pix_fmt gray16le '" + d + "/g16.raw'");
  const auto g = read_all<std::uint16_t>(d + "/g16.mkv", &info);
  EXPECT_EQ(info.type, PixelType::u16);
  ASSERT_EQ(g.size(), 4u);
  const auto raw = read_bytes(d + "/g16.raw");
  ASSERT_EQ(raw.size(), 4u * 32 * 16 * 2);
  std::vector<std::uint16_t> first(32 * 16);
  std::memcpy(first.data(), raw.data(), first.size() * 2);
  EXPECT_EQ(g[0], first);
}

TEST(Video, CutAndCorruptFilesAreDataErrors) {
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg is not installed";
  const std::string d = scratch();
  run_ffmpeg("-f lavfi -i testsrc=size=64x48:rate=10 -frames:v 30 -c:v mpeg4 -g 100 '" + d +
             "/v.avi'");
  const auto bytes = read_bytes(d + "/v.avi");
  auto drain = [](const std::string& p) {
    auto r = open_sequence(p);
    AnyConstView v;
    while (r->next(v)) {
    }
  };
  // Cut in half: the AVI header promises 30 frames.
  write_bytes(d + "/cut.avi", {bytes.begin(), bytes.begin() + bytes.size() / 2});
  expect_error<DataError>([&] { drain(d + "/cut.avi"); }, {d + "/cut.avi", "frame"});
  // Garbage in the middle of the stream.
  auto bad = bytes;
  for (std::size_t i = bad.size() / 2; i < bad.size() / 2 + 2000; ++i)
    bad[i] = static_cast<unsigned char>(i * 2654435761u >> 13);
  write_bytes(d + "/bad.avi", bad);
  expect_error<DataError>([&] { drain(d + "/bad.avi"); }, {d + "/bad.avi", "frame"});
  // Not a video at all, and a Matroska cut short (no frame count: its stated duration).
  write_bytes(d + "/junk.mkv", std::vector<unsigned char>(5000, 0x5a));
  expect_error<DataError>([&] { open_sequence(d + "/junk.mkv"); }, {d + "/junk.mkv", "video"});
  {
    RawHints h;
    h.codec = "ffv1";
    auto w = create_sequence(d + "/whole.mkv", W, H, PixelType::u16, h);
    for (int k = 0; k < 20; ++k) {
      const auto f = pattern<std::uint16_t>(W, H, k);
      w->write(view_of(f, W, H));
    }
    w->commit();
  }
  const auto mkv = read_bytes(d + "/whole.mkv");
  write_bytes(d + "/cut.mkv", {mkv.begin(), mkv.begin() + mkv.size() * 2 / 3});
  expect_error<DataError>([&] { drain(d + "/cut.mkv"); }, {d + "/cut.mkv", "truncated"});
  // A missing file is an IoError.
  EXPECT_THROW(open_sequence(d + "/missing.mp4"), IoError);
}

TEST(Video, LynredCarVideoReadDirectly) {
  const std::string data = shared_data();
  if (data.empty()) GTEST_SKIP() << "no shared data at " << IRNUC_SHARED_DATA;
  const std::string p = data + "/lynred/car_origin_1.avi";
  if (!fs::exists(p)) GTEST_SKIP() << p << " is absent";
  auto r = open_sequence(p);
  EXPECT_EQ(r->info().width, 640);
  EXPECT_EQ(r->info().height, 480);
  EXPECT_EQ(r->info().frames, 600);
  EXPECT_EQ(r->info().type, PixelType::u8);  // MPEG-4 part 2, yuv420p
  AnyConstView v;
  double mean_first = 0;
  while (r->next(v))
    if (r->index() == 1) {
      const auto f = frame_values<std::uint8_t>(v);
      mean_first = std::accumulate(f.begin(), f.end(), 0.0) / static_cast<double>(f.size());
    }
  EXPECT_EQ(r->index(), 600);
  EXPECT_GT(mean_first, 40);
  EXPECT_LT(mean_first, 220);
}

#else

TEST(Video, BuiltWithoutVideoSaysSo) {
  const std::string d = scratch();
  write_bytes(d + "/a.mp4", std::vector<unsigned char>(100, 0));
  expect_error<InvalidArgument>([&] { open_sequence(d + "/a.mp4"); },
                                {"a.mp4", "built without video support (IRNUC_WITH_VIDEO)"});
  expect_error<InvalidArgument>([&] { create_sequence(d + "/b.mkv", W, H, PixelType::u8); },
                                {"b.mkv", "built without video support (IRNUC_WITH_VIDEO)"});
  EXPECT_FALSE(video_enabled());
}

#endif
