// SPDX-License-Identifier: Apache-2.0
// npy sequences and calibration files: round trips, header dialects, rejections, zero copy.
#include "io_test_util.hpp"
#include "irnuc/two_point.hpp"

using namespace irnuc;
using namespace iotest;

namespace {

constexpr int W = 13, H = 7, N = 3;

/// An npy file as NumPy would write it (header padded to 64 bytes), from a dict literal.
std::vector<unsigned char> npy_bytes(const std::string& dict,
                                     const std::vector<unsigned char>& data, int major = 1) {
  const std::size_t prefix = major == 1 ? 10 : 12;
  std::string hdr = dict;
  while ((prefix + hdr.size() + 1) % 64) hdr += ' ';
  hdr += '\n';
  std::vector<unsigned char> out = {
      0x93, 'N', 'U', 'M', 'P', 'Y', static_cast<unsigned char>(major), 0};
  put(out, hdr.size(), major == 1 ? 2 : 4, false);
  append(out, hdr);
  out.insert(out.end(), data.begin(), data.end());
  return out;
}

std::string header_text(const std::string& path) {
  const auto b = read_bytes(path);
  const std::size_t len = b[8] | (b[9] << 8);
  return std::string(b.begin() + 10, b.begin() + 10 + static_cast<std::ptrdiff_t>(len));
}

template <class T>
void npy_round_trip(bool big, const std::string& descr) {
  const std::string dir = scratch();
  const std::string path = dir + "/seq.npy";
  write_pattern<T>(path, W, H, N, RawHints{0, 0, PixelType::u8, big});
  const std::string hdr = header_text(path);
  EXPECT_NE(hdr.find("'descr': '" + descr + "'"), std::string::npos) << hdr;
  EXPECT_NE(hdr.find("'shape': (3, 7, 13)"), std::string::npos) << hdr;
  EXPECT_EQ((10 + hdr.size()) % 64, 0u);
  EXPECT_EQ(read_bytes(path).size(), 10 + hdr.size() + std::size_t{N} * W * H * sizeof(T));
  expect_pattern<T>(path, W, H, N, {}, "npy");
  EXPECT_EQ(list_dir(dir), std::vector<std::string>{"seq.npy"});
}

}  // namespace

TEST(Npy, RoundTripEveryTypeAndByteOrder) {
  npy_round_trip<std::uint8_t>(false, "|u1");
  npy_round_trip<std::uint16_t>(false, "<u2");
  npy_round_trip<float>(false, "<f4");
  npy_round_trip<std::uint8_t>(true, "|u1");
  npy_round_trip<std::uint16_t>(true, ">u2");
  npy_round_trip<float>(true, ">f4");
}

TEST(Npy, ReadsNumpyStyleFilesOfBothByteOrders) {
  const std::string dir = scratch();
  for (bool big : {false, true}) {
    std::vector<unsigned char> data;
    for (int k = 0; k < N; ++k)
      for (std::uint16_t s : pattern<std::uint16_t>(W, H, k)) put(data, s, 2, big);
    const std::string path = dir + (big ? "/be.npy" : "/le.npy");
    write_bytes(path, npy_bytes(std::string("{'descr': '") + (big ? ">u2" : "<u2") +
                                    "', 'fortran_order': False, 'shape': (3, 7, 13), }",
                                data));
    expect_pattern<std::uint16_t>(path, W, H, N);
  }
  // Float, big-endian, keys in another order, double quotes, version 2 header.
  std::vector<unsigned char> data;
  for (int k = 0; k < N; ++k)
    for (float s : pattern<float>(W, H, k)) put(data, float_bits(s), 4, true);
  const std::string path = dir + "/v2.npy";
  write_bytes(path, npy_bytes("{\"shape\": (3,7,13), \"fortran_order\": False, \"descr\": \">f4\"}",
                              data, 2));
  expect_pattern<float>(path, W, H, N);
}

TEST(Npy, TwoDimensionalArrayIsOneFrame) {
  const std::string path = scratch() + "/still.npy";
  write_bytes(path, npy_bytes("{'descr': '|u1', 'fortran_order': False, 'shape': (7, 13), }",
                              le_bytes(pattern<std::uint8_t>(W, H, 0))));
  expect_pattern<std::uint8_t>(path, W, H, 1);
  const Frame<float> img = read_image(path);
  EXPECT_EQ(img.width(), W);
  EXPECT_EQ(img(5, 3), static_cast<float>(pattern_value<std::uint8_t>(5, 3, 0)));
}

TEST(Npy, NativeFramesAreViewsIntoTheFile) {
  const std::string path = scratch() + "/seq.npy";
  write_pattern<std::uint16_t>(path, W, H, N);
  auto in = open_sequence(path);
  AnyConstView a, b;
  ASSERT_TRUE(in->next(a));
  const void* first = a.data;
  ASSERT_TRUE(in->next(b));
  EXPECT_EQ(static_cast<const unsigned char*>(b.data) - static_cast<const unsigned char*>(first),
            W * H * 2);
}

