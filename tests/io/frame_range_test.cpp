// SPDX-License-Identifier: Apache-2.0
// Frame ranges (parse_frame_range, restrict_frames) and raw frame headers kept from input to
// output (SequenceReader::frame_header, SequenceWriter::set_frame_header).
#include <cstdio>

#include "io_test_util.hpp"
#include "irnuc/frame_range.hpp"

using namespace irnuc;
using namespace iotest;

namespace {

constexpr int W = 6, H = 4, N = 7;

// A Lepton-like raw dump: every frame preceded by a 32-byte header that holds the frame's own
// counter and a constant camera tag.
std::vector<unsigned char> header_of(int k) {
  std::vector<unsigned char> h(32);
  for (int i = 0; i < 32; ++i) h[static_cast<std::size_t>(i)] = static_cast<unsigned char>(i * 3);
  h[0] = 0x4C;  // 'L'
  h[4] = static_cast<unsigned char>(k);
  h[5] = static_cast<unsigned char>(0xF0 ^ k);
  return h;
}

std::string lepton_like(const std::string& dir) {
  std::vector<unsigned char> d;
  for (int k = 0; k < N; ++k) {
    const auto h = header_of(k);
    d.insert(d.end(), h.begin(), h.end());
    for (std::uint16_t s : pattern<std::uint16_t>(W, H, k)) put(d, s, 2, false);
  }
  const std::string path = dir + "/lepton_with_headers.dat";
  write_bytes(path, d);
  return path;
}

const RawHints kHints{W, H, PixelType::u16, false, 0, 32};

std::vector<unsigned char> bytes_of(std::span<const unsigned char> s) {
  return {s.begin(), s.end()};
}

}  // namespace

TEST(FrameRange, Parses) {
  FrameRange r = parse_frame_range("100:400");
  EXPECT_EQ(r.first, 100);
  EXPECT_EQ(r.last, 400);
  EXPECT_EQ(r.text(), "100:400");
  r = parse_frame_range("100:");
  EXPECT_EQ(r.first, 100);
  EXPECT_EQ(r.last, -1);
  EXPECT_EQ(r.text(), "100:");
  r = parse_frame_range(":5");
  EXPECT_EQ(r.first, 0);
  EXPECT_EQ(r.last, 5);
  EXPECT_TRUE(parse_frame_range("").whole());
  EXPECT_TRUE(parse_frame_range(":").whole());
  EXPECT_TRUE(r.contains(0));
  EXPECT_TRUE(r.contains(4));
  EXPECT_FALSE(r.contains(5));
  for (const char* bad : {"5", "3:3", "4:2", "-1:4", "a:b", "1:2:3", " 1:2", "1:x", "1.5:3"})
    EXPECT_THROW(parse_frame_range(bad), InvalidArgument) << bad;
}

TEST(FrameRange, RestrictsAFileWithAKnownCount) {
  const std::string dir = scratch();
  const std::string path = dir + "/seq.npy";
  write_pattern<std::uint16_t>(path, W, H, N, {});
  auto r = restrict_frames(open_sequence(path), parse_frame_range("2:5"), path);
  EXPECT_EQ(r->info().frames, 3);
  AnyConstView f;
  for (int k = 2; k < 5; ++k) {
    ASSERT_TRUE(r->next(f)) << k;
    EXPECT_EQ(frame_values<std::uint16_t>(f), pattern<std::uint16_t>(W, H, k)) << k;
  }
  EXPECT_FALSE(r->next(f));
  EXPECT_FALSE(r->next(f));
  // An end beyond the sequence stops at its end; a start beyond it names the file.
  EXPECT_EQ(restrict_frames(open_sequence(path), parse_frame_range("5:100"), path)->info().frames,
            2);
  try {
    restrict_frames(open_sequence(path), parse_frame_range("7:"), path);
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("seq.npy"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("holds 7 frames"), std::string::npos) << e.what();
  }
}

TEST(FrameRange, RestrictsAStream) {
  const std::string path = lepton_like(scratch());
  std::FILE* f = std::fopen(path.c_str(), "rb");
  ASSERT_NE(f, nullptr);
  auto r = restrict_frames(open_raw_stream(f, kHints, "pipe"), parse_frame_range("4:"), "pipe");
  EXPECT_EQ(r->info().frames, -1);
  AnyConstView v;
  for (int k = 4; k < N; ++k) {
    ASSERT_TRUE(r->next(v));
    EXPECT_EQ(frame_values<std::uint16_t>(v), pattern<std::uint16_t>(W, H, k));
    EXPECT_EQ(bytes_of(r->frame_header()), header_of(k)) << k;
  }
  EXPECT_FALSE(r->next(v));
  std::rewind(f);
  auto past = restrict_frames(open_raw_stream(f, kHints, "pipe"), parse_frame_range("9:"), "pipe");
  EXPECT_THROW(past->next(v), DataError);  // the count is known only once the stream ends
  std::fclose(f);
}

TEST(FrameHeader, ReadersReturnEachFramesHeaderBytes) {
  const std::string path = lepton_like(scratch());
  auto mapped = open_sequence(path, kHints);
  EXPECT_TRUE(mapped->frame_header().empty());  // before the first frame
  AnyConstView v;
  for (int k = 0; k < N; ++k) {
    ASSERT_TRUE(mapped->next(v));
    EXPECT_EQ(bytes_of(mapped->frame_header()), header_of(k)) << k;
  }
  // Formats without frame headers have none.
  const std::string npy = scratch() + "/a.npy";
  write_pattern<std::uint16_t>(npy, W, H, 2, {});
  auto r = open_sequence(npy);
  ASSERT_TRUE(r->next(v));
  EXPECT_TRUE(r->frame_header().empty());
}

TEST(FrameHeader, RawOutputKeepsTheInputHeaders) {
  const std::string dir = scratch();
  const std::string in = lepton_like(dir);
  for (const bool stream : {false, true}) {
    const std::string out = dir + (stream ? "/stream.raw" : "/copy.raw");
    std::FILE* sf = stream ? std::fopen(out.c_str(), "wb") : nullptr;
    auto w = stream ? create_raw_stream(sf, W, H, PixelType::u16, kHints)
                    : create_sequence(out, W, H, PixelType::u16, kHints);
    auto r = open_sequence(in, kHints);
    AnyConstView v;
    int k = 0;
    while (r->next(v)) {
      // Frame 3 goes without: its header is written as zeros.
      if (k != 3) w->set_frame_header(r->frame_header());
      w->write(v);
      ++k;
    }
    w->commit();
    if (sf) std::fclose(sf);
    const auto got = read_bytes(out);
    auto want = read_bytes(in);
    std::fill(want.begin() + 3 * (32 + W * H * 2), want.begin() + 3 * (32 + W * H * 2) + 32, 0);
    EXPECT_EQ(got, want) << (stream ? "stream" : "file");
  }
}

TEST(FrameHeader, WrongSizeIsRefusedAndOtherFormatsIgnoreIt) {
  const std::string dir = scratch();
  auto w = create_sequence(dir + "/o.raw", W, H, PixelType::u16, kHints);
  const std::vector<unsigned char> h16(16, 1);
  EXPECT_THROW(w->set_frame_header(h16), InvalidArgument);
  auto npy = create_sequence(dir + "/o.npy", W, H, PixelType::u16, kHints);
  npy->set_frame_header(header_of(0));  // ignored
  const auto px = pattern<std::uint16_t>(W, H, 0);
  npy->write(view_of(px, W, H));
  npy->commit();
  EXPECT_EQ(open_sequence(dir + "/o.npy")->info().frames, 1);
}
