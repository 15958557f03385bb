// SPDX-License-Identifier: Apache-2.0
// The CLI with video: the Lynred video read directly (info, correct to .mp4), FFV1 round trips
// through convert, --display on PNG, and output extensions irnuc does not know (exit 1).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "irnuc/io.hpp"
#ifdef IRNUC_HAVE_VIDEO
#include "irnuc/video.hpp"
#endif

namespace fs = std::filesystem;
using namespace irnuc;
using irnuc::test::CliRun;

namespace {

class VideoCli : public irnuc::test::CliFixture {
 protected:
  std::vector<std::string> files() {
    std::vector<std::string> v;
    for (auto& e : fs::directory_iterator(dir)) {
      const std::string n = e.path().filename().string();
      if (n != "stdout.txt" && n != "stderr.txt") v.push_back(n);
    }
    std::sort(v.begin(), v.end());
    return v;
  }
};

}  // namespace

TEST_F(VideoCli, UnknownOutputExtensionExitsOneAndWritesNothing) {
  simulate(20);
  for (const char* out : {"out.xyz", "out.avi", "out.jpg", "out"}) {
    CliRun r = run(std::string("correct raw.npy --mask 5 -o ") + out);
    EXPECT_EQ(r.status, 1) << out << ": " << r.err;
    EXPECT_NE(r.err.find(out), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(".npy"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(".raw"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / out));
    EXPECT_EQ(run(std::string("convert raw.npy -o ") + out).status, 1);
  }
  EXPECT_EQ(run("correct raw.npy --mask 5 -o c.npy --display auto").status, 1);
  EXPECT_EQ(run("correct raw.npy --mask 5 -o c.npy --codec ffv1").status, 1);
  EXPECT_EQ(run("correct raw.npy --mask 5 -o c.png/ --display fixed:3").status, 1);
  EXPECT_EQ(files(), (std::vector<std::string>{"raw.npy", "truth.npy", "truth.npy.json"}));
  // The raw extensions still write raw.
  ASSERT_EQ(run("convert raw.npy -o raw.u16").status, 0);
  EXPECT_EQ(fs::file_size(dir / "raw.u16"), 20u * 32 * 24 * 2);
}

TEST_F(VideoCli, DisplayStretchOnPngFrames) {
  simulate(20);
  ASSERT_EQ(run("correct raw.npy --mask 5 -o plain/").status, 0);
  ASSERT_EQ(run("correct raw.npy --mask 5 --out-dtype u8 --display auto -o agc/").status, 0);
  auto r = open_sequence((dir / "agc").string());
  EXPECT_EQ(r->info().type, PixelType::u8);
  AnyConstView v;
  int lo = 255, hi = 0;
  while (r->next(v)) {
    const auto* p = static_cast<const std::uint8_t*>(v.data);
    for (int i = 0; i < v.width * v.height; ++i) {
      lo = std::min<int>(lo, p[i]);
      hi = std::max<int>(hi, p[i]);
    }
  }
  EXPECT_EQ(lo, 0);
  EXPECT_EQ(hi, 255);
}

#ifdef IRNUC_HAVE_VIDEO

// The Mpix/s of a run to an encoded video holds the encoder's time: the summary says it is over
// the whole run, and gives the correcting part apart from reading and encoding.
TEST_F(VideoCli, CorrectSummarySplitsCorrectingFromEncoding) {
  enable_video();
  simulate(20);
  CliRun r = run("correct raw.npy -o out.mp4");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::regex line(
      "irnuc correct: 20 frames 32x24 with kalman-robust in [0-9.]+ s \\([0-9.]+ Mpix/s over the "
      "whole run; setting up the method [0-9.]+ s of it, correcting [0-9.]+ s, [0-9.]+ Mpix/s; "
      "the rest opening and reading the input and encoding the video\\) -> out.mp4\n");
  EXPECT_TRUE(std::regex_search(r.err, line)) << r.err;
  r = run("correct raw.npy -o out.npy");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("Mpix/s over the whole run; setting up the method "), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("the rest opening and reading the input and writing the output) -> out.npy"),
            std::string::npos)
      << r.err;
}