TEST(Npy, EmptySequenceHasShapeZero) {
  const std::string path = scratch() + "/none.npy";
  auto out = create_sequence(path, W, H, PixelType::u16);
  out->commit();
  EXPECT_NE(header_text(path).find("(0, 7, 13)"), std::string::npos);
  auto in = open_sequence(path);
  EXPECT_EQ(in->info().frames, 0);
  AnyConstView f;
  EXPECT_FALSE(in->next(f));
}

TEST(Npy, RejectsUnsupportedAndCorruptFiles) {
  const std::string dir = scratch();
  const auto data = le_bytes(pattern<std::uint16_t>(W, H, 0));
  auto file = [&](const std::string& name, const std::vector<unsigned char>& bytes) {
    write_bytes(dir + "/" + name, bytes);
    return dir + "/" + name;
  };
  const std::string fortran =
      file("f.npy", npy_bytes("{'descr': '<u2', 'fortran_order': True, 'shape': (7, 13), }", data));
  expect_error<DataError>([&] { open_sequence(fortran); }, {fortran, "fortran_order"});
  // A bool mask (bad-pixel maps from NumPy) reads as uint8 0/1.
  {
    const std::string b =
        file("b.npy", npy_bytes("{'descr': '|b1', 'fortran_order': False, 'shape': (2, 3), }",
                                {0, 1, 0, 1, 1, 0}));
    auto r = open_sequence(b);
    AnyConstView v;
    ASSERT_TRUE(r->next(v));
    ASSERT_EQ(v.type, PixelType::u8);
    const auto u = v.as<std::uint8_t>();
    EXPECT_EQ(u(1, 0), 1);
    EXPECT_EQ(u(2, 0), 0);
    EXPECT_EQ(u(0, 1), 1);
  }
  for (const char* d : {"<f8", "<i2", "<u4", "|i1", "<c8", "|u2"}) {
    const std::string p = file(
        "d.npy",
        npy_bytes(std::string("{'descr': '") + d + "', 'fortran_order': False, 'shape': (7, 13), }",
                  data));
    expect_error<DataError>([&] { open_sequence(p); }, {p, "unsupported dtype", d});
  }
  const std::string structured = file(
      "s.npy",
      npy_bytes("{'descr': [('a', '<u2')], 'fortran_order': False, 'shape': (7, 13), }", data));
  expect_error<DataError>([&] { open_sequence(structured); }, {structured, "structured"});
  auto bad_magic = npy_bytes("{'descr': '<u2', 'fortran_order': False, 'shape': (7, 13), }", data);
  bad_magic[1] = 'X';
  const std::string magic = file("m.npy", bad_magic);
  expect_error<DataError>([&] { open_sequence(magic); }, {magic, "magic"});
  for (const char* shape : {"(91,)", "(1, 1, 7, 13)", "()"}) {
    const std::string p = file(
        "sh.npy",
        npy_bytes(std::string("{'descr': '<u2', 'fortran_order': False, 'shape': ") + shape + ", }",
                  data));
    expect_error<DataError>([&] { open_sequence(p); }, {p, "shape"});
  }
  for (const char* dict :
       {"{'descr': '<u2', 'shape': (7, 13), }",
        "{'descr': '<u2', 'fortran_order': False, 'shape': (7, 13), 'x': 1}",
        "{'descr': '<u2' 'fortran_order': False, 'shape': (7, 13)}",
        "{'descr': '<u2', 'fortran_order': Maybe, 'shape': (7, 13)}", "not a dict"}) {
    const std::string p = file("c.npy", npy_bytes(dict, data));
    expect_error<DataError>([&] { open_sequence(p); }, {p, "corrupt npy header"});
  }
  auto short_header = npy_bytes("{'descr': '<u2', 'fortran_order': False, 'shape': (7, 13), }", {});
  short_header.resize(40);
  const std::string sh = file("h.npy", short_header);
  expect_error<DataError>([&] { open_sequence(sh); }, {sh, "truncated npy header"});
  const std::string v9 = file("v.npy", {0x93, 'N', 'U', 'M', 'P', 'Y', 9, 0, 0, 0});
  expect_error<DataError>([&] { open_sequence(v9); }, {v9, "version 9.0"});
}

TEST(Npy, TruncatedDataNamesFrame) {
  const std::string path = scratch() + "/cut.npy";
  write_pattern<std::uint16_t>(path, W, H, N);
  auto bytes = read_bytes(path);
  bytes.resize(bytes.size() - 100);
  write_bytes(path, bytes);
  expect_error<DataError>([&] { open_sequence(path); },
                          {path, "frame 2", "truncated", "expected 182 bytes", "got 82"});
  expect_error<DataError>([&] { read_image(path); }, {path, "truncated"});
}

