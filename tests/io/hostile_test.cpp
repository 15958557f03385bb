// SPDX-License-Identifier: Apache-2.0
// Hostile input and faults: crafted headers refused before allocating, odd folder entries,
// non-finite calibrations, and writers' temporaries after kills (stale sweep, signal cleanup).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "io_test_util.hpp"
#include "irnuc/corrector.hpp"
#include "irnuc/io.hpp"

using namespace irnuc;
using namespace iotest;

namespace {

std::vector<unsigned char> pgm_bytes(const std::string& header,
                                     const std::vector<unsigned char>& body) {
  std::vector<unsigned char> out(header.begin(), header.end());
  out.insert(out.end(), body.begin(), body.end());
  return out;
}

AnyConstView make_view_u8(const std::vector<unsigned char>& px, int w, int h) {
  return {PixelType::u8, px.data(), w, h, w};
}

// Sets a one-value entry (SHORT or LONG, stored inline) of the first IFD of a little-endian
// classic TIFF.
void set_tiff_tag(std::vector<unsigned char>& t, int tag, std::uint32_t value) {
  auto u16 = [&](std::size_t at) { return t[at] | (t[at + 1] << 8); };
  const std::size_t ifd = t[4] | (t[5] << 8) | (t[6] << 16) | (std::size_t{t[7]} << 24);
  const int n = u16(ifd);
  for (int i = 0; i < n; ++i) {
    const std::size_t e = ifd + 2 + 12 * static_cast<std::size_t>(i);
    if (u16(e) != tag) continue;
    const int type = u16(e + 2);
    t[e + 4] = 1, t[e + 5] = t[e + 6] = t[e + 7] = 0;
    for (int b = 0; b < 4; ++b)
      t[e + 8 + b] = static_cast<unsigned char>(type == 3 && b >= 2 ? 0 : value >> (8 * b));
    return;
  }
  FAIL() << "tag " << tag << " not in the first IFD";
}

// Sets a PNG's IHDR width and height and recomputes its CRC.
void set_png_size(std::vector<unsigned char>& p, std::uint32_t w, std::uint32_t h) {
  for (int b = 0; b < 4; ++b) {
    p[16 + b] = static_cast<unsigned char>(w >> (24 - 8 * b));
    p[20 + b] = static_cast<unsigned char>(h >> (24 - 8 * b));
  }
  const std::uint32_t crc = crc32(p.data() + 12, 17);
  for (int b = 0; b < 4; ++b) p[29 + b] = static_cast<unsigned char>(crc >> (24 - 8 * b));
}

// Runs fn in a child limited to `mb` MiB of address space: a reader that allocated what a
// crafted header asks for would fail there with bad_alloc, so the refusal below is proved to
// come before any allocation. Returns the exception's message (or "no exception").
template <class Fn>
std::string in_small_address_space(Fn&& fn, std::size_t mb = 256) {
  int pipefd[2];
  if (::pipe(pipefd) != 0) return "pipe failed";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(pipefd[0]);
    rlimit lim{};
    ::getrlimit(RLIMIT_AS, &lim);
    rlimit small{mb << 20, lim.rlim_max};
    std::string msg = "no exception";
    bool ready = true;
#ifdef IRNUC_TEST_ASAN
    // No cap under ASan (see io_test_util.hpp): the refusal and its message are still checked
    // there; the plain build checks that it comes before any large allocation.
    (void)small;
#else
    ready = ::setrlimit(RLIMIT_AS, &small) == 0;
#endif
    if (ready) {
      try {
        fn();
      } catch (const DataError& e) {
        msg = std::string("DataError: ") + e.what();
      } catch (const std::exception& e) {
        msg = std::string("other: ") + e.what();
      }
    } else {
      msg = "setrlimit failed";
    }
    ssize_t k = ::write(pipefd[1], msg.data(), msg.size());
    (void)k;
    ::_exit(0);
  }
  ::close(pipefd[1]);
  std::string out;
  char buf[512];
  for (ssize_t k; (k = ::read(pipefd[0], buf, sizeof buf)) > 0;) out.append(buf, buf + k);
  ::close(pipefd[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return out;
}

void read_all(const std::string& path, const RawHints& hints = {}) {
  auto r = open_sequence(path, hints);
  AnyConstView v;
  while (r->next(v)) {
  }
}

}  // namespace

TEST(Hostile, TinyPgmDeclaringHugeFrameIsRefusedBeforeAllocating) {
  const std::string dir = scratch();
  write_bytes(dir + "/big.pgm", pgm_bytes("P5\n30000 30000\n255\n", {1, 2}));  // 21 bytes
  write_bytes(dir + "/big2.pgm", pgm_bytes("P2\n30000 30000\n65535\n", {'1', ' ', '2'}));
  for (const char* name : {"/big.pgm", "/big2.pgm"}) {
    const std::string m = in_small_address_space([&] { read_all(dir + name); });
    EXPECT_EQ(m.rfind("DataError: ", 0), 0u) << m;
    EXPECT_NE(m.find(dir + name), std::string::npos) << m;
    EXPECT_NE(m.find("truncated"), std::string::npos) << m;
  }
}

TEST(Hostile, TinyPngDeclaringHugeFrameIsRefusedBeforeAllocating) {
  const std::string dir = scratch();
  std::vector<unsigned char> p = make_png(1, 1, 6, 16, {1, 2, 3, 4});  // RGBA16
  set_png_size(p, 20000, 20000);  // 4e8 pixels: above the 2^28 ceiling
  write_bytes(dir + "/huge.png", p);
  std::string m = in_small_address_space([&] { read_all(dir + "/huge.png"); });
  EXPECT_EQ(m.rfind("DataError: ", 0), 0u) << m;
  EXPECT_NE(m.find(dir + "/huge.png"), std::string::npos) << m;
  EXPECT_NE(m.find("frame-size ceiling"), std::string::npos) << m;
  // Under the ceiling, deflate's 1032:1 bound still refuses 2.56e8 pixels in ~70 bytes.
  set_png_size(p, 16000, 16000);
  write_bytes(dir + "/deflate.png", p);
  m = in_small_address_space([&] { read_all(dir + "/deflate.png"); });
  EXPECT_EQ(m.rfind("DataError: ", 0), 0u) << m;
  EXPECT_NE(m.find("1032:1"), std::string::npos) << m;
  // The ceiling is the reader's option: a 1x1 image is refused with max_pixels 0.5 of it...
  write_bytes(dir + "/one.png", make_png(2, 2, 0, 8, {1, 2, 3, 4}));
  RawHints h;
  h.max_pixels = 3;
  expect_error<DataError>([&] { open_sequence(dir + "/one.png", h); },
                          {dir + "/one.png", "2x2 = 4 pixels", "ceiling of 3"});
  h.max_pixels = 4;
  EXPECT_NO_THROW(read_all(dir + "/one.png", h));
  h.max_pixels = 0;
  expect_error<InvalidArgument>([&] { open_sequence(dir + "/one.png", h); }, {"at least 1"});
}

TEST(Hostile, CraftedTiffDimensionsAndTilesAreRefusedBeforeAllocating) {
  const std::string dir = scratch();
  TiffPage pg;
  pg.width = 16;
  pg.height = 16;
  pg.bits = 16;
  pg.data.assign(16 * 16 * 2, 7);
  // Uncompressed, declaring 16000x16000 u16 (512 MB, under the ceiling) in a few hundred bytes.
  std::vector<unsigned char> t = make_tiff({pg}, false);
  set_tiff_tag(t, 256, 16000);
  set_tiff_tag(t, 257, 16000);
  write_bytes(dir + "/dims.tif", t);
  std::string m = in_small_address_space([&] { read_all(dir + "/dims.tif"); });
  EXPECT_EQ(m.rfind("DataError: ", 0), 0u) << m;
  EXPECT_NE(m.find(dir + "/dims.tif"), std::string::npos) << m;
  EXPECT_NE(m.find("but the file has only"), std::string::npos) << m;
  // Compressed (PackBits): the file size proves nothing, the ceiling refuses 40000x40000.
  pg.packbits = true;
  t = make_tiff({pg}, false);
  set_tiff_tag(t, 256, 40000);
  set_tiff_tag(t, 257, 40000);
  write_bytes(dir + "/packed.tif", t);
  m = in_small_address_space([&] { read_all(dir + "/packed.tif"); });
  EXPECT_EQ(m.rfind("DataError: ", 0), 0u) << m;
  EXPECT_NE(m.find("frame-size ceiling"), std::string::npos) << m;
  // A tile 5e7 rows long on a 16x16 page.
  pg.packbits = false;
  pg.tile = 16;
  t = make_tiff({pg}, false);
  set_tiff_tag(t, 323, 50000000);
  write_bytes(dir + "/tile.tif", t);
  m = in_small_address_space([&] { read_all(dir + "/tile.tif"); });
  EXPECT_EQ(m.rfind("DataError: ", 0), 0u) << m;
  EXPECT_NE(m.find("tile 16x50000000 is out of proportion"), std::string::npos) << m;
  // The untouched tiled file still reads.
  write_bytes(dir + "/ok.tif", make_tiff({pg}, false));
  EXPECT_NO_THROW(read_all(dir + "/ok.tif"));
}

TEST(Hostile, RawStreamFrameIsBoundedByTheCeiling) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  RawHints h{1 << 20, 2047, PixelType::f32};  // 2^31 pixels: 8 GiB for one frame buffer
  expect_error<DataError>([&] { open_raw_stream(f, h, "pipe"); }, {"pipe", "ceiling"});
  h.max_pixels = std::int64_t{1} << 32;
  h.width = 4;
  h.height = 4;
  EXPECT_NO_THROW(open_raw_stream(f, h, "pipe"));
  std::fclose(f);
}

