// SPDX-License-Identifier: Apache-2.0
// Writer behaviour common to all formats: type conversion, shape checks, all-or-nothing output.
#include <sys/resource.h>
#include <sys/stat.h>

#include <thread>

#include <cmath>
#include <csignal>
#include <limits>
#include <random>

#include "io_test_util.hpp"

using namespace irnuc;
using namespace iotest;

namespace {

constexpr int W = 13, H = 7;

const char* const kOutputs[] = {"seq.npy", "seq.tif",     "seq.raw",
                                "frames/", "frames.pgm/", "one.png"};

}  // namespace

TEST(Writer, FloatToIntegerRoundsClampsAndZeroesNaN) {
  const std::string dir = scratch();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<float> in = {-3.7f,  0.49999997f, 0.5f,     1.5f, 2.5f, 254.5f, 255.4f,
                                 300.0f, 65534.6f,    70000.0f, nan,  inf,  -inf};
  const int w = static_cast<int>(in.size());
  for (PixelType t : {PixelType::u8, PixelType::u16}) {
    const std::string path = dir + "/c" + pixel_type_name(t) + ".npy";
    auto out = create_sequence(path, w, 1, t);
    out->write(view_of(in, w, 1));
    out->commit();
    auto r = open_sequence(path);
    AnyConstView f;
    ASSERT_TRUE(r->next(f));
    std::vector<int> got;
    for (int x = 0; x < w; ++x)
      got.push_back(t == PixelType::u8 ? f.as<std::uint8_t>()(x, 0) : f.as<std::uint16_t>()(x, 0));
    const std::vector<int> want8 = {0, 0, 1, 2, 3, 255, 255, 255, 255, 255, 0, 255, 0};
    const std::vector<int> want16 = {0, 0, 1, 2, 3, 255, 255, 300, 65535, 65535, 0, 65535, 0};
    EXPECT_EQ(got, t == PixelType::u8 ? want8 : want16) << pixel_type_name(t);
  }
}

TEST(Writer, IntegerConversionsAndStridedInput) {
  const std::string dir = scratch();
  // u16 → u8 clamps (no rescaling); u8 → f32 and u16 → f32 are exact.
  const std::vector<std::uint16_t> wide = {0, 1, 254, 255, 256, 65535};
  auto a = create_sequence(dir + "/a.raw", 6, 1, PixelType::u8);
  a->write(view_of(wide, 6, 1));
  a->commit();
  EXPECT_EQ(read_bytes(dir + "/a.raw"), (std::vector<unsigned char>{0, 1, 254, 255, 255, 255}));
  auto b = create_sequence(dir + "/b.npy", 6, 1, PixelType::f32);
  b->write(view_of(wide, 6, 1));
  const std::vector<std::uint8_t> narrow = {0, 1, 2, 3, 4, 255};
  b->write(view_of(narrow, 6, 1));
  b->commit();
  auto r = open_sequence(dir + "/b.npy");
  AnyConstView f;
  ASSERT_TRUE(r->next(f));
  EXPECT_EQ(frame_values<float>(f), (std::vector<float>{0, 1, 254, 255, 256, 65535}));
  ASSERT_TRUE(r->next(f));
  EXPECT_EQ(frame_values<float>(f), (std::vector<float>{0, 1, 2, 3, 4, 255}));

  // A 3x2 window of a 5-wide buffer, same type (the no-conversion path must honour stride).
  const std::vector<std::uint16_t> big = {1, 2, 3, 90, 91, 4, 5, 6, 92, 93};
  for (const char* name : {"/s.raw", "/s.tif", "/s/"}) {
    auto s = create_sequence(dir + name, 3, 2, PixelType::u16);
    s->write(ConstView<std::uint16_t>(big.data(), 3, 2, 5));
    s->commit();
    auto rs = open_sequence(dir + name, RawHints{3, 2, PixelType::u16});
    ASSERT_TRUE(rs->next(f));
    EXPECT_EQ(frame_values<std::uint16_t>(f), (std::vector<std::uint16_t>{1, 2, 3, 4, 5, 6}))
        << name;
  }
}

TEST(Writer, WrongShapeIsRejectedAndTheWriterStaysUsable) {
  const std::string dir = scratch();
  for (const char* name : kOutputs) {
    const std::string path = dir + "/" + name;
    auto out = create_sequence(path, W, H, PixelType::u16);
    const auto v = pattern<std::uint16_t>(W, H, 0);
    const auto wrong = pattern<std::uint16_t>(W, H + 1, 0);
    out->write(view_of(v, W, H));
    expect_error<InvalidArgument>([&] { out->write(view_of(wrong, W, H + 1)); },
                                  {path, "frame 1", "13x8", "13x7"});
    expect_error<InvalidArgument>([&] { out->write(AnyConstView{}); }, {path});
    out->commit();
    expect_pattern<std::uint16_t>(path, W, H, 1, RawHints{W, H, PixelType::u16});
  }
}

