// SPDX-License-Identifier: Apache-2.0
// The CLI under faults: killed runs leave no temporary and keep the previous output; option and
// input mistakes get precise messages; empty inputs are handled alike by every command.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "cli_fixture.hpp"
#include "irnuc/io.hpp"

namespace fs = std::filesystem;
using namespace irnuc;
using irnuc::test::CliRun;
using irnuc::test::slurp;

namespace {

class HostileCli : public irnuc::test::CliFixture {
 protected:
  // Runs ARGS; holds when it exits with `status` and its stderr contains `says`.
  ::testing::AssertionResult fails_saying(const std::string& args, int status,
                                          const std::string& says) {
    const CliRun r = run(args);
    if (r.status == status && r.err.find(says) != std::string::npos)
      return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << args << ": exit " << r.status << " (want " << status
                                         << "), stderr without \"" << says << "\": " << r.err;
  }

  std::vector<std::string> listing() {
    std::vector<std::string> v;
    for (auto& e : fs::directory_iterator(dir)) v.push_back(e.path().filename().string());
    std::sort(v.begin(), v.end());
    return v;
  }

  // In a forked child: stdin becomes the read end of pipe p, the working folder becomes dir
  // (exit 99 if it cannot).
  void child_reads_pipe(const int p[2]) {
    ::dup2(p[0], 0);
    ::close(p[0]);
    ::close(p[1]);
    if (::chdir(dir.c_str()) != 0) ::_exit(99);
  }

  // Starts `irnuc correct - --width 32 --height 32 ARGS` in dir reading a pipe, feeds it
  // `frames` frames, waits until they are processed (the stats file would be written at the
  // end only), sends `sig` and returns the wait status.
  int correct_then_kill(const std::string& args, int sig, int frames = 40) {
    int p[2];
    if (::pipe(p) != 0) return -1;
    const pid_t pid = ::fork();
    if (pid == 0) {
      child_reads_pipe(p);
      const std::string cmd = std::string("exec '") + IRNUC_CLI +
                              "' correct - --width 32 --height 32 --dtype u16 " + args +
                              " 2>stderr.txt";
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(98);
    }
    ::close(p[0]);
    const std::vector<unsigned char> frame(32 * 32 * 2, 7);
    for (int k = 0; k < frames; ++k)
      if (::write(p[1], frame.data(), frame.size()) != static_cast<ssize_t>(frame.size())) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(400));  // it now waits for frame 40
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ::close(p[1]);
    return status;
  }
};

}  // namespace

TEST_F(HostileCli, KilledCorrectLeavesNoTemporaryAndKeepsThePreviousOutput) {
  for (const int sig : {SIGKILL, SIGTERM, SIGINT}) {
    SCOPED_TRACE(sig);
    fs::remove_all(dir);
    fs::create_directories(dir);
    {
      std::ofstream(dir / "out.npy") << "previous";
      std::ofstream(dir / "stats.csv") << "previous stats";
    }
    fs::create_directories(dir / "frames");
    std::ofstream(dir / "frames" / "frame_000000.png") << "previous frame";
    const int s1 = correct_then_kill("-o out.npy --stats stats.csv", sig);
    EXPECT_TRUE(WIFSIGNALED(s1) && WTERMSIG(s1) == sig) << s1 << " " << slurp(dir / "stderr.txt");
    const int s2 = correct_then_kill("-o frames/", sig);
    EXPECT_TRUE(WIFSIGNALED(s2) && WTERMSIG(s2) == sig) << s2;
    std::vector<std::string> left = listing();
    if (sig == SIGKILL) {
      // Nothing can run at SIGKILL: the unnamed files are gone with the process; the named
      // folder temporary is swept by the next run writing into this folder.
      CliRun r = run("simulate --size 8x8 --frames 2 -o small.npy --truth small_truth.npy");
      ASSERT_EQ(r.status, 0) << r.err;
      fs::remove(dir / "small.npy");
      fs::remove(dir / "small_truth.npy");
      fs::remove(dir / "small_truth.npy.json");
      fs::remove(dir / "stdout.txt");
      left = listing();
    }
    EXPECT_EQ(left, (std::vector<std::string>{"frames", "out.npy", "stats.csv", "stderr.txt"}));
    EXPECT_EQ(slurp(dir / "out.npy"), "previous");
    EXPECT_EQ(slurp(dir / "stats.csv"), "previous stats");
    EXPECT_EQ(slurp(dir / "frames" / "frame_000000.png"), "previous frame");
  }
}

