// SPDX-License-Identifier: Apache-2.0
// Command-line conventions (issue 20, items 8 and 9): usage for a bare `irnuc`, "did you mean"
// for a mistyped command, -q/--quiet, a progress line with percent and ETA on a terminal only,
// and the small oddities (ghost timeline message, bench defaults, Mpix/s frame counts).
#include <gtest/gtest.h>

#include <cstdlib>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "irnuc/corrector.hpp"

using irnuc::test::CliRun;
using irnuc::test::slurp;

namespace {

class Conventions : public irnuc::test::CliFixture {
 protected:
  // Runs `irnuc ARGS` with stderr on a pseudo-terminal (util-linux `script`); returns what the
  // terminal showed, or nullopt-like "" with skipped = true when `script` is missing.
  std::string on_terminal(const std::string& args, bool& skipped) {
    skipped = std::system("command -v script >/dev/null 2>&1") != 0;
    if (skipped) return "";
    const std::string inner = "'" IRNUC_CLI "' " + args;
    const std::string cmd = "cd '" + dir.string() + "' && script -qefc \"" + inner +
                            "\" /dev/null </dev/null >tty.txt 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return slurp(dir / "tty.txt");
  }
};

}  // namespace

TEST_F(Conventions, BareIrnucPrintsUsage) {
  const CliRun r = run("");
  EXPECT_EQ(r.status, 1);
  // The usage, with the subcommands, on stdout; not CLI11's "A subcommand is required".
  EXPECT_NE(r.out.find("Usage"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("correct"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("compare"), std::string::npos) << r.out;
  EXPECT_EQ(r.err.find("required"), std::string::npos) << r.err;
}

TEST_F(Conventions, MistypedCommandGetsAHint) {
  CliRun r = run("corect in.npy -o out.npy");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("did you mean correct?"), std::string::npos) << r.err;
  r = run("comprae in.npy");
  EXPECT_NE(r.err.find("did you mean compare?"), std::string::npos) << r.err;
  r = run("zzzzzzzz");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err.find("did you mean"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("irnuc --help"), std::string::npos) << r.err;
}

TEST_F(Conventions, QuietSilencesSummariesNotErrors) {
  CliRun r = run("simulate --size 32x24 --frames 20 -o raw.npy --truth t.npy -q");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  r = run("correct raw.npy -o c.npy");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("irnuc correct:"), std::string::npos) << r.err;
  r = run("correct raw.npy -o c.npy --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  r = run("-q correct raw.npy -o c.npy");  // before the subcommand as well
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  r = run("correct missing.npy -o c.npy -q");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("missing.npy"), std::string::npos) << r.err;
}

TEST_F(Conventions, ProgressShowsPercentAndEtaOnATerminalOnly) {
  // The run is held up for a second by a reader of its stdout that starts late, so it lasts
  // several 200 ms ticks however fast the machine is (a 1500-frame file took 0.17 s in CI).
  ASSERT_EQ(run("simulate --size 128x96 --frames 300 -o raw.npy --truth t.npy -q").status, 0);
  bool skipped = false;
  const std::string tty = on_terminal(
      "correct raw.npy -o - --method kalman --threads 1 | (sleep 1; cat >/dev/null)", skipped);
  if (skipped) GTEST_SKIP() << "util-linux script is not installed";
  EXPECT_TRUE(
      std::regex_search(tty, std::regex(R"(\d+/300 frames \(\d+ %\), \d+ fps, ETA \d+:\d\d)")))
      << tty;
  // Not a terminal: no progress line at all.
  const CliRun r = run("correct raw.npy -o c.npy --method kalman --threads 1");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("ETA"), std::string::npos) << r.err;
  // Quiet on a terminal: nothing either, however long the run.
  const std::string q = on_terminal(
      "correct raw.npy -o - --method kalman --threads 1 -q | (sleep 1; cat >/dev/null)", skipped);
  EXPECT_EQ(q.find("ETA"), std::string::npos) << q;
}

TEST_F(Conventions, GhostTimelineTooLongForTheFrames) {
  const CliRun r = run("simulate --scenario ghost --frames 300 -o raw.npy --truth t.npy");
  EXPECT_EQ(r.status, 1);
  // Said in the scenario's terms, with what to do, not as the empty range [301, 299].
  EXPECT_EQ(r.err.find("[301, 299]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("only 300 frames"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("at least 701 frames"), std::string::npos) << r.err;
  // The suggested timeline works.
  const std::regex suggested(R"((--ghost-stare-start \d+ --ghost-leave \d+ --ghost-resume \d+))");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.err, m, suggested)) << r.err;
  const CliRun ok = run("simulate --scenario ghost --frames 300 --size 32x32 " + m[1].str() +
                        " -o raw.npy --truth t.npy");
  EXPECT_EQ(ok.status, 0) << ok.err;
}

TEST_F(Conventions, BenchUsesTheMethodsDefaults) {
  // What is timed is what `irnuc correct` runs: each method's own mask, unless --mask is given
  // (--no-roofline: the triad pass would stream a few GB).
  for (const std::string name : {"kalman", "kalman-robust"}) {
    SCOPED_TRACE(name);
    const irnuc::MethodInfo& m = irnuc::method(name);
    double mask = -1;
    for (const auto& p : m.params)
      if (p.name == "mask" && p.default_value) mask = *p.default_value;
    ASSERT_GT(mask, 0);
    const std::string bench = "bench --method " + name +
                              " --size 64x48 --frames 2 --threads 1 "
                              "--no-roofline";
    const CliRun r = run(bench);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("mask " + std::to_string(static_cast<int>(mask)) + ","), std::string::npos)
        << r.out;
    const CliRun g = run(bench + " --mask 9");
    ASSERT_EQ(g.status, 0) << g.err;
    EXPECT_NE(g.out.find("mask 9,"), std::string::npos) << g.out;
  }
}

TEST_F(Conventions, EvaluateSceneLeakSitsWithCompareLeak) {
  ASSERT_EQ(run("simulate --size 48x40 --frames 100 -o raw.npy --truth t.npy -q").status, 0);
  ASSERT_EQ(run("correct raw.npy -o c.npy --method kalman -q").status, 0);
  const CliRun e = run("evaluate --test c.npy --raw raw.npy");
  ASSERT_EQ(e.status, 0) << e.err;
  const CliRun c = run("compare raw.npy --methods kalman");
  ASSERT_EQ(c.status, 0) << c.err;
  auto cells = [](const std::string& out, const std::string& first) {
    std::istringstream in(out);
    std::string l;
    while (std::getline(in, l))
      if (l.rfind(first, 0) == 0) {
        std::istringstream ls(l.substr(first.size()));
        std::vector<std::string> v;
        for (std::string x; ls >> x;) v.push_back(x);
        return v;
      }
    return std::vector<std::string>{};
  };
  // metric | raw first | corr first | raw last | corr last | ratio
  const auto leak = cells(e.out, "scene leak");
  ASSERT_EQ(leak.size(), 5u) << e.out;
  EXPECT_EQ(leak[0], "-");
  EXPECT_EQ(leak[2], "-");
  EXPECT_EQ(leak[4], "-") << "the leak is relative already: no ratio";
  // Under "corr last": the number compare's leak column shows for the same frames.
  const auto row = cells(c.out, "kalman ");
  ASSERT_EQ(row.size(), 12u) << c.out;  // ... leak, kept, map, loss
  EXPECT_EQ(leak[3], row[8].substr(0, row[8].find('*'))) << e.out << c.out;
}
