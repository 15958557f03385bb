// SPDX-License-Identifier: Apache-2.0
// `irnuc compare` end to end on a tiny simulated ghost sequence: table rows, CSV size, ghost
// excess, shared method flags, report files and usage errors.
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "irnuc/corrector.hpp"

using irnuc::test::CliRun;
using irnuc::test::slurp;
namespace fs = std::filesystem;

namespace {

class Compare : public irnuc::test::CliFixture {
 protected:
  // The table line of `method`, split into cells.
  static std::vector<std::string> row(const std::string& out, const std::string& method) {
    std::istringstream in(out);
    std::string l;
    while (std::getline(in, l)) {
      std::istringstream ls(l);
      std::vector<std::string> cells;
      std::string c;
      while (ls >> c) cells.push_back(c);
      if (!cells.empty() && cells[0] == method) return cells;
    }
    return {};
  }
};

}  // namespace

TEST_F(Compare, GhostSequenceTableCsvAndReport) {
  CliRun s =
      run("simulate --scenario ghost --size 48x48 --frames 400 --ghost-stare-start 100 "
          "--ghost-leave 250 --ghost-resume 300 -o raw.npy --truth truth.npy");
  ASSERT_EQ(s.status, 0) << s.err;
  ASSERT_TRUE(fs::exists(dir / "truth.npy.ghost.npy"));
  CliRun c =
      run("compare raw.npy --truth truth.npy --methods kalman:mask=15,kalman-dg:mask=15,cs "
          "--threads 1 --csv all.csv --report rep");
  ASSERT_EQ(c.status, 0) << c.err;
  for (const char* m : {"raw", "kalman", "kalman-dg", "cs"}) {
    const auto cells = row(c.out, m);
    ASSERT_EQ(cells.size(), 13u) << m << "\n" << c.out;
    // method rmse q roughness colnoise converge ghost Mpix/s sharp leak kept map loss
    EXPECT_NO_THROW(std::stod(cells[1])) << m;
    EXPECT_NO_THROW(std::stod(cells[6])) << "ghost excess of " << m << ": " << cells[6];
    if (std::string(m) != "raw") {
      EXPECT_GT(std::stod(cells[7]), 0) << m;
    }
  }
  EXPECT_LT(std::stod(row(c.out, "kalman-dg")[6]), std::stod(row(c.out, "kalman")[6]));
  EXPECT_EQ(row(c.out, "raw")[8], "1.000");  // the raw's sharpness over itself
  EXPECT_GT(std::stod(row(c.out, "kalman")[8]), 0.5);
  EXPECT_EQ(row(c.out, "raw")[9], "-");  // the raw has no correction
  EXPECT_GE(std::stod(row(c.out, "kalman")[9]), 0.0);
  // One header plus one line per frame for raw and each method.
  std::ifstream csv(dir / "all.csv");
  std::string header, l;
  std::getline(csv, header);
  EXPECT_EQ(header,
            "method,frame,rmse,q,uqi,psnr,roughness,colnoise,rownoise,ghost_region_error,sharpness,"
            "scene_leak");
  std::size_t n = 0, kalman_rows = 0;
  while (std::getline(csv, l)) {
    ++n;
    if (l.rfind("kalman,", 0) == 0) ++kalman_rows;
  }
  EXPECT_EQ(n, 400u * 4u);
  EXPECT_EQ(kalman_rows, 400u);
  EXPECT_TRUE(fs::exists(dir / "rep" / "metrics.csv"));
  const std::string js = slurp(dir / "rep" / "summary.json");
  EXPECT_NE(js.find("\"ghost_excess\""), std::string::npos);
  EXPECT_NE(js.find("\"mask\": 15.0"), std::string::npos) << js;  // kalman:mask=15 reached it
}