TEST_F(HostileCli, UncompletedStdinRunCommitsNothingThenACompleteOneDoes) {
  // The same feeding, but stdin closes: the run finishes and its outputs appear.
  int p[2];
  ASSERT_EQ(::pipe(p), 0);
  const std::vector<unsigned char> frame(32 * 32 * 2, 7);
  const pid_t pid = ::fork();
  if (pid == 0) {
    child_reads_pipe(p);
    ::execl(IRNUC_CLI, IRNUC_CLI, "correct", "-", "--width", "32", "--height", "32", "-o",
            "out.npy", "--stats", "stats.csv", static_cast<char*>(nullptr));
    ::_exit(98);
  }
  ::close(p[0]);
  for (int k = 0; k < 5; ++k) ASSERT_EQ(::write(p[1], frame.data(), frame.size()), 2048);
  ::close(p[1]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  EXPECT_EQ(open_sequence((dir / "out.npy").string())->info().frames, 5);
  EXPECT_EQ(lines(dir / "stats.csv"), 6u);
}

TEST_F(HostileCli, NegativeShapeAndHeaderOptionsSayWhatIsWrong) {
  std::ofstream(dir / "x.bin") << std::string(64, '\0');
  CliRun r = run("info x.bin --width -32 --height 2");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("--width"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("not a known format"), std::string::npos) << r.err;
  r = run("info x.bin --width 4 --height 2 --file-header -1");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("--file-header"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("implausibly large"), std::string::npos) << r.err;
  EXPECT_TRUE(fails_saying("info x.bin --width 4 --height 2 --max-pixels 0", 1, "--max-pixels"));
}

TEST_F(HostileCli, MaxPixelsIsTheReadersCeiling) {
  ASSERT_EQ(run("simulate --size 16x8 --frames 3 -o a.npy --truth t.npy").status, 0);
  ASSERT_EQ(run("convert a.npy -o a.tif").status, 0);
  CliRun r = run("info a.tif --max-pixels 100");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("a.tif"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("16x8 = 128 pixels"), std::string::npos) << r.err;
  EXPECT_EQ(run("info a.tif --max-pixels 128").status, 0);
}

TEST_F(HostileCli, TwoInputsCannotBothBeStdin) {
  EXPECT_TRUE(
      fails_saying("evaluate --truth - --test - --width 4 --height 4", 1, "both read stdin"));
  EXPECT_TRUE(fails_saying("calibrate --cold - --hot - --width 4 --height 4 -o cal.npy", 1,
                           "both read stdin"));
}

TEST_F(HostileCli, ClosedStdinIsAnEmptyInputNotTheOutputTemporary) {
  // With fd 0 closed the first file opened would be fd 0: it must be /dev/null, never the
  // output's temporary read back as input.
  const std::string cmd = "cd '" + dir.string() +
                          "' && '" IRNUC_CLI
                          "' correct - --width 4 --height 4 -o out.raw <&- 2>stderr.txt";
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  const std::string err = slurp(dir / "stderr.txt");
  EXPECT_NE(err.find("holds no frames"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "out.raw"));
  // And a run with stdout closed still writes a correct file (nothing lands in it).
  ASSERT_EQ(run("simulate --size 8x8 --frames 4 -o a.npy --truth t.npy").status, 0);
  const std::string cmd2 = "cd '" + dir.string() +
                           "' && '" IRNUC_CLI
                           "' correct a.npy -o b.npy --stats s.csv >&- 2>stderr.txt";
  EXPECT_EQ(WEXITSTATUS(std::system(cmd2.c_str())), 0) << slurp(dir / "stderr.txt");
  EXPECT_EQ(open_sequence((dir / "b.npy").string())->info().frames, 4);
  EXPECT_EQ(lines(dir / "s.csv"), 5u);
}

TEST_F(HostileCli, EmptySequencesAreDescribedByInfoAndRefusedByTheOthers) {
  {
    auto w = create_sequence((dir / "empty.npy").string(), 8, 8, PixelType::u16);
    w->commit();
  }
  CliRun r = run("info empty.npy");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("frames:  0"), std::string::npos) << r.out;
  EXPECT_TRUE(fails_saying("correct empty.npy -o out.npy", 2, "holds no frames"));
  EXPECT_FALSE(fs::exists(dir / "out.npy"));
  EXPECT_TRUE(fails_saying("evaluate --test empty.npy", 2, "holds no frames"));
  EXPECT_TRUE(fails_saying("evaluate --test empty.npy --truth empty.npy", 2, "holds no frames"));
}