TEST(Hostile, NegativeRawShapeSaysSo) {
  const std::string dir = scratch();
  write_bytes(dir + "/x.bin", std::vector<unsigned char>(64, 0));
  RawHints h;
  h.width = -32;
  h.height = 2;
  expect_error<InvalidArgument>([&] { open_sequence(dir + "/x.bin", h); },
                                {"must be positive", "-32x2"});
}

TEST(Hostile, FrameFolderRefusesDanglingLinksAndSubFolders) {
  const std::string dir = scratch();
  for (const char* sub : {"/link", "/sub"}) {
    const std::string d = dir + sub;
    fs::create_directories(d);
    write_bytes(d + "/f1.png", make_png(2, 2, 0, 8, {1, 2, 3, 4}));
    write_bytes(d + "/f3.png", make_png(2, 2, 0, 8, {1, 2, 3, 4}));
  }
  fs::create_symlink(dir + "/nowhere.png", dir + "/link/f2.png");
  fs::create_directories(dir + "/sub/f2.png");
  expect_error<DataError>([&] { open_sequence(dir + "/link"); },
                          {"f2.png", "dangling symbolic link"});
  expect_error<DataError>([&] { open_sequence(dir + "/sub"); }, {"f2.png", "is a folder"});
  // A link to a real image is a frame like any other.
  fs::remove(dir + "/link/f2.png");
  fs::create_symlink(dir + "/link/f1.png", dir + "/link/f2.png");
  EXPECT_EQ(open_sequence(dir + "/link")->info().frames, 3);
}