TEST_F(VideoCli, Ffv1RoundTripThroughConvert) {
  enable_video();
  simulate(20);
  CliRun w = run("convert raw.npy --codec ffv1 -o raw.mkv");
  ASSERT_EQ(w.status, 0) << w.err;
  ASSERT_EQ(run("convert raw.mkv -o back.npy").status, 0);
  auto a = open_sequence((dir / "raw.npy").string());
  auto b = open_sequence((dir / "back.npy").string());
  AnyConstView va, vb;
  int n = 0;
  while (a->next(va)) {
    ASSERT_TRUE(b->next(vb));
    ASSERT_EQ(vb.type, PixelType::u16);
    ASSERT_EQ(std::memcmp(va.data, vb.data, 32 * 24 * 2), 0) << "frame " << n;
    ++n;
  }
  EXPECT_EQ(n, 20);
  EXPECT_FALSE(b->next(vb));
  CliRun i = run("info raw.mkv");
  EXPECT_EQ(i.status, 0);
  EXPECT_NE(i.out.find("u16"), std::string::npos) << i.out;
  EXPECT_EQ(run("convert raw.npy --codec ffv1 -o raw2.mp4").status, 1);
  EXPECT_FALSE(fs::exists(dir / "raw2.mp4"));
}

namespace {
// glibc's checking allocator (Debian's libc6 ships it): aborts on a write past a block's end
// that code outside the sanitizers' sight (FFmpeg's) made.
std::string malloc_debug_lib() {
  for (const char* d : {"/usr/lib/x86_64-linux-gnu", "/lib/x86_64-linux-gnu",
                        "/usr/lib/aarch64-linux-gnu", "/usr/lib64", "/usr/lib"}) {
    const fs::path p = fs::path(d) / "libc_malloc_debug.so.0";
    if (fs::exists(p)) return p.string();
  }
  return "";
}
}  // namespace

// swscale stores whole vectors: on a 4-pixel-wide paletted AVI it wrote past the end of the
// reader's frame (glibc's heap check aborted at exit; under ASan the fuzzer found a broken
// heap). The frames read must also equal ffmpeg's own gray decoding of them.
TEST_F(VideoCli, NarrowPalettedAndBgrVideoKeepTheHeapWhole) {
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg is not installed";
  const std::string dbg = malloc_debug_lib();
  if (dbg.empty()) GTEST_SKIP() << "glibc's libc_malloc_debug.so.0 is not installed";
  for (const char* size : {"4x12", "5x7", "33x9"})
    for (const char* pix : {"pal8", "bgr24"}) {
      const std::string name = std::string(pix) + size;
      ASSERT_EQ(ffmpeg(std::string("-f lavfi -i testsrc=size=") + size +
                       ":rate=10 -frames:v 3 -c:v rawvideo -pix_fmt " + pix + " " + name + ".avi"),
                0);
      ASSERT_EQ(ffmpeg("-i " + name + ".avi -f rawvideo -pix_fmt gray " + name + ".ref"), 0);
      const std::string cmd = "cd '" + dir.string() + "' && LD_PRELOAD='" + dbg +
                              "' GLIBC_TUNABLES=glibc.malloc.check=3 '" IRNUC_CLI "' -q convert " +
                              name + ".avi -o " + name + ".u8 2>err.txt";
      const int rc = std::system(cmd.c_str());
      ASSERT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0)
          << name << ": " << irnuc::test::slurp(dir / "err.txt");
      EXPECT_EQ(irnuc::test::slurp(dir / (name + ".u8")), irnuc::test::slurp(dir / (name + ".ref")))
          << name;
    }
}

// The peak resident memory of `irnuc ARGS...` run in `dir` (wait4's rusage of that child alone),
// in KiB; -1 when it did not exit with `status`.
long peak_kib(const fs::path& dir, std::vector<std::string> args, int status) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::chdir(dir.c_str()) != 0) ::_exit(127);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    std::vector<char*> argv{const_cast<char*>(IRNUC_CLI)};
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(IRNUC_CLI, argv.data());
    ::_exit(127);
  }
  int ws = 0;
  struct rusage ru {};
  if (pid < 0 || ::wait4(pid, &ws, 0, &ru) != pid) return -1;
  return WIFEXITED(ws) && WEXITSTATUS(ws) == status ? ru.ru_maxrss : -1;
}

