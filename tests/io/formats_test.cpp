// SPDX-License-Identifier: Apache-2.0
// The format catalogue: one format per extension, each writer's files read back by the reader
// the catalogue pairs with it, and help/error text listing every extension it declares.
#include <cmath>
#include <limits>
#include <set>

#include "io_test_util.hpp"

using namespace irnuc;

TEST(Formats, EachExtensionBelongsToOneFormat) {
  std::set<std::string> read, write;
  for (const auto& f : file_formats()) {
    for (const auto& e : f.read_ext) {
      EXPECT_TRUE(read.insert(e).second) << e << " read by two formats";
      EXPECT_EQ(file_format("x" + e, false)->name, f.name);
    }
    for (const auto& e : f.write_ext) {
      EXPECT_TRUE(write.insert(e).second) << e << " written by two formats";
      EXPECT_EQ(file_format("DIR/X" + e, true)->name, f.name);  // extensions match any case
    }
  }
  EXPECT_EQ(file_format("a.unknown", false), nullptr);
  EXPECT_EQ(file_format("-", true), nullptr);
}

TEST(Formats, EveryWriterIsReadBackByItsFormat) {
  const std::string dir = iotest::scratch();
  Frame<std::uint16_t> f(5, 3);
  for (int i = 0; i < 15; ++i) f.data()[i] = static_cast<std::uint16_t>(i * 1000);
  for (const auto& fmt : file_formats()) {
    if (fmt.name == "video" && !video_enabled()) continue;
    for (const auto& e : fmt.write_ext) {
      if (fmt.name == "raw" && e != ".raw") continue;  // .u8/.u16/.f32 name their own type
      const std::string path = dir + "/seq" + e;
      auto w = create_sequence(path, 5, 3, PixelType::u16);
      w->write(ConstView<std::uint16_t>(f.view()));
      w->commit();
      RawHints h;  // raw files carry no header: the shape is given
      h.width = 5;
      h.height = 3;
      h.type = PixelType::u16;
      auto r = open_sequence(path, h);
      AnyConstView v;
      ASSERT_TRUE(r->next(v)) << path;
      EXPECT_EQ(v.width, 5) << path;
      EXPECT_EQ(v.height, 3) << path;
      if (fmt.floats || fmt.name == "png" || fmt.name == "pgm") {  // lossless formats
        Frame<float> got(5, 3);
        to_float(v, got.view());
        for (int i = 0; i < 15; ++i) EXPECT_EQ(got.data()[i], f.data()[i]) << path;
      }
    }
  }
}

TEST(Formats, HelpAndErrorsListTheCatalogue) {
  const std::string reads = formats_text(false), writes = formats_text(true);
  std::string err;
  try {
    create_sequence(iotest::scratch() + "/out.nosuch", 4, 4, PixelType::u16);
  } catch (const InvalidArgument& e) {
    err = e.what();
  }
  for (const auto& f : file_formats()) {
    for (const auto& e : f.write_ext) {
      EXPECT_NE(writes.find(e), std::string::npos) << e << " missing from: " << writes;
      EXPECT_NE(err.find(e), std::string::npos) << e << " missing from: " << err;
    }
    for (const auto& e : f.read_ext) {
      if (f.name == "video") {
        EXPECT_NE(reads.find(e), std::string::npos) << e;
      }
    }
    if (!f.read_ext.empty() && f.name != "video") {
      EXPECT_NE(reads.find(f.label), std::string::npos) << f.label << " missing from: " << reads;
    }
  }
}

TEST(Formats, RoundSampleIsTheWritersRounding) {
  EXPECT_EQ(round_sample<std::uint16_t>(2.5f), 3);
  EXPECT_EQ(round_sample<std::uint16_t>(2.49f), 2);
  EXPECT_EQ(round_sample<std::uint16_t>(-3.0f), 0);
  EXPECT_EQ(round_sample<std::uint16_t>(std::numeric_limits<float>::quiet_NaN()), 0);
  EXPECT_EQ(round_sample<std::uint16_t>(70000.0f), 65535);
  EXPECT_EQ(round_sample<std::uint8_t>(254.5f), 255);
  // The writers store exactly round_sample of each float sample.
  const std::string path = iotest::scratch() + "/r.npy";
  Frame<float> f(4, 1);
  const float in[4] = {0.5f, 1.5f, 254.49f, 1e9f};
  for (int i = 0; i < 4; ++i) f.data()[i] = in[i];
  auto w = create_sequence(path, 4, 1, PixelType::u16);
  w->write(ConstView<float>(f.view()));
  w->commit();
  auto r = open_sequence(path);
  AnyConstView v;
  ASSERT_TRUE(r->next(v));
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(v.as<std::uint16_t>()(i, 0), round_sample<std::uint16_t>(in[i])) << in[i];
}