TEST(Writer, AbandonedWritesLeaveNothing) {
  const std::string dir = scratch();
  for (const char* name : kOutputs) {
    auto out = create_sequence(dir + "/" + name, W, H, PixelType::u8);
    const auto v = pattern<std::uint8_t>(W, H, 0);
    out->write(view_of(v, W, H));
    if (std::string(name) != "one.png") out->write(view_of(v, W, H));
    // Folders are written under a hidden temporary name (files unnamed where O_TMPFILE works) ...
    const bool folder = std::string(name).back() == '/';
    if (folder) {
      EXPECT_FALSE(list_dir(dir).empty()) << name;
    }
    out.reset();  // ... which vanishes when the writer is dropped without commit().
    EXPECT_TRUE(list_dir(dir).empty()) << name << ": left " << list_dir(dir).front();
  }
}

TEST(Writer, AbandonedWriteKeepsThePreviousFile) {
  const std::string dir = scratch();
  for (const char* name : {"old.npy", "old.tif", "old.raw", "old/"}) {
    const std::string path = dir + "/" + name;
    write_pattern<std::uint16_t>(path, W, H, 2);
    {
      auto out = create_sequence(path, W, H, PixelType::u16);
      const auto v = pattern<std::uint16_t>(W, H, 9);
      for (int k = 0; k < 5; ++k) out->write(view_of(v, W, H));
    }
    expect_pattern<std::uint16_t>(path, W, H, 2, RawHints{W, H, PixelType::u16});
  }
  EXPECT_EQ(list_dir(dir), (std::vector<std::string>{"old", "old.npy", "old.raw", "old.tif"}));
}

TEST(Writer, CommitIsFinalAndIdempotent) {
  const std::string dir = scratch();
  auto out = create_sequence(dir + "/x.npy", W, H, PixelType::u8);
  const auto v = pattern<std::uint8_t>(W, H, 0);
  out->write(view_of(v, W, H));
  out->commit();
  out->commit();
  expect_error<InvalidArgument>([&] { out->write(view_of(v, W, H)); }, {"after commit"});
  out.reset();
  expect_pattern<std::uint8_t>(dir + "/x.npy", W, H, 1);
}

TEST(Writer, BadDestinationsAndShapes) {
  const std::string dir = scratch();
  for (const char* name : {"no/such/dir/x.npy", "no/such/dir/x.tif", "no/such/x.raw", "no/such/f/"})
    expect_error<IoError>([&] { create_sequence(dir + "/" + name, W, H, PixelType::u16); },
                          {"no/such", "No such file"});
  expect_error<InvalidArgument>([&] { create_sequence(dir + "/x.npy", 0, H, PixelType::u16); },
                                {"0x7"});
  expect_error<InvalidArgument>([&] { create_sequence(dir + "/x.npy", W, -1, PixelType::u16); },
                                {"x.npy"});
  EXPECT_TRUE(list_dir(dir).empty());
}

TEST(Writer, FailedWritesLeaveNothing) {
  // A 16 KiB file-size limit makes the OS refuse writes part-way (EFBIG), as a full disk would.
  const std::string dir = scratch();
  constexpr int w = 200, h = 100;
  std::vector<std::uint16_t> v(static_cast<std::size_t>(w) * h);
  std::mt19937 rng(7);
  for (auto& s : v) s = static_cast<std::uint16_t>(rng());  // noise: PNG cannot shrink it
  for (const char* name : {"seq.npy", "seq.tif", "seq.raw", "frames/", "frames.pgm/", "one.png"}) {
    const std::string path = dir + "/" + name;
    rlimit old{};
    ::getrlimit(RLIMIT_FSIZE, &old);
    const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
    rlimit small = old;
    small.rlim_cur = 16 << 10;
    ::setrlimit(RLIMIT_FSIZE, &small);
    std::string error;
    bool io_error = false;
    try {
      auto out = create_sequence(path, w, h, PixelType::u16);
      out->write(view_of(v, w, h));
      if (std::string(name) != "one.png")
        for (int k = 0; k < 3; ++k) out->write(view_of(v, w, h));
      out->commit();
    } catch (const IoError& e) {
      io_error = true;
      error = e.what();
    } catch (const std::exception& e) {
      error = e.what();
    }
    ::setrlimit(RLIMIT_FSIZE, &old);
    std::signal(SIGXFSZ, old_handler);
    EXPECT_TRUE(io_error) << name << ": " << (error.empty() ? "no error" : error);
    EXPECT_NE(error.find(path), std::string::npos) << error;
    EXPECT_TRUE(list_dir(dir).empty()) << name << " left " << list_dir(dir).front();
  }
}

TEST(Writer, DeviceOrPipeDestinationIsWrittenInPlaceNotReplaced) {
  // Renaming a temporary over a FIFO or /dev/null would destroy the node: it must survive.
  const std::string dir = scratch();
  const std::string fifo = dir + "/pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::size_t got = 0;
  std::thread reader([&] {
    std::FILE* f = std::fopen(fifo.c_str(), "rb");
    char buf[4096];
    std::size_t n;
    while (f && (n = std::fread(buf, 1, sizeof buf, f)) > 0) got += n;
    if (f) std::fclose(f);
  });
  {
    auto w = create_sequence(fifo, 5, 3, PixelType::u16);
    Frame<std::uint16_t> fr(5, 3);
    w->write(ConstView<std::uint16_t>(fr.view()));
    w->write(ConstView<std::uint16_t>(fr.view()));
    w->commit();
  }
  reader.join();
  EXPECT_EQ(got, 2u * 5 * 3 * 2);
  struct stat st {};
  ASSERT_EQ(::stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode)) << "the FIFO was replaced by a file";
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string(), "pipe") << "a temporary was left behind";
}
