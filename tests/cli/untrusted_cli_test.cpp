// SPDX-License-Identifier: Apache-2.0
// Untrusted input, second pass: the stale-temporary sweep spares every file that is not
// provably irnuc's; no command's output overwrites one of its inputs; a FIFO given as an input
// never hangs a run.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "irnuc/io.hpp"

namespace fs = std::filesystem;
using irnuc::test::CliRun;
using irnuc::test::slurp;

namespace {

class UntrustedCli : public irnuc::test::CliFixture {
 protected:
  void put(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
  }
  CliRun run_under_timeout(const std::string& args) {
    const std::string cmd = "cd '" + dir.string() + "' && timeout 30 '" IRNUC_CLI "' " + args +
                            " </dev/null >stdout.txt 2>stderr.txt";
    const int rc = std::system(cmd.c_str());
    return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(dir / "stdout.txt"),
            slurp(dir / "stderr.txt")};
  }
  // `args` must fail naming `victim`, which keeps its bytes.
  void expect_refused(const std::string& args, const std::string& victim) {
    SCOPED_TRACE(args);
    const std::string before = slurp(dir / victim);
    ASSERT_FALSE(before.empty());
    const CliRun r = run(args);
    EXPECT_NE(r.status, 0) << r.out << r.err;
    EXPECT_NE(r.err.find(victim), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("input"), std::string::npos) << r.err;
    EXPECT_EQ(slurp(dir / victim), before) << victim << " was overwritten";
  }
};