TEST_F(Compare, WithoutTruthAndUsageErrors) {
  ASSERT_EQ(run("simulate --size 32x24 --frames 40 -o raw.npy --truth truth.npy").status, 0);
  CliRun c = run("compare raw.npy --methods kalman-dg,highpass --summary-frames 20:40");
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_NE(c.out.find("frames 20..39"), std::string::npos) << c.out;
  EXPECT_EQ(row(c.out, "highpass").size(), 13u) << c.out;
  EXPECT_EQ(row(c.out, "highpass")[5], "-");  // no truth: no convergence
  EXPECT_EQ(run("compare raw.npy --methods kalman,no-such").status, 1);
  EXPECT_EQ(run("compare raw.npy --summary-frames 50:60").status, 1);
  EXPECT_EQ(run("compare raw.npy --methods kalman-dg --gate -3").status, 1);
  EXPECT_EQ(run("compare - --methods kalman").status, 1);
}

TEST_F(Compare, MethodParametersAreScopedPerMethod) {
  ASSERT_EQ(run("simulate --size 32x24 --frames 30 -o raw.npy --truth truth.npy").status, 0);
  // --mask means a different window to kalman and lms: refused, with the scoped form suggested.
  CliRun amb = run("compare raw.npy --methods kalman,lms:four-neighbor=0 --mask 7");
  EXPECT_EQ(amb.status, 1);
  EXPECT_NE(amb.err.find("kalman:mask=7"), std::string::npos) << amb.err;
  EXPECT_EQ(run("compare raw.npy --methods cs,highpass --mask 7").status, 1);  // nobody's
  EXPECT_EQ(run("compare raw.npy --methods kalman:mask=8").status, 1);         // even
  EXPECT_EQ(run("compare raw.npy --methods kalman:speed=1").status, 1);        // unknown
  EXPECT_EQ(run("compare raw.npy --methods kalman:mask").status, 1);           // no value
  EXPECT_EQ(run("compare raw.npy --methods lms:mask=9").status, 1);            // ignored by mode
  EXPECT_EQ(run("compare raw.npy --methods kalman,kalman").status, 1);
  CliRun ok =
      run("compare raw.npy --methods kalman:mask=7:alpha=0.999,lms:rate=0.05 --threads 1 "
          "--report rep");
  ASSERT_EQ(ok.status, 0) << ok.err;
  const std::string js = slurp(dir / "rep" / "summary.json");
  EXPECT_NE(js.find("\"mask\": 7.0"), std::string::npos) << js;
  EXPECT_NE(js.find("\"rate\": 0.05"), std::string::npos) << js;
  // The default list is the registry's, without the calibration-only method.
  CliRun all = run("compare raw.npy");
  ASSERT_EQ(all.status, 0) << all.err;
  for (const auto& m : irnuc::methods())
    EXPECT_EQ(row(all.out, m.name).empty(), m.needs_calibration) << m.name << "\n" << all.out;
}