// FFmpeg's stream probe decoded a first frame at the container's size before the reader checked
// it against --max-pixels (an 8192x8192 FFV1 frame of 17 kB: 137 MB resident, where a small
// video takes 40 MB). The probe's decoders now obey the ceiling, and the claim is refused first.
TEST_F(VideoCli, AFrameAboveTheCeilingIsRefusedBeforeTheProbeDecodesIt) {
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg is not installed";
  ASSERT_EQ(ffmpeg("-f lavfi -i color=black:size=8192x8192 -frames:v 1 -c:v ffv1 huge.mkv"), 0);
  ASSERT_EQ(ffmpeg("-f lavfi -i color=black:size=64x48 -frames:v 1 -c:v ffv1 small.mkv"), 0);
  CliRun r = run("info huge.mkv --max-pixels 1000000");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("huge.mkv: video frame 8192x8192 = 67108864 pixels is above the "
                       "frame-size ceiling of 1000000 pixels"),
            std::string::npos)
      << r.err;
  const long small = peak_kib(dir, {"info", "small.mkv"}, 0);
  const long huge = peak_kib(dir, {"info", "huge.mkv", "--max-pixels", "1000000"}, 2);
  ASSERT_GT(small, 0);
  ASSERT_GT(huge, 0);
  EXPECT_LT(huge, small + 48 * 1024) << "peak " << huge << " KiB against " << small << " KiB";
}

// A file is untrusted: an HLS playlist named .avi would have irnuc open the files it lists, and
// a codec no camera writes is refused by name.
TEST_F(VideoCli, OnlyVideoContainersAndCameraCodecsAreOpened) {
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg is not installed";
  ASSERT_EQ(ffmpeg("-f lavfi -i testsrc=size=32x16:rate=10 -frames:v 3 a.ts"), 0);
  std::ofstream(dir / "list.avi") << "#EXTM3U\n#EXT-X-TARGETDURATION:10\n#EXTINF:10,\nfile://"
                                  << (dir / "a.ts").string() << "\n#EXT-X-ENDLIST\n";
  EXPECT_EQ(run("info a.ts").status, 0);
  CliRun h = run("info list.avi");
  EXPECT_EQ(h.status, 2) << h.out << h.err;
  EXPECT_NE(h.err.find("list.avi: not a readable video"), std::string::npos) << h.err;
  EXPECT_NE(h.err.find("hls"), std::string::npos) << h.err;
  ASSERT_EQ(ffmpeg("-f lavfi -i testsrc=size=32x16:rate=10 -frames:v 3 -c:v snow s.nut"), 0);
  CliRun s = run("info s.nut");
  EXPECT_EQ(s.status, 2) << s.out << s.err;
  EXPECT_NE(s.err.find("s.nut: its codec 'snow' is not among the video decoders"),
            std::string::npos)
      << s.err;
}

TEST_F(VideoCli, LynredCarVideoDirectly) {
  const fs::path avi = fs::path(IRNUC_SHARED_DATA) / "lynred" / "car_origin_1.avi";
  if (!fs::exists(avi)) GTEST_SKIP() << "no real data at " << avi << " (../shared/data absent)";
  CliRun i = run("info '" + avi.string() + "'");
  ASSERT_EQ(i.status, 0) << i.err;
  EXPECT_NE(i.out.find("640 x 480"), std::string::npos) << i.out;
  EXPECT_NE(i.out.find("frames:  600"), std::string::npos) << i.out;
  CliRun c = run("correct '" + avi.string() + "' -o car.mp4 --stats car.csv");
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_EQ(lines(dir / "car.csv"), 601u);
  CliRun o = run("info car.mp4");
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_NE(o.out.find("640 x 480"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("frames:  600"), std::string::npos) << o.out;
  // The AGC uses the whole 8-bit range.
  EXPECT_NE(o.out.find("range:   0 .. 255"), std::string::npos) << o.out;
}

#endif

#ifdef IRNUC_HAVE_VIDEO
// Matroska keeps millisecond timestamps: a rate above 1000 fps is stored as 1000 fps, which
// correct and convert say, naming the rate asked for; an .mp4 or a 1000 fps .mkv is not warned.
TEST_F(VideoCli, MkvWarnsOfTheRateItCannotStore) {
  simulate(6);
  for (const std::string cmd : {"correct raw.npy --mask 5", "convert raw.npy"}) {
    CliRun r = run(cmd + " --fps 5000 -o fast.mkv");
    ASSERT_EQ(r.status, 0) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("warning: .mkv stores at most 1000 fps"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("not 5000"), std::string::npos) << cmd << ": " << r.err;
    for (const char* ok : {" --fps 5000 -o fast.mp4", " --fps 1000 -o ms.mkv"}) {
      r = run(cmd + ok);
      ASSERT_EQ(r.status, 0) << cmd << ok << ": " << r.err;
      EXPECT_EQ(r.err.find("warning"), std::string::npos) << cmd << ok << ": " << r.err;
    }
    // The input's own rate is checked alike.
    r = run(cmd.substr(0, cmd.find(' ')) + " fast.mp4 -o again.mkv");
    ASSERT_EQ(r.status, 0) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("not 5000"), std::string::npos) << cmd << ": " << r.err;
  }
}
#endif