TEST(Hostile, NonFiniteCalibrationIsRefused) {
  const std::string dir = scratch();
  for (const float bad :
       {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    Calibration cal{Frame<float>(4, 3), Frame<float>(4, 3)};
    for (std::size_t i = 0; i < cal.gain.pixels(); ++i) {
      cal.gain.data()[i] = 1.0f;
      cal.offset.data()[i] = 0.0f;
    }
    cal.offset.data()[2 * 4 + 1] = bad;
    save_calibration(dir + "/cal.npy", cal);
    expect_error<DataError>([&] { load_calibration(dir + "/cal.npy"); },
                            {dir + "/cal.npy", "offset plane", "(1, 2)"});
  }
}

// The frames folder a child was writing when SIGKILL hit it (no handler runs): its name.
std::string killed_writers_temporary(const std::string& dir) {
  int ready[2];
  if (::pipe(ready) != 0) return {};
  const pid_t pid = ::fork();
  if (pid == 0) {
    auto w = create_sequence(dir + "/frames/", 2, 2, PixelType::u8);
    const std::vector<unsigned char> px{1, 2, 3, 4};
    w->write(make_view_u8(px, 2, 2));
    ssize_t k = ::write(ready[1], "x", 1);
    (void)k;
    for (;;) ::pause();
  }
  ::close(ready[1]);
  char c;
  const bool ok = ::read(ready[0], &c, 1) == 1;
  ::close(ready[0]);
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  if (!ok) return {};
  for (const auto& n : list_dir(dir))
    if (n.rfind(".frames.", 0) == 0) return n;
  return {};
}

void write_text(const std::string& path, const std::string& text) {
  write_bytes(path, std::vector<unsigned char>(text.begin(), text.end()));
}

const std::string kHexName = "0123456789abcdef0123456789abcdef";

// Issue "untrusted input, second pass", item 4: the sweep went by name and PID, deleting users'
// files and renaming their folders.
TEST(Hostile, StaleSweepRemovesOnlyWhatADeadIrnucProvablyMade) {
  const std::string dir = scratch();
  const std::string killed = killed_writers_temporary(dir);
  ASSERT_NE(killed, "") << "the killed writer left no named temporary";
  ASSERT_TRUE(fs::exists(dir + "/" + killed + "/frame_000000.png"));
  // Users' files in the old pattern (dead PIDs, or not PIDs at all): all kept, none renamed.
  write_bytes(dir + "/.mydata.tmp.2024.txt", {1});
  write_bytes(dir + "/.vim.tmp.12.swp", {2});
  fs::create_directories(dir + "/.photos.tmp.31337.x");
  write_bytes(dir + "/.photos.tmp.31337.x/a.jpg", {3});
  fs::create_directories(dir + "/.backup.tmp.4242.7.old");
  write_bytes(dir + "/.backup.tmp.4242.7.old/f", {4});
  // Our name shape without our marker, or with a marker that is not ours: kept.
  const std::string bare = ".a.irnuc-tmp." + kHexName, forged = ".b.irnuc-tmp." + kHexName;
  fs::create_directories(dir + "/" + bare);
  write_bytes(dir + "/" + bare + "/x", {5});
  fs::create_directories(dir + "/" + forged);
  write_text(dir + "/" + forged + "/.irnuc-temporary", "irnuc temporary\nsomething else\n");
  // A genuine marker whose lock a live process holds (a run in another PID namespace, whose
  // PID means nothing here): kept.
  const std::string held = ".c.irnuc-tmp." + kHexName;
  fs::create_directories(dir + "/" + held);
  write_text(dir + "/" + held + "/.irnuc-temporary", "irnuc temporary\n" + held + "\n");
  int locked[2];
  ASSERT_EQ(::pipe(locked), 0);
  const pid_t holder = ::fork();
  if (holder == 0) {
    const int fd = ::open((dir + "/" + held + "/.irnuc-temporary").c_str(), O_RDWR);
    if (fd >= 0 && ::flock(fd, LOCK_EX) == 0) {
      ssize_t k = ::write(locked[1], "x", 1);
      (void)k;
    }
    for (;;) ::pause();
  }
  ::close(locked[1]);
  char c;
  ASSERT_EQ(::read(locked[0], &c, 1), 1);
  ::close(locked[0]);

  auto w = create_sequence(dir + "/new.raw", 2, 2, PixelType::u8);
  const std::vector<unsigned char> px{1, 2, 3, 4};
  w->write(make_view_u8(px, 2, 2));
  w->commit();
  ::kill(holder, SIGKILL);
  ::waitpid(holder, nullptr, 0);
  EXPECT_EQ(list_dir(dir),
            (std::vector<std::string>{".a.irnuc-tmp." + kHexName, ".b.irnuc-tmp." + kHexName,
                                      ".backup.tmp.4242.7.old", ".c.irnuc-tmp." + kHexName,
                                      ".mydata.tmp.2024.txt", ".photos.tmp.31337.x",
                                      ".vim.tmp.12.swp", "new.raw"}));
  EXPECT_EQ(read_bytes(dir + "/.photos.tmp.31337.x/a.jpg"), std::vector<unsigned char>{3});
  EXPECT_EQ(read_bytes(dir + "/.backup.tmp.4242.7.old/f"), std::vector<unsigned char>{4});
  EXPECT_EQ(read_bytes(dir + "/" + bare + "/x"), std::vector<unsigned char>{5});

  // Its holder gone, the held one is a dead irnuc's: the next write removes it.
  auto w2 = create_sequence(dir + "/new2.raw", 2, 2, PixelType::u8);
  w2->write(make_view_u8(px, 2, 2));
  w2->commit();
  EXPECT_FALSE(fs::exists(dir + "/" + held));
}

// A commit that died between moving the old output folder aside and renaming the new one in:
// the aside copy (in a marked folder naming it) is put back, or dropped once replaced.
TEST(Hostile, StaleSweepPutsBackAnOutputFolderACrashedCommitMovedAside) {
  const std::string dir = scratch();
  for (const std::string dest : {"prev", "taken"}) {
    const std::string box = "." + dest + ".irnuc-tmp." + kHexName;
    fs::create_directories(dir + "/" + box + "/old");
    write_text(dir + "/" + box + "/.irnuc-temporary",
               "irnuc temporary\n" + box + "\naside " + dest + "\n");
    write_bytes(dir + "/" + box + "/old/frame_000000.png", {9});
  }
  fs::create_directories(dir + "/taken");
  write_bytes(dir + "/taken/frame_000000.png", {7});
  auto w = create_sequence(dir + "/new.raw", 2, 2, PixelType::u8);
  const std::vector<unsigned char> px{1, 2, 3, 4};
  w->write(make_view_u8(px, 2, 2));
  w->commit();
  EXPECT_EQ(list_dir(dir), (std::vector<std::string>{"new.raw", "prev", "taken"}));
  EXPECT_EQ(read_bytes(dir + "/prev/frame_000000.png"), std::vector<unsigned char>{9});
  EXPECT_EQ(read_bytes(dir + "/taken/frame_000000.png"), std::vector<unsigned char>{7});
}

// Replacing an output folder leaves neither the marker in it nor anything beside it.
TEST(Hostile, ReplacedOutputFolderHoldsNoMarker) {
  const std::string dir = scratch();
  const std::vector<unsigned char> px{1, 2, 3, 4};
  for (int round = 0; round < 2; ++round) {
    auto w = create_sequence(dir + "/frames/", 2, 2, PixelType::u8);
    w->write(make_view_u8(px, 2, 2));
    w->commit();
  }
  EXPECT_EQ(list_dir(dir), std::vector<std::string>{"frames"});
  EXPECT_EQ(list_dir(dir + "/frames"), std::vector<std::string>{"frame_000000.png"});
}

// SIGXFSZ and SIGXCPU (a file-size or CPU limit hit) clean up too (issue 21, item 7).
TEST(Hostile, SignalCleanupRemovesNamedTemporaries) {
  for (const int sig : {SIGTERM, SIGXFSZ, SIGXCPU}) {
    const std::string dir = scratch();
    // A child writes a frame folder (always a named temporary), then is sent `sig`.
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    const pid_t pid = ::fork();
    if (pid == 0) {
      remove_temporaries_on_signals();
      auto w = create_sequence(dir + "/frames/", 2, 2, PixelType::u8);
      const std::vector<unsigned char> px{1, 2, 3, 4};
      w->write(make_view_u8(px, 2, 2));
      auto f = create_sequence(dir + "/one.npy", 2, 2, PixelType::u8);
      f->write(make_view_u8(px, 2, 2));
      ssize_t k = ::write(ready[1], "x", 1);
      (void)k;
      for (;;) ::pause();
    }
    ::close(ready[1]);
    char c;
    ASSERT_EQ(::read(ready[0], &c, 1), 1);
    ::close(ready[0]);
    EXPECT_EQ(list_dir(dir).size(), 1u);  // the folder's temporary (the npy is unnamed)
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << sig << ": " << status;
    EXPECT_TRUE(list_dir(dir).empty()) << sig << ": " << list_dir(dir).front();
  }
}

TEST(Hostile, KilledWriterLeavesNoFileAndThePreviousOutput) {
  const std::string dir = scratch();
  write_bytes(dir + "/out.npy", {42});
  const pid_t pid = ::fork();
  if (pid == 0) {
    auto w = create_sequence(dir + "/out.npy", 64, 64, PixelType::f32);
    const Frame<float> fr(64, 64);
    for (int k = 0; k < 10; ++k) w->write(fr.view());
    ::kill(::getpid(), SIGKILL);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status));
  // O_TMPFILE: the kernel dropped the unnamed file; elsewhere the next write sweeps it.
  std::vector<std::string> left = list_dir(dir);
  if (left.size() > 1) {
    auto w = create_sequence(dir + "/other.raw", 2, 2, PixelType::u8);
    left = list_dir(dir);
  }
  EXPECT_EQ(left, std::vector<std::string>{"out.npy"});
  EXPECT_EQ(read_bytes(dir + "/out.npy"), std::vector<unsigned char>{42});
}