TEST_F(Compare, VerdictAndTheRightWinners) {
  // Issue 20 item 3: without a truth, the table's best roughness and column noise go only to
  // methods that keep the scene, and the verdict names one of them, with why the others lose.
  ASSERT_EQ(run("simulate --size 64x48 --frames 300 --seed 4 -o raw.npy --truth truth.npy").status,
            0);
  CliRun c =
      run("compare raw.npy --methods kalman,kalman-robust,highpass,lms,cs --threads 1 "
          "--report rep");
  ASSERT_EQ(c.status, 0) << c.err;
  const std::vector<std::string> methods = {"kalman", "kalman-robust", "highpass", "lms", "cs"};
  auto value = [](const std::string& cell) { return std::stod(cell); };  // stops at '*'
  auto won = [](const std::string& cell) { return !cell.empty() && cell.back() == '*'; };
  // Columns: method rmse q roughness colnoise converge ghost Mpix/s sharp leak kept map loss.
  std::map<int, int> stars;
  for (const auto& m : methods) {
    const auto cells = row(c.out, m);
    ASSERT_EQ(cells.size(), 13u) << m << "\n" << c.out;
    for (int col : {3, 4, 8}) stars[col] += won(cells[col]);
    const bool keeps = value(cells[9]) <= 0.05 && std::abs(value(cells[8]) - 1) <= 0.05;
    if (won(cells[3]) || won(cells[4])) {
      EXPECT_TRUE(keeps) << m << " wins roughness or colnoise but follows the scene\n" << c.out;
    }
  }
  EXPECT_EQ(stars[8], 1) << c.out;  // the sharpness closest to 1
  EXPECT_LE(stars[3], 1);
  EXPECT_LE(stars[4], 1);
  for (const auto& cell : row(c.out, "raw")) EXPECT_FALSE(won(cell)) << "the raw never wins";
  // The verdict: a method that keeps the scene, and a reason for each of the others.
  const auto at = c.out.find("verdict: use ");
  ASSERT_NE(at, std::string::npos) << c.out;
  const std::string chosen = c.out.substr(at + 13, c.out.find(':', at + 13) - at - 13);
  const auto cells = row(c.out, chosen);
  ASSERT_EQ(cells.size(), 13u) << chosen << "\n" << c.out;
  EXPECT_LE(value(cells[9]), 0.05) << c.out;
  // It leaves the least pattern (roughness + column noise, each over the raw's) of the methods
  // kept, or about as little (5 %) with less leak.
  const auto raw = row(c.out, "raw");
  auto residual = [&](const std::vector<std::string>& r) {
    return value(r[3]) / value(raw[3]) + value(r[4]) / value(raw[4]);
  };
  double best = 1e300;
  for (const auto& m : methods) {
    const auto r = row(c.out, m);
    if (value(r[9]) <= 0.05 && std::abs(value(r[8]) - 1) <= 0.05 &&
        value(r[3]) <= 0.8 * value(raw[3]))
      best = std::min(best, residual(r));
  }
  EXPECT_LE(residual(cells), 1.05 * best + 1e-3) << c.out;  // + the table's rounding
  for (const auto& m : methods) {
    if (m != chosen) {
      EXPECT_NE(c.out.find("  not " + m + ": "), std::string::npos) << c.out;
    }
  }
  const std::string js = slurp(dir / "rep" / "verdict.json");
  EXPECT_NE(js.find("\"method\": \"" + chosen + "\""), std::string::npos) << js;
  EXPECT_NE(js.find("\"winners\""), std::string::npos) << js;
}

TEST_F(Compare, WithATruthTheVerdictIsWithinFivePercentOfTheLowestRmse) {
  // Issue "a verdict a user can trust": the lowest RMSE, or one within 5 % of it that keeps the
  // still scene, on a pan, a shaking and a still camera (with objects crossing).
  for (const char* motion : {"pan", "jitter", "still"}) {
    ASSERT_EQ(run(std::string("simulate --motion ") + motion +
                  " --size 64x48 --frames 240 --seed 5 -o raw.npy --truth truth.npy")
                  .status,
              0)
        << motion;
    CliRun c = run("compare raw.npy --truth truth.npy --threads 1");
    ASSERT_EQ(c.status, 0) << c.err;
    const auto at = c.out.find("verdict: use ");
    ASSERT_NE(at, std::string::npos) << motion << "\n" << c.out;
    const std::string chosen = c.out.substr(at + 13, c.out.find(':', at + 13) - at - 13);
    double lowest = 1e300;
    for (const auto& m : irnuc::methods()) {
      if (m.needs_calibration) continue;
      const auto r = row(c.out, m.name);
      ASSERT_EQ(r.size(), 13u) << m.name << "\n" << c.out;
      lowest = std::min(lowest, std::stod(r[1]));
    }
    const auto r = row(c.out, chosen);
    ASSERT_EQ(r.size(), 13u) << chosen << "\n" << c.out;
    EXPECT_LE(std::stod(r[1]), 1.05 * lowest) << motion << "\n" << c.out;
  }
}

