// SPDX-License-Identifier: Apache-2.0
// PNG and PGM: frame folders, hand-made files of every colour type, PGM dialects, rejections.
#include "io_test_util.hpp"

using namespace irnuc;
using namespace iotest;

namespace {

constexpr int W = 13, H = 7, N = 3;

std::vector<std::uint16_t> widen(const std::vector<std::uint8_t>& v) {
  return {v.begin(), v.end()};
}

std::vector<unsigned char> pgm_bytes(const std::string& header,
                                     const std::vector<unsigned char>& raster) {
  std::vector<unsigned char> out;
  append(out, header);
  out.insert(out.end(), raster.begin(), raster.end());
  return out;
}

}  // namespace

TEST(PngFolder, RoundTripU8AndU16) {
  const std::string dir = scratch();
  write_pattern<std::uint8_t>(dir + "/u8/", W, H, N);
  EXPECT_EQ(list_dir(dir + "/u8"),
            (std::vector<std::string>{"frame_000000.png", "frame_000001.png", "frame_000002.png"}));
  expect_pattern<std::uint8_t>(dir + "/u8", W, H, N, {}, "png-dir");
  write_pattern<std::uint16_t>(dir + "/u16/", W, H, N);
  expect_pattern<std::uint16_t>(dir + "/u16/", W, H, N, {}, "png-dir");
  EXPECT_EQ(list_dir(dir), (std::vector<std::string>{"u16", "u8"}));  // no temporaries
}

TEST(PgmFolder, RoundTripU8AndU16AsBinaryPgm) {
  const std::string dir = scratch();
  write_pattern<std::uint16_t>(dir + "/out.pgm/", W, H, N);
  EXPECT_EQ(list_dir(dir + "/out.pgm"),
            (std::vector<std::string>{"frame_000000.pgm", "frame_000001.pgm", "frame_000002.pgm"}));
  const auto b = read_bytes(dir + "/out.pgm/frame_000001.pgm");
  const std::string head = "P5\n13 7\n65535\n";
  ASSERT_GT(b.size(), head.size() + 2);
  EXPECT_EQ(std::string(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(head.size())), head);
  const std::uint16_t v0 = pattern_value<std::uint16_t>(0, 0, 1);
  EXPECT_EQ(b[head.size()], v0 >> 8);  // Netpbm: most significant byte first
  EXPECT_EQ(b[head.size() + 1], v0 & 0xff);
  expect_pattern<std::uint16_t>(dir + "/out.pgm", W, H, N, {}, "pgm-dir");
  write_pattern<std::uint8_t>(dir + "/eight.PGM/", W, H, N);
  expect_pattern<std::uint8_t>(dir + "/eight.PGM", W, H, N, {}, "pgm-dir");
}

TEST(Pgm, ReadsP5AndP2WithComments) {
  const std::string dir = scratch();
  const auto v8 = pattern<std::uint8_t>(W, H, 0);
  write_bytes(dir + "/a.pgm", pgm_bytes("P5\n# a comment\n13 7 # size\n255\n", le_bytes(v8)));
  expect_pattern<std::uint8_t>(dir + "/a.pgm", W, H, 1, {}, "pgm");
  std::vector<unsigned char> be;
  for (std::uint16_t s : pattern<std::uint16_t>(W, H, 0)) put(be, s, 2, true);
  write_bytes(dir + "/b.pgm", pgm_bytes("P5 13\t7\r\n65535\n", be));
  expect_pattern<std::uint16_t>(dir + "/b.pgm", W, H, 1);
  // Plain (ASCII) PGM: 8-bit and 16-bit by maxval.
  for (int maxval : {255, 65535}) {
    std::string text = "P2\n# plain\n13 7\n" + std::to_string(maxval) + "\n";
    for (int y = 0; y < H; ++y) {
      for (int x = 0; x < W; ++x)
        text += std::to_string(maxval == 255 ? pattern_value<std::uint8_t>(x, y, 0)
                                             : pattern_value<std::uint16_t>(x, y, 0)) +
                " ";
      text += "\n";
    }
    const std::string p = dir + "/plain" + std::to_string(maxval) + ".pgm";
    write_bytes(p, pgm_bytes(text, {}));
    if (maxval == 255)
      expect_pattern<std::uint8_t>(p, W, H, 1);
    else
      expect_pattern<std::uint16_t>(p, W, H, 1);
  }
}