TEST_F(HostileCli, CraftedHugeHeaderIsAQuickDataErrorNamingTheFile) {
  // 21 bytes declaring 30000x30000: refused from the header, within a 300 MB address space.
  std::ofstream(dir / "big.pgm") << "P5\n30000 30000\n255\n\x01\x02";
  const std::string cmd =
      "cd '" + dir.string() + "' && ulimit -v 300000 && '" IRNUC_CLI "' info big.pgm 2>stderr.txt";
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  const std::string err = slurp(dir / "stderr.txt");
  EXPECT_NE(err.find("big.pgm"), std::string::npos) << err;
  EXPECT_NE(err.find("truncated"), std::string::npos) << err;
  EXPECT_EQ(err.find("bad_alloc"), std::string::npos) << err;
}

// Issue 21, item 2: an output that is an input (the same path, through a symlinked folder, a
// hard link) replaced the input with exit 0.
TEST_F(HostileCli, AnOutputThatIsAnInputIsRefused) {
  {
    auto w = create_sequence((dir / "x.npy").string(), 8, 8, PixelType::u16);
    const std::vector<std::uint16_t> px(64, 1000);
    for (int k = 0; k < 3; ++k) w->write(ConstView<std::uint16_t>{px.data(), 8, 8, 8});
    w->commit();
  }
  const std::string before = slurp(dir / "x.npy");
  fs::create_directories(dir / "in");
  fs::copy_file(dir / "x.npy", dir / "in" / "a.npy");
  fs::create_directory_symlink("in", dir / "alias");
  fs::create_hard_link(dir / "x.npy", dir / "hard.npy");
  for (const std::string args :
       {"correct x.npy -o x.npy", "correct x.npy -o ./x.npy", "correct in/a.npy -o alias/a.npy",
        "correct x.npy -o hard.npy", "correct x.npy -o out.npy --stats x.npy",
        "correct in/a.npy -o alias", "convert x.npy -o hard.npy"}) {
    const CliRun r = run(args);
    EXPECT_EQ(r.status, 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find("choose another output"), std::string::npos) << args << ": " << r.err;
  }
  EXPECT_EQ(slurp(dir / "x.npy"), before);
  EXPECT_EQ(slurp(dir / "in" / "a.npy"), before);
  EXPECT_TRUE(fs::is_symlink(dir / "alias"));
  // Resuming a state in place is allowed: the state is read whole before it is replaced.
  CliRun r = run("correct x.npy -o y.npy --method kalman --state-out s.irnuc");
  ASSERT_EQ(r.status, 0) << r.err;
  r = run("correct x.npy -o y.npy --method kalman --state-in s.irnuc --state-out s.irnuc");
  EXPECT_EQ(r.status, 0) << r.err;
}

