// SPDX-License-Identifier: Apache-2.0
// Readers that promise persistent views (memory-mapped files) keep every returned frame intact.
#include <gtest/gtest.h>

#include <vector>

#include "io_test_util.hpp"

using namespace irnuc;
using iotest::scratch;

namespace {

void write_numbered(const std::string& path, int w, int h, int frames, const RawHints& hints = {}) {
  auto wr = create_sequence(path, w, h, PixelType::u16, hints);
  Frame<std::uint16_t> f(w, h);
  for (int k = 0; k < frames; ++k) {
    for (std::size_t i = 0; i < f.pixels(); ++i)
      f.data()[i] = static_cast<std::uint16_t>(k * 100 + i % 97);
    wr->write(ConstView<std::uint16_t>(f.view()));
  }
  wr->commit();
}

}  // namespace

TEST(PersistentViews, MappedNpyAndRawKeepEarlierFrames) {
  const std::string dir = scratch();
  const int w = 300, h = 200, n = 40;  // 120 kB frames: far past the reader's page release lag
  for (const std::string name : {"a.npy", "a.raw"}) {
    const std::string path = dir + "/" + name;
    RawHints hints;
    hints.width = w;
    hints.height = h;
    write_numbered(path, w, h, n, hints);
    auto r = open_sequence(path, hints);
    ASSERT_TRUE(r->views_persist()) << name;
    std::vector<AnyConstView> views;
    AnyConstView v;
    while (r->next(v)) views.push_back(v);
    ASSERT_EQ(static_cast<int>(views.size()), n);
    for (int k = 0; k < n; ++k) {
      const auto f = views[static_cast<std::size_t>(k)].as<std::uint16_t>();
      ASSERT_EQ(f(0, 0), k * 100) << name << " frame " << k;
      ASSERT_EQ(f(w - 1, h - 1), k * 100 + (w * h - 1) % 97) << name << " frame " << k;
    }
  }
}

TEST(PersistentViews, ConvertingReadersDoNotPromiseIt) {
  const std::string dir = scratch();
  RawHints big;
  big.width = 8;
  big.height = 4;
  big.big_endian = true;
  write_numbered(dir + "/b.raw", 8, 4, 3, big);
  EXPECT_FALSE(open_sequence(dir + "/b.raw", big)->views_persist())
      << "byte-swapped frames are copies";
  write_numbered(dir + "/c.tif", 8, 4, 3);
  EXPECT_FALSE(open_sequence(dir + "/c.tif")->views_persist());
}