TEST(Pgm, RejectsCorruptAndTruncated) {
  const std::string dir = scratch();
  write_bytes(dir + "/t.pgm", pgm_bytes("P5\n13 7\n255\n", std::vector<unsigned char>(50, 1)));
  expect_error<DataError>([&] { open_sequence(dir + "/t.pgm"); },
                          {dir + "/t.pgm", "frame 0", "truncated", "expected 91 bytes", "got 50"});
  write_bytes(dir + "/p.pgm", pgm_bytes("P2\n2 2\n255\n1 2 3", {}));
  expect_error<DataError>([&] { read_image(dir + "/p.pgm"); },
                          {dir + "/p.pgm", "expected 4 samples, got 3"});
  write_bytes(dir + "/m.pgm", pgm_bytes("P2\n2 1\n100\n1 200", {}));
  expect_error<DataError>([&] { read_image(dir + "/m.pgm"); }, {"exceeds maxval"});
  write_bytes(dir + "/c.pgm", pgm_bytes("P6\n2 2\n255\n", std::vector<unsigned char>(12, 0)));
  expect_error<DataError>([&] { read_image(dir + "/c.pgm"); }, {dir + "/c.pgm", "P6"});
  write_bytes(dir + "/x.pgm", pgm_bytes("P5\nwide 7\n255\n", {}));
  expect_error<DataError>([&] { read_image(dir + "/x.pgm"); }, {"width"});
  write_bytes(dir + "/z.pgm", pgm_bytes("P5\n2 2\n70000\n", std::vector<unsigned char>(8, 0)));
  expect_error<DataError>([&] { read_image(dir + "/z.pgm"); }, {"maxval 70000"});
}

TEST(Png, GrayOfEveryDepthAndColourType) {
  const std::string dir = scratch();
  const auto g8 = pattern<std::uint8_t>(W, H, 0);
  const auto g16 = pattern<std::uint16_t>(W, H, 0);
  write_bytes(dir + "/g8.png", make_png(W, H, 0, 8, widen(g8)));
  expect_pattern<std::uint8_t>(dir + "/g8.png", W, H, 1, {}, "png");
  write_bytes(dir + "/g16.png", make_png(W, H, 0, 16, g16));
  expect_pattern<std::uint16_t>(dir + "/g16.png", W, H, 1);

  // Gray stored as RGB / RGBA / gray+alpha keeps the exact values.
  std::vector<std::uint16_t> rgb, rgba16, ga;
  for (std::size_t i = 0; i < g8.size(); ++i) {
    rgb.insert(rgb.end(), {g8[i], g8[i], g8[i]});
    rgba16.insert(rgba16.end(), {g16[i], g16[i], g16[i], 1234});
    ga.insert(ga.end(), {g8[i], 77});
  }
  write_bytes(dir + "/rgb.png", make_png(W, H, 2, 8, rgb));
  expect_pattern<std::uint8_t>(dir + "/rgb.png", W, H, 1);
  write_bytes(dir + "/rgba16.png", make_png(W, H, 6, 16, rgba16));
  expect_pattern<std::uint16_t>(dir + "/rgba16.png", W, H, 1);
  write_bytes(dir + "/ga.png", make_png(W, H, 4, 8, ga));
  expect_pattern<std::uint8_t>(dir + "/ga.png", W, H, 1);

  // Adam7-interlaced (odd size, so some passes are partial).
  write_bytes(dir + "/i16.png", make_png(W, H, 0, 16, g16, {}, {}, true));
  expect_pattern<std::uint16_t>(dir + "/i16.png", W, H, 1);
  write_bytes(dir + "/irgb.png", make_png(W, H, 2, 8, rgb, {}, {}, true));
  expect_pattern<std::uint8_t>(dir + "/irgb.png", W, H, 1);

  // Real colour becomes BT.601 luma.
  write_bytes(dir + "/colour.png", make_png(2, 1, 2, 8, {255, 0, 0, 10, 200, 30}));
  const Frame<float> c = read_image(dir + "/colour.png");
  EXPECT_EQ(c(0, 0), 76.0f);   // 0.299·255
  EXPECT_EQ(c(1, 0), 124.0f);  // 0.299·10 + 0.587·200 + 0.114·30 = 123.8

  // Palette (with transparency) expands through the palette.
  std::vector<unsigned char> plte;
  for (int i = 0; i < 4; ++i) plte.insert(plte.end(), 3, static_cast<unsigned char>(i * 60));
  write_bytes(dir + "/pal.png", make_png(4, 1, 3, 8, {3, 2, 1, 0}, plte, {255, 128}));
  const Frame<float> p = read_image(dir + "/pal.png");
  EXPECT_EQ(p(0, 0), 180.0f);
  EXPECT_EQ(p(1, 0), 120.0f);
  EXPECT_EQ(p(3, 0), 0.0f);
}