namespace {

// A state file by hand: header fields, JSON text and body, the CRC made valid.
std::vector<unsigned char> state_bytes(const std::string& json, std::size_t body_bytes,
                                       std::uint32_t w = 4, std::uint32_t h = 4) {
  std::vector<unsigned char> b = {'I', 'R', 'N', 'U', 'C', 'S', 'T', '\n'};
  put(b, 1, 4, false);
  put(b, w, 4, false);
  put(b, h, 4, false);
  put(b, 1, 8, false);
  put(b, json.size(), 4, false);
  append(b, json);
  b.resize(b.size() + body_bytes, 0);
  const std::uint32_t crc = crc32(b.data(), b.size());
  put(b, crc, 4, false);
  return b;
}

}  // namespace

// Issue 21, item 3: block counts were allocated before the size check (a 6 KB state reached
// 2.1 GB; eight declared 1 GiB blocks ended in a bad_alloc naming no file), and a deeply nested
// header cost 645 MB to parse. All are now quick refusals naming the file.
TEST(Hostile, StateFileDeclaringHugeBlocksIsRefusedBeforeAllocating) {
  const std::string dir = scratch();
  std::string blocks;
  for (int k = 0; k < 8; ++k)
    blocks += std::string(k ? "," : "") + R"({"name":"b)" + std::to_string(k) +
              R"(","type":"f64","count":134217728})";
  const std::string json = R"({"method":"kalman","params":{},"blocks":[)" + blocks + "]}";
  write_bytes(dir + "/big.irnuc", state_bytes(json, 6000));
  std::string m = in_small_address_space([&] { load_state_file(dir + "/big.irnuc"); });
  EXPECT_EQ(m.rfind("DataError: ", 0), 0u) << m;
  EXPECT_NE(m.find("big.irnuc"), std::string::npos) << m;
  EXPECT_NE(m.find("truncated"), std::string::npos) << m;
  // One block of 2^40 values in a 6 KB file.
  write_bytes(dir + "/one.irnuc",
              state_bytes(R"({"method":"kalman","params":{},"blocks":[{"name":"gain","type":)"
                          R"("f32","count":1099511627776}]})",
                          6000));
  m = in_small_address_space([&] { load_state_file(dir + "/one.irnuc"); });
  EXPECT_EQ(m.rfind("DataError: ", 0), 0u) << m;
  EXPECT_NE(m.find("one.irnuc"), std::string::npos) << m;
}