TEST_F(Compare, AMethodThatBurnsAStillSceneInIsRuledOut) {
  // A fixed camera with people and vehicles crossing: highpass subtracts its own temporal
  // mean, so the still scene goes with the pattern. Its frame-to-frame measures cannot see it
  // (the still scene cancels in a difference); the still-scene measures must, without a truth.
  ASSERT_EQ(run("simulate --motion still --size 64x48 --frames 240 --seed 5 -o raw.npy --truth "
                "truth.npy")
                .status,
            0);
  CliRun c = run("compare raw.npy --methods kalman-robust,highpass --threads 1 --report rep");
  ASSERT_EQ(c.status, 0) << c.err;
  const auto hp = row(c.out, "highpass"), kr = row(c.out, "kalman-robust");
  ASSERT_EQ(hp.size(), 13u) << c.out;
  ASSERT_EQ(kr.size(), 13u) << c.out;
  // Columns 10..12: kept, map, loss. highpass's map is a negative copy of the scene.
  EXPECT_GT(std::stod(hp[11]), 0.5) << c.out;
  EXPECT_GT(std::stod(hp[12]), 0.25) << c.out;
  EXPECT_LT(std::stod(hp[10]), std::stod(kr[10])) << c.out;
  EXPECT_EQ(c.out.find("verdict: use highpass"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("  not highpass: its correction map is shaped like the still scene"),
            std::string::npos)
      << c.out;
  const std::string js = slurp(dir / "rep" / "summary.json");
  EXPECT_NE(js.find("\"scene_loss\""), std::string::npos) << js;
  EXPECT_NE(js.find("\"map_scene\""), std::string::npos) << js;
  EXPECT_NE(js.find("\"static_kept\""), std::string::npos) << js;
  EXPECT_NE(js.find("\"still_frames\""), std::string::npos) << js;
  EXPECT_NE(slurp(dir / "rep" / "verdict.json").find("\"max_scene_loss\""), std::string::npos);
}

TEST_F(Compare, OnACameraWithoutPatternNoMethodWorseThanTheRawIsNamed) {
  // The null test: gain 1, bias 0, only temporal noise. Every method can only move the frames
  // away from the truth; the verdict, with or without the truth, must not name one whose RMSE
  // is above the raw's, on a panning and on a still camera (objects crossing).
  for (const char* motion : {"pan", "still"}) {
    ASSERT_EQ(run(std::string("simulate --no-pattern 1 --motion ") + motion +
                  " --size 64x48 --frames 240 --seed 5 -o raw.npy --truth truth.npy")
                  .status,
              0)
        << motion;
    CliRun t = run("compare raw.npy --truth truth.npy --threads 1");
    ASSERT_EQ(t.status, 0) << t.err;
    const auto raw = row(t.out, "raw");
    ASSERT_EQ(raw.size(), 13u) << t.out;
    const double raw_rmse = std::stod(raw[1]);
    CliRun n = run("compare raw.npy --threads 1");
    ASSERT_EQ(n.status, 0) << n.err;
    for (const std::string& out : {t.out, n.out}) {
      const auto at = out.find("verdict: ");
      ASSERT_NE(at, std::string::npos) << motion << "\n" << out;
      if (out.compare(at, 13, "verdict: use ") != 0) continue;
      const std::string chosen = out.substr(at + 13, out.find(':', at + 13) - at - 13);
      const auto r = row(t.out, chosen);
      ASSERT_EQ(r.size(), 13u) << chosen << "\n" << t.out;
      EXPECT_LT(std::stod(r[1].substr(0, r[1].find('*'))), raw_rmse)
          << motion << ": the verdict names " << chosen << ", worse than the raw\n"
          << out << "\n"
          << t.out;
    }
    // With the truth the verdict says why none is named.
    EXPECT_NE(t.out.find("verdict: none of these methods: the lowest RMSE against the truth"),
              std::string::npos)
        << motion << "\n"
        << t.out;
  }
}