TEST_F(UntrustedCli, UsersFilesNamedLikeOldTemporariesSurviveAnOutputIntoTheirFolder) {
  simulate(4);
  put(dir / ".mydata.tmp.2024.txt", "mine");
  put(dir / ".vim.tmp.12.swp", "swap");
  put(dir / ".photos.tmp.31337.x" / "a.jpg", "photo");
  put(dir / ".backup.tmp.4242.7.old" / "f", "backup");
  for (const char* out : {"out.npy", "frames/"}) {
    const CliRun r = run(std::string("correct raw.npy -o ") + out);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  EXPECT_EQ(slurp(dir / ".mydata.tmp.2024.txt"), "mine");
  EXPECT_EQ(slurp(dir / ".vim.tmp.12.swp"), "swap");
  EXPECT_EQ(slurp(dir / ".photos.tmp.31337.x" / "a.jpg"), "photo");
  EXPECT_EQ(slurp(dir / ".backup.tmp.4242.7.old" / "f"), "backup");
  EXPECT_FALSE(fs::exists(dir / "backup")) << "a user's folder was renamed";
}

// An older irnuc's commit that died left ".NAME.tmp.PID.N.old": perhaps the previous output,
// perhaps not; a name proves nothing, so it is reported, never renamed.
TEST_F(UntrustedCli, AFolderAnOlderIrnucMovedAsideIsReportedNotRenamed) {
  simulate(3);
  put(dir / ".frames.tmp.4242.7.old" / "frame_000000.png", "previous");
  const CliRun r = run("correct raw.npy -o frames/");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("warning: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(".frames.tmp.4242.7.old looks like a previous"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir / ".frames.tmp.4242.7.old" / "frame_000000.png"), "previous");
  EXPECT_TRUE(fs::exists(dir / "frames" / "frame_000000.png"));
  // Once an output took its place there is nothing to say.
  const CliRun again = run("correct raw.npy -o frames/");
  EXPECT_EQ(again.err.find("looks like a previous"), std::string::npos) << again.err;
}

TEST_F(UntrustedCli, CalibrateRefusesToOverwriteTheColdOrHotFile) {
  simulate(4);  // the truth is the colder of the two here
  ASSERT_EQ(run("calibrate --cold truth.npy --hot raw.npy -o cal.npy").status, 0);
  expect_refused("calibrate --cold truth.npy --hot raw.npy -o truth.npy", "truth.npy");
  expect_refused("calibrate --cold truth.npy --hot raw.npy -o raw.npy", "raw.npy");
}

TEST_F(UntrustedCli, BadpixelsRefusesToOverwriteItsInput) {
  simulate(4);
  expect_refused("badpixels raw.npy -o raw.npy", "raw.npy");
}

TEST_F(UntrustedCli, EvaluateCsvRefusesToOverwriteTheTestTheTruthOrTheRaw) {
  simulate(4);
  fs::copy_file(dir / "raw.npy", dir / "test.npy");
  expect_refused("evaluate --truth truth.npy --test test.npy --csv test.npy", "test.npy");
  expect_refused("evaluate --truth truth.npy --test test.npy --csv truth.npy", "truth.npy");
  expect_refused("evaluate --test test.npy --raw raw.npy --csv raw.npy", "raw.npy");
}

TEST_F(UntrustedCli, CompareCsvRefusesToOverwriteTheInputOrTheTruth) {
  simulate(4);
  expect_refused("compare raw.npy --truth truth.npy --methods highpass --csv raw.npy", "raw.npy");
  expect_refused("compare raw.npy --truth truth.npy --methods highpass --csv truth.npy",
                 "truth.npy");
}

TEST_F(UntrustedCli, SimulateRefusesToOverwriteItsTemplateOrScene) {
  simulate(4);
  expect_refused("simulate --size 32x24 --frames 2 --fpn-template raw.npy -o raw.npy --truth t.npy",
                 "raw.npy");
  expect_refused("simulate --size 32x24 --frames 2 --fpn-template raw.npy -o x.npy --truth raw.npy",
                 "raw.npy");
  expect_refused("simulate --size 32x24 --frames 2 --scene truth.npy -o x.npy --truth truth.npy",
                 "truth.npy");
  expect_refused("simulate --size 32x24 --frames 2 --scene truth.npy -o truth.npy --truth t.npy",
                 "truth.npy");
}

// Issue item 10: the open came before the "not a regular file" check, and opening a FIFO that
// no one writes to waits forever.
TEST_F(UntrustedCli, AFifoWithNoWriterIsRefusedAtOnce) {
  simulate(3);
  ASSERT_EQ(::mkfifo((dir / "pipe.irnuc").c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo((dir / "pipe.npy").c_str(), 0600), 0);
  for (const std::string args :
       {"info pipe.irnuc", "info pipe.npy", "correct raw.npy --state-in pipe.irnuc -o o.npy",
        "correct raw.npy --state-in pipe.npy -o o.npy"}) {
    SCOPED_TRACE(args);
    const auto t0 = std::chrono::steady_clock::now();
    // timeout(1) ends a hang with 124, so a regression fails here instead of hanging the suite.
    const CliRun r = run_under_timeout(args);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_NE(r.status, 124) << "hung";
    EXPECT_NE(r.status, 0) << r.out;
    EXPECT_LT(s, 20.0);
    EXPECT_NE(r.err.find("pipe."), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "o.npy"));
}

}  // namespace

// A truth (or a reference-free test) holding no finite value is bad data, not bad usage:
// exit 2 naming the file and the frame, and no CSV.
TEST_F(UntrustedCli, EvaluateAndCompareRefuseAnAllNanTruthAsData) {
  ASSERT_EQ(run("simulate --size 32x24 --frames 4 --seed 1 -o raw.npy --truth truth.npy").status,
            0);
  {
    auto w = irnuc::create_sequence((dir / "nan.npy").string(), 32, 24, irnuc::PixelType::f32);
    irnuc::Frame<float> f(32, 24);
    for (int y = 0; y < 24; ++y)
      for (int x = 0; x < 32; ++x) f(x, y) = std::numeric_limits<float>::quiet_NaN();
    for (int k = 0; k < 4; ++k) w->write(irnuc::ConstView<float>(f.view()));
    w->commit();
  }
  for (const std::string args :
       {"evaluate --truth nan.npy --test raw.npy --csv m.csv",
        "evaluate --test nan.npy --csv m.csv",
        "compare raw.npy --truth nan.npy --methods highpass --csv m.csv"}) {
    const CliRun r = run(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("nan.npy"), std::string::npos) << args << ": " << r.err;
    EXPECT_NE(r.err.find("no finite value"), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / "m.csv")) << args;
  }
}

// The ghost sidecar beside a truth names frames; one that is a float (1e300, whose conversion
// to an integer is undefined), a fraction or text is refused as data naming the sidecar.
TEST_F(UntrustedCli, CompareRefusesAGhostSidecarWhoseFramesAreNotWholeNumbers) {
  ASSERT_EQ(run("simulate --scenario ghost --size 24x24 --frames 12 --ghost-stare-start 2 "
                "--ghost-leave 5 --ghost-resume 8 -o raw.npy --truth truth.npy")
                .status,
            0);
  const std::string good = slurp(dir / "truth.npy.json");
  const std::string key = "\"leave\": 5";
  const std::size_t at = good.find(key);
  ASSERT_NE(at, std::string::npos) << good;
  for (const std::string bad : {"1e300", "5.5", "\"5\"", "null"}) {
    std::string text = good;
    text.replace(at, key.size(), "\"leave\": " + bad);
    std::ofstream(dir / "truth.npy.json") << text;
    const CliRun r = run("compare raw.npy --truth truth.npy --methods highpass --csv m.csv");
    EXPECT_EQ(r.status, 2) << bad << "\n" << r.err;
    EXPECT_NE(r.err.find("truth.npy.json"), std::string::npos) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("ghost.leave"), std::string::npos) << bad << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / "m.csv")) << bad;
  }
}