TEST(Calibration, SaveLoadRoundTrip) {
  const std::string dir = scratch();
  const std::string path = dir + "/cal.npy";
  Calibration cal{Frame<float>(W, H), Frame<float>(W, H)};
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      cal.gain(x, y) = 1.0f + 0.01f * static_cast<float>(x - y);
      cal.offset(x, y) = -50.5f + static_cast<float>(3 * x + y);
    }
  save_calibration(path, cal);
  EXPECT_EQ(list_dir(dir), std::vector<std::string>{"cal.npy"});
  const std::string hdr = header_text(path);
  EXPECT_NE(hdr.find("'<f4'"), std::string::npos);
  EXPECT_NE(hdr.find("(2, 7, 13)"), std::string::npos);
  const Calibration back = load_calibration(path);
  ASSERT_EQ(back.gain.width(), W);
  ASSERT_EQ(back.offset.height(), H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      EXPECT_EQ(back.gain(x, y), cal.gain(x, y));
      EXPECT_EQ(back.offset(x, y), cal.offset(x, y));
    }
}

TEST(Calibration, RejectsWrongShapeOrType) {
  const std::string dir = scratch();
  const std::string seq = dir + "/seq.npy";
  write_pattern<float>(seq, W, H, 3);  // three planes
  expect_error<DataError>([&] { load_calibration(seq); },
                          {seq, "(2, height, width)", "(3, 7, 13)"});
  const std::string u16 = dir + "/u16.npy";
  write_pattern<std::uint16_t>(u16, W, H, 2);
  expect_error<DataError>([&] { load_calibration(u16); }, {u16, "float32", "u16"});
  const std::string cut = dir + "/cut.npy";
  Calibration cal{Frame<float>(W, H), Frame<float>(W, H)};
  save_calibration(cut, cal);
  auto bytes = read_bytes(cut);
  bytes.resize(bytes.size() - 4);
  write_bytes(cut, bytes);
  expect_error<DataError>([&] { load_calibration(cut); }, {cut, "frame 1", "truncated"});
  const std::string bad = dir + "/bad.npy";
  expect_error<InvalidArgument>(
      [&] {
        save_calibration(bad, Calibration{Frame<float>(W, H), Frame<float>(W, H + 1)});
      },
      {bad, "one shape"});
  EXPECT_FALSE(fs::exists(bad));
  EXPECT_EQ(list_dir(dir), (std::vector<std::string>{"cut.npy", "seq.npy", "u16.npy"}));
}

TEST(Calibration, RefusesCoefficientsOutsideThePhysicalBounds) {
  // A gain of 3e38 made every sample +inf; as a Kalman warm start the output ran off. Gains are
  // 0 (dead) or in (0, 1000], offsets within 2^36 DN, as the state loader bounds them.
  const std::string dir = scratch();
  auto with = [&](const std::string& name, int x, int y, float gain, float offset) {
    Calibration cal{Frame<float>(W, H), Frame<float>(W, H)};
    std::fill(cal.gain.data(), cal.gain.data() + cal.gain.pixels(), 1.0f);
    cal.gain(x, y) = gain;
    cal.offset(x, y) = offset;
    const std::string p = dir + "/" + name;
    save_calibration(p, cal);
    return p;
  };
  const std::string huge = with("huge.npy", 4, 2, 3e38f, 0);
  expect_error<DataError>([&] { load_calibration(huge); }, {huge, "gain", "(4, 2)", "1000"});
  const std::string neg = with("neg.npy", 0, 6, -0.5f, 0);
  expect_error<DataError>([&] { load_calibration(neg); }, {neg, "gain", "(0, 6)", "-0.5"});
  const std::string over = with("over.npy", 12, 0, 1000.5f, 0);
  expect_error<DataError>([&] { load_calibration(over); }, {over, "(12, 0)"});
  const std::string off = with("off.npy", 3, 3, 1, -1e11f);
  expect_error<DataError>([&] { load_calibration(off); }, {off, "offset", "(3, 3)", "2^36"});
  // The bounds themselves and a dead pixel (gain 0, as irnuc calibrate writes) load.
  EXPECT_NO_THROW(load_calibration(with("edge.npy", 1, 1, 1000.0f, -6.8e10f)));
  EXPECT_NO_THROW(load_calibration(with("dead.npy", 1, 1, 0.0f, 4000.0f)));
  // Arrays given directly (no file) are held to the same bounds by the warm start.
  Calibration cal{Frame<float>(W, H), Frame<float>(W, H)};
  std::fill(cal.gain.data(), cal.gain.data() + cal.gain.pixels(), 1.0f);
  cal.gain(5, 5) = 3e38f;
  auto k = make_corrector("kalman", W, H, {{"mask", 3}});
  expect_error<DataError>([&] { k->warm_start(cal); }, {"gain", "(5, 5)"});
}