// Issue 21, item 2: a file output given as a symlink replaced the link, not its target.
TEST_F(HostileCli, ASymlinkedFileOutputWritesToItsTarget) {
  {
    auto w = create_sequence((dir / "x.npy").string(), 8, 8, PixelType::u16);
    const std::vector<std::uint16_t> px(64, 1000);
    for (int k = 0; k < 3; ++k) w->write(ConstView<std::uint16_t>{px.data(), 8, 8, 8});
    w->commit();
  }
  fs::create_directories(dir / "store");
  std::ofstream(dir / "store" / "old.npy") << "old";
  fs::create_symlink("store/old.npy", dir / "link.npy");
  fs::create_symlink("store/new.npy", dir / "dangling.npy");
  CliRun r = run("correct x.npy -o link.npy");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir / "link.npy"));
  EXPECT_GT(fs::file_size(dir / "store" / "old.npy"), 100u);
  r = run("correct x.npy -o dangling.npy");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir / "dangling.npy"));
  EXPECT_GT(fs::file_size(dir / "store" / "new.npy"), 100u);
}

// Issue 21, item 3: the pipeline was allocated from the declared size before any frame arrived
// (3.7 GB from an empty stdin, 4.45 GB from a 2 KB y4m). Within 700 MB of address space both are
// now a plain "no frames" / truncation error naming the input.
TEST_F(HostileCli, AHugeDeclaredFrameCostsNothingUntilAFrameArrives) {
  auto limited = [&](const std::string& args) {
    const std::string cmd = "cd '" + dir.string() + "' && ulimit -v 700000 && '" IRNUC_CLI "' " +
                            args + " </dev/null >stdout.txt 2>stderr.txt";
    const int rc = std::system(cmd.c_str());
    return CliRun{WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, "", slurp(dir / "stderr.txt")};
  };
  // A budget that admits the declared size (the default budget refuses it before this point,
  // saying what it needs): what is tested is that nothing is allocated before a frame arrives.
  CliRun r =
      limited("correct - --width 8192 --height 8192 --dtype u16 -o out.npy --max-memory 64G");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("holds no frames"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("memory"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.npy"));
  std::string y4m = "YUV4MPEG2 W8192 H8192 F25:1 Ip A1:1 Cmono\nFRAME\n";
  y4m += std::string(2000, '\x40');
  std::ofstream(dir / "big.y4m", std::ios::binary) << y4m;
  r = limited("correct big.y4m -o out.npy --max-memory 64G");
  if (r.status == 1 && r.err.find("video") != std::string::npos)
    GTEST_SKIP() << "built without video support: " << r.err;
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("big.y4m"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("memory"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
}

// Issue 21, item 7: with --state-in and no --method the summary named the default method, and a
// state of an unknown method was an exit 1 naming no file.
TEST_F(HostileCli, StateInWithoutMethodNamesTheStatesMethodAndFileErrors) {
  {
    auto w = create_sequence((dir / "x.npy").string(), 8, 8, PixelType::u16);
    const std::vector<std::uint16_t> px(64, 1000);
    for (int k = 0; k < 3; ++k) w->write(ConstView<std::uint16_t>{px.data(), 8, 8, 8});
    w->commit();
  }
  CliRun r = run("correct x.npy -o y.npy --method highpass --state-out s.irnuc");
  ASSERT_EQ(r.status, 0) << r.err;
  r = run("correct x.npy -o z.npy --state-in s.irnuc");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("with highpass"), std::string::npos) << r.err;
  SavedState s = load_state_file((dir / "s.irnuc").string());
  s.method = "no-such-method";
  save_state_file((dir / "u.irnuc").string(), s);
  r = run("correct x.npy -o z2.npy --state-in u.irnuc");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("u.irnuc"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("unknown method"), std::string::npos) << r.err;
}
