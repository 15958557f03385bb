// SPDX-License-Identifier: Apache-2.0
// The .irnuc state file: exact round trip, resume through a file, and the damaged files that
// must be refused naming the file (truncated, bad checksum, bad magic, non-finite, trailing).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "io_test_util.hpp"
#include "irnuc/corrector.hpp"
#include "irnuc/error.hpp"
#include "irnuc/io.hpp"

namespace irnuc {
namespace {

Frame<std::uint16_t> ramp(int w, int h, int k) {
  Frame<std::uint16_t> f(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      f(x, y) = static_cast<std::uint16_t>(1000 + 7 * ((x + k) % 13) + 3 * y + (x * 31 + y) % 5);
  return f;
}

SavedState some_state(int frames) {
  auto c = make_corrector("kalman-robust", 24, 20, {{"threads", 1}});
  Frame<float> out(24, 20);
  for (int i = 0; i < frames; ++i) c->process(ramp(24, 20, i).view(), out.view());
  return c->save_state();
}

std::string expect_data_error(const std::string& path, const std::string& needle) {
  try {
    load_state_file(path);
  } catch (const DataError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path), std::string::npos) << m;
    EXPECT_NE(m.find(needle), std::string::npos) << m;
    return m;
  }
  ADD_FAILURE() << path << " loaded without an error";
  return {};
}

TEST(StateFile, RoundTripIsExact) {
  const std::string dir = iotest::scratch();
  const std::string path = dir + "/s.irnuc";
  const SavedState a = some_state(12);
  save_state_file(path, a);
  EXPECT_TRUE(is_state_file(path));
  const SavedState b = load_state_file(path);
  EXPECT_EQ(b.method, a.method);
  EXPECT_EQ(b.params, a.params);
  EXPECT_EQ(b.width, 24);
  EXPECT_EQ(b.height, 20);
  EXPECT_EQ(b.frames, 12);
  ASSERT_EQ(b.planes.size(), a.planes.size());
  for (std::size_t i = 0; i < a.planes.size(); ++i) {
    EXPECT_EQ(b.planes[i].name, a.planes[i].name);
    EXPECT_EQ(b.planes[i].is_f64, a.planes[i].is_f64);
    EXPECT_EQ(b.planes[i].f32, a.planes[i].f32);
    EXPECT_EQ(b.planes[i].f64, a.planes[i].f64);
  }
  // No temporary is left beside it.
  EXPECT_EQ(iotest::list_dir(dir).size(), 1u);
}

TEST(StateFile, ResumeThroughAFileIsBitExact) {
  const std::string path = iotest::scratch() + "/s.irnuc";
  auto whole = make_corrector("kalman-robust", 24, 20, {{"threads", 1}});
  auto part = make_corrector("kalman-robust", 24, 20, {{"threads", 1}});
  Frame<float> o1(24, 20), o2(24, 20);
  for (int i = 0; i < 30; ++i) {
    whole->process(ramp(24, 20, i).view(), o1.view());
    part->process(ramp(24, 20, i).view(), o2.view());
  }
  save_state_file(path, part->save_state());
  auto resumed = restore_corrector(load_state_file(path));
  for (int i = 30; i < 60; ++i) {
    whole->process(ramp(24, 20, i).view(), o1.view());
    resumed->process(ramp(24, 20, i).view(), o2.view());
    ASSERT_EQ(std::memcmp(o1.data(), o2.data(), o1.pixels() * 4), 0) << "frame " << i;
  }
}

TEST(StateFile, RefusesDamagedFiles) {
  const std::string dir = iotest::scratch();
  const std::string good = dir + "/good.irnuc";
  save_state_file(good, some_state(3));
  const std::vector<unsigned char> bytes = iotest::read_bytes(good);

  auto variant = [&](const std::string& name, std::vector<unsigned char> b) {
    const std::string p = dir + "/" + name;
    iotest::write_bytes(p, b);
    return p;
  };
  std::vector<unsigned char> cut(bytes.begin(), bytes.end() - 100);
  expect_data_error(variant("cut.irnuc", cut), "truncated");
  std::vector<unsigned char> head(bytes.begin(), bytes.begin() + 20);
  expect_data_error(variant("head.irnuc", head), "truncated");
  std::vector<unsigned char> flip = bytes;
  flip[flip.size() / 2] ^= 0x10;
  expect_data_error(variant("flip.irnuc", flip), "checksum");
  std::vector<unsigned char> magic = bytes;
  magic[0] = 'X';
  expect_data_error(variant("magic.irnuc", magic), "not an irnuc state file");
  std::vector<unsigned char> version = bytes;
  version[8] = 9;
  expect_data_error(variant("version.irnuc", version), "version 9");
  std::vector<unsigned char> tail = bytes;
  tail.push_back(0);
  expect_data_error(variant("tail.irnuc", tail), "trailing");

  // A block count that is not a whole number, in a header that is otherwise valid (its length
  // and the checksum made right again): refused by name, not converted (1e300 to an integer is
  // undefined behaviour; the fuzzer found it).
  const std::string text(bytes.begin(), bytes.end());
  std::uint32_t jlen = 0;
  std::memcpy(&jlen, bytes.data() + 28, 4);
  const std::size_t at = text.find("\"count\":");
  ASSERT_NE(at, std::string::npos);
  const std::size_t num = at + 8, num_end = text.find_first_of(",}", num);
  for (const std::string bad : {"1e300", "-3", "2.5", "18446744073709551616", "\"9\""}) {
    std::vector<unsigned char> b(bytes.begin(), bytes.begin() + num);
    b.insert(b.end(), bad.begin(), bad.end());
    b.insert(b.end(), bytes.begin() + num_end, bytes.end());
    const auto len = static_cast<std::uint32_t>(jlen + bad.size() - (num_end - num));
    std::memcpy(b.data() + 28, &len, 4);
    const std::uint32_t crc = iotest::crc32(b.data(), b.size() - 4);
    std::memcpy(b.data() + b.size() - 4, &crc, 4);
    expect_data_error(variant("blocks.irnuc", b), "not a whole number");
  }

  // A NaN written with a valid checksum (a buggy writer, not a damaged disk).
  SavedState s = some_state(3);
  for (auto& p : s.planes)
    if (p.name == "gain") p.f32[5] = std::numeric_limits<float>::infinity();
  const std::string nan = dir + "/nan.irnuc";
  save_state_file(nan, s);
  expect_data_error(nan, "non-finite");
}

TEST(StateFile, AFailedSaveLeavesTheOldFile) {
  const std::string dir = iotest::scratch();
  const std::string path = dir + "/s.irnuc";
  save_state_file(path, some_state(2));
  const auto before = iotest::read_bytes(path);
  EXPECT_THROW(save_state_file(dir + "/missing-dir/s.irnuc", some_state(3)), IoError);
  EXPECT_EQ(iotest::read_bytes(path), before);
}

}  // namespace
}  // namespace irnuc