TEST(Hostile, StateFileNestedHeaderIsRefusedBeforeAllocating) {
  const std::string dir = scratch();
  // 1 MiB of '[' (the header cap): refused at the 5th level, well within 256 MB.
  const std::string deep(std::size_t{1} << 20, '[');
  write_bytes(dir + "/deep.irnuc", state_bytes(deep, 0));
  std::string m = in_small_address_space([&] { load_state_file(dir + "/deep.irnuc"); });
  EXPECT_EQ(m.rfind("DataError: ", 0), 0u) << m;
  EXPECT_NE(m.find("nests deeper"), std::string::npos) << m;
  // Beyond the cap: refused from the length alone.
  write_bytes(dir + "/long.irnuc", state_bytes(std::string((std::size_t{1} << 20) + 1, ' '), 0));
  m = in_small_address_space([&] { load_state_file(dir + "/long.irnuc"); });
  EXPECT_EQ(m.rfind("DataError: ", 0), 0u) << m;
  EXPECT_NE(m.find("implausibly long"), std::string::npos) << m;
}

// A zero-count block (memcpy from a null pointer before) loads as an empty block, and a state
// declaring a huge shape without a plane of it is refused before a corrector is allocated.
TEST(Hostile, StateFileZeroBlocksAndShapesWithoutPlanes) {
  const std::string dir = scratch();
  write_bytes(dir + "/zero.irnuc",
              state_bytes(R"({"method":"cs","params":{},"blocks":[{"name":"mean","type":"f64",)"
                          R"("count":0}]})",
                          0));
  const SavedState s = load_state_file(dir + "/zero.irnuc");
  ASSERT_EQ(s.planes.size(), 1u);
  EXPECT_EQ(s.planes[0].size(), 0u);
  write_bytes(dir + "/wide.irnuc",
              state_bytes(R"({"method":"kalman-robust","params":{},"blocks":[{"name":"gain",)"
                          R"("type":"f32","count":16}]})",
                          64, 40000, 40000));
  const std::string m = in_small_address_space(
      [&] { restore_corrector(load_state_file(dir + "/wide.irnuc"), {}, {}); });
  EXPECT_EQ(m.rfind("DataError: ", 0), 0u) << m;
  EXPECT_NE(m.find("no plane of its 40000x40000"), std::string::npos) << m;
}