TEST(PngFolder, NaturalOrderAndSkipsOtherFiles) {
  const std::string dir = scratch();
  for (int k : {10, 2, 1}) {
    std::vector<std::uint16_t> v(static_cast<std::size_t>(W) * H, static_cast<std::uint16_t>(k));
    write_bytes(dir + "/f" + std::to_string(k) + ".png", make_png(W, H, 0, 8, v));
  }
  write_bytes(dir + "/notes.txt", {'h', 'i'});
  write_bytes(dir + "/.hidden.png", {'x'});
  auto in = open_sequence(dir);
  EXPECT_EQ(in->info().frames, 3);
  AnyConstView f;
  const void* buf = nullptr;
  for (int k : {1, 2, 10}) {
    ASSERT_TRUE(in->next(f));
    EXPECT_EQ(f.as<std::uint8_t>()(3, 3), k);
    if (!buf) buf = f.data;
    EXPECT_EQ(f.data, buf);  // one decode buffer for the whole folder
  }
  EXPECT_FALSE(in->next(f));
}

TEST(PngFolder, BadFramesAreNamedByFileAndIndex) {
  const std::string dir = scratch();
  write_pattern<std::uint16_t>(dir + "/seq/", W, H, N);
  const std::string victim = dir + "/seq/frame_000002.png";
  auto b = read_bytes(victim);
  b.resize(b.size() / 2);
  write_bytes(victim, b);
  {
    auto in = open_sequence(dir + "/seq");
    AnyConstView f;
    EXPECT_TRUE(in->next(f));
    EXPECT_TRUE(in->next(f));
    std::string err;
    const std::string spam = capture_stderr(dir + "/stderr.txt", [&] {
      try {
        in->next(f);
      } catch (const DataError& e) {
        err = e.what();
      }
    });
    for (const std::string& part : {victim, std::string("frame 2"), std::string("truncated")})
      EXPECT_NE(err.find(part), std::string::npos) << err;
    EXPECT_EQ(spam, "") << "libpng wrote to stderr";
  }
  write_bytes(victim, {'n', 'o', 'p', 'e', 0, 0, 0, 0, 0, 0});
  {
    auto in = open_sequence(dir + "/seq");
    AnyConstView f;
    in->next(f);
    in->next(f);
    expect_error<DataError>([&] { in->next(f); }, {victim, "frame 2", "not a PNG"});
  }
  write_bytes(victim, make_png(W + 1, H, 0, 16, std::vector<std::uint16_t>((W + 1) * H, 5)));
  {
    auto in = open_sequence(dir + "/seq");
    AnyConstView f;
    in->next(f);
    in->next(f);
    expect_error<DataError>([&] { in->next(f); }, {victim, "frame 2", "14x7", "13x7"});
  }
  // A corrupt chunk CRC is also a data error.
  auto good = make_png(W, H, 0, 8, widen(pattern<std::uint8_t>(W, H, 0)));
  good[30] ^= 0x55;
  write_bytes(dir + "/crc.png", good);
  expect_error<DataError>([&] { read_image(dir + "/crc.png"); }, {dir + "/crc.png"});
}

TEST(PngFolder, EmptyOrMixedFoldersAreRejected) {
  const std::string dir = scratch();
  fs::create_directories(dir + "/empty");
  expect_error<DataError>([&] { open_sequence(dir + "/empty"); }, {dir + "/empty", "no .png"});
  fs::create_directories(dir + "/mixed");
  write_bytes(dir + "/mixed/a.png", make_png(2, 2, 0, 8, {1, 2, 3, 4}));
  write_bytes(dir + "/mixed/b.pgm", pgm_bytes("P5 2 2 255\n", {1, 2, 3, 4}));
  expect_error<DataError>([&] { open_sequence(dir + "/mixed"); }, {"mixed"});
}

TEST(PngFolder, FloatIsRefusedWithAdvice) {
  const std::string dir = scratch();
  expect_error<InvalidArgument>([&] { create_sequence(dir + "/out/", W, H, PixelType::f32); },
                                {dir + "/out/", "float32", "u16"});
  expect_error<InvalidArgument>([&] { create_sequence(dir + "/one.png", W, H, PixelType::f32); },
                                {"u16"});
  EXPECT_TRUE(list_dir(dir).empty());
}

TEST(PngFolder, ReplacesOnlyItsOwnFrameFolders) {
  const std::string dir = scratch();
  write_pattern<std::uint8_t>(dir + "/out/", W, H, 5);
  write_pattern<std::uint8_t>(dir + "/out", W, H, 2);  // an existing folder, no slash
  EXPECT_EQ(list_dir(dir + "/out"),
            (std::vector<std::string>{"frame_000000.png", "frame_000001.png"}));
  EXPECT_EQ(list_dir(dir), std::vector<std::string>{"out"});
  write_bytes(dir + "/out/keep.txt", {'!'});
  expect_error<InvalidArgument>([&] { create_sequence(dir + "/out/", W, H, PixelType::u8); },
                                {"keep.txt"});
  EXPECT_TRUE(fs::exists(dir + "/out/keep.txt"));
  write_bytes(dir + "/file", {'!'});
  expect_error<InvalidArgument>([&] { create_sequence(dir + "/file/", W, H, PixelType::u8); },
                                {"not a folder"});
}

TEST(PngFolder, SymlinkedOutputFolderIsReplacedBehindTheLink) {
  const std::string dir = scratch();
  write_pattern<std::uint8_t>(dir + "/real/", W, H, 4);
  fs::create_directory_symlink("real", dir + "/link");
  write_pattern<std::uint8_t>(dir + "/link/", W, H, 2);
  EXPECT_TRUE(fs::is_symlink(dir + "/link"));
  EXPECT_EQ(list_dir(dir + "/real"),
            (std::vector<std::string>{"frame_000000.png", "frame_000001.png"}));
  EXPECT_EQ(list_dir(dir), (std::vector<std::string>{"link", "real"}));
  expect_pattern<std::uint8_t>(dir + "/link", W, H, 2);
}

TEST(PngFile, SingleImageWriterHoldsOneFrame) {
  const std::string dir = scratch();
  const auto v = pattern<std::uint16_t>(W, H, 0);
  {
    auto out = create_sequence(dir + "/one.png", W, H, PixelType::u16);
    out->write(view_of(v, W, H));
    expect_error<InvalidArgument>([&] { out->write(view_of(v, W, H)); }, {"one frame"});
  }
  EXPECT_TRUE(list_dir(dir).empty());  // the failed writer removed its temporary
  auto out = create_sequence(dir + "/one.png", W, H, PixelType::u16);
  out->write(view_of(v, W, H));
  out->commit();
  const Frame<float> img = read_image(dir + "/one.png");
  ASSERT_EQ(img.width(), W);
  EXPECT_EQ(img(4, 5), static_cast<float>(pattern_value<std::uint16_t>(4, 5, 0)));
  auto pgm = create_sequence(dir + "/one.pgm", W, H, PixelType::u8);
  EXPECT_THROW(pgm->commit(), InvalidArgument);  // no frame
}

TEST(ReadImage, EveryStillFormatAsFloat) {
  const std::string dir = scratch();
  write_pattern<std::uint16_t>(dir + "/s.tif", W, H, 2);
  write_pattern<float>(dir + "/s.npy", W, H, 2);
  write_pattern<std::uint8_t>(dir + "/d.pgm/", W, H, 1);
  const Frame<float> t = read_image(dir + "/s.tif");
  const Frame<float> n = read_image(dir + "/s.npy");
  const Frame<float> g = read_image(dir + "/d.pgm/frame_000000.pgm");
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      EXPECT_EQ(t(x, y), static_cast<float>(pattern_value<std::uint16_t>(x, y, 0)));
      EXPECT_EQ(n(x, y), pattern_value<float>(x, y, 0));
      EXPECT_EQ(g(x, y), static_cast<float>(pattern_value<std::uint8_t>(x, y, 0)));
    }
  expect_error<InvalidArgument>([&] { read_image(dir + "/x.bmp"); }, {"x.bmp", ".bmp"});
  expect_error<InvalidArgument>([&] { read_image(dir + "/d.pgm"); }, {"folder"});
  expect_error<IoError>([&] { read_image(dir + "/missing.png"); }, {"missing.png", "No such file"});
}
