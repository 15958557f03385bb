// SPDX-License-Identifier: Apache-2.0
// `irnuc correct --stats` writes the diagnostics each method declares, and the end-of-run notes
// of the declared rules (kalman-mr on a still camera) reach the user.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "irnuc/corrector.hpp"
#include "irnuc/io.hpp"
#include "irnuc/two_point.hpp"

using namespace irnuc;
using irnuc::test::CliRun;
using irnuc::test::slurp;

namespace {

class DiagnosticsCli : public irnuc::test::CliFixture {
 protected:
  // The stats CSV as its header and its rows of cells.
  struct Csv {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
  };
  static std::vector<std::string> cells(const std::string& line) {
    std::vector<std::string> v;
    std::stringstream s(line);
    std::string c;
    while (std::getline(s, c, ',')) v.push_back(c);
    return v;
  }
  Csv read_csv(const std::string& name) {
    std::stringstream in(slurp(dir / name));
    Csv c;
    std::string line;
    if (std::getline(in, line)) c.header = cells(line);
    while (std::getline(in, line)) c.rows.push_back(cells(line));
    return c;
  }
  static std::vector<std::string> expected_header(const MethodInfo& m, bool probe) {
    std::vector<std::string> h{"frame"};
    for (const auto& d : reported_diagnostics(m, probe)) h.push_back(d.column());
    return h;
  }
  // A 32x24 calibration for two-point (gain 1, offset 0 everywhere but a gentle ramp).
  void write_calibration() {
    Calibration cal{Frame<float>(32, 24), Frame<float>(32, 24)};
    for (std::size_t i = 0; i < cal.gain.pixels(); ++i) {
      cal.gain.data()[i] = 1.0f + 0.001f * static_cast<float>(i % 11);
      cal.offset.data()[i] = 0;
    }
    save_calibration((dir / "cal.npy").string(), cal);
  }
};

// Every method's CSV is "frame" and then exactly its declared columns (the probe ones with
// --probe), each holding a finite value on some frame: no column is there for another method.
TEST_F(DiagnosticsCli, EveryMethodWritesItsDeclaredColumns) {
  simulate(20);
  write_calibration();
  for (const auto& m : methods()) {
    for (bool probe : {false, true}) {
      if (probe && !m.probe) continue;
      const std::string csv = m.name + (probe ? "-probe" : "") + ".csv";
      CliRun r = run("correct raw.npy -o out.npy --method " + m.name + " --stats " + csv +
                     (probe ? " --probe 3,4" : "") +
                     (m.needs_calibration ? " --calibration cal.npy" : ""));
      ASSERT_EQ(r.status, 0) << m.name << ": " << r.err;
      const Csv c = read_csv(csv);
      EXPECT_EQ(c.header, expected_header(m, probe)) << m.name;
      ASSERT_EQ(c.rows.size(), 20u) << m.name;
      for (std::size_t j = 1; j < c.header.size(); ++j) {
        bool finite = false;
        for (const auto& row : c.rows) {
          ASSERT_EQ(row.size(), c.header.size()) << m.name;
          finite = finite || std::isfinite(std::stod(row[j]));
        }
        EXPECT_TRUE(finite) << m.name << ": column " << c.header[j] << " is all NaN";
      }
    }
  }
}

// The Kalman columns keep their names and order, which `irnuc report` and existing readers of
// the CSV rely on.
TEST_F(DiagnosticsCli, KalmanColumnsKeepTheirOrder) {
  simulate(8);
  ASSERT_EQ(run("correct raw.npy -o out.npy --method kalman --stats k.csv --probe 1,1").status, 0);
  EXPECT_EQ(
      read_csv("k.csv").header,
      (std::vector<std::string>{"frame", "mean_p_gain", "mean_p_bias", "mean_k_gain", "mean_k_bias",
                                "probe_p_gain", "probe_p_bias", "probe_k_gain", "probe_k_bias"}));
}

// kalman-mr's own values reach the CSV, every one finite (the four Kalman columns it never had
// were NaN).
TEST_F(DiagnosticsCli, KalmanMrWritesItsOwnDiagnostics) {
  simulate(20);
  ASSERT_EQ(run("correct raw.npy --method kalman-mr --stats s.csv -o out.npy").status, 0);
  const Csv c = read_csv("s.csv");
  EXPECT_NE(std::find(c.header.begin(), c.header.end(), "shift_dx"), c.header.end());
  EXPECT_NE(std::find(c.header.begin(), c.header.end(), "learnt"), c.header.end());
  EXPECT_EQ(std::find(c.header.begin(), c.header.end(), "mean_p_gain"), c.header.end());
  for (const auto& row : c.rows)
    for (const auto& v : row) EXPECT_TRUE(std::isfinite(std::stod(v))) << v;
}

// A still camera: kalman-mr gates every frame, and says so at the end; a panning one learns and
// gets no such note.
TEST_F(DiagnosticsCli, KalmanMrSaysWhenItLearnsNothing) {
  CliRun r =
      run("simulate --size 64x48 --frames 30 --seed 2 --motion still -o still.npy "
          "--truth t.npy");
  ASSERT_EQ(r.status, 0) << r.err;
  r = run("correct still.npy --method kalman-mr -o out.npy");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("note: kalman-mr: no usable shift in 100 % of frames: the camera hardly "
                       "moves"),
            std::string::npos)
      << r.err;
  // The default pan accelerates from rest: over 200 frames most of them move enough.
  r = run("simulate --frames 200 --seed 1 --motion pan -o pan.npy --truth t2.npy");
  ASSERT_EQ(r.status, 0) << r.err;
  r = run("correct pan.npy --method kalman-mr -o out.npy");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("no usable shift"), std::string::npos) << r.err;
  // Other methods declare no such rule.
  r = run("correct still.npy --method kalman -o out.npy");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("no usable shift"), std::string::npos) << r.err;
}

// `irnuc methods` shows the declared diagnostics with their units.
TEST_F(DiagnosticsCli, MethodsListsDiagnostics) {
  CliRun r = run("methods kalman-mr");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("diagnostics (--stats columns)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("shift_error"), std::string::npos) << r.out;
  r = run("methods kalman --markdown");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("| `mean_p_bias` | DN^2 |"), std::string::npos) << r.out;
}

// structured's registered camera position is the simulator's trajectory minus frame 0's (same
// sign), on every frame of a pan with no pattern to pull it toward zero; a frame it cannot
// register (a flat one) reports NaN.
TEST_F(DiagnosticsCli, StructuredPositionIsTheTrueDisplacementSinceFrameZero) {
  ASSERT_EQ(run("simulate --size 96x72 --frames 60 --seed 3 --no-pattern 1 -o raw.npy --truth "
                "t.npy --trajectory path.csv")
                .status,
            0);
  ASSERT_EQ(run("correct raw.npy --method structured --stats s.csv -o out.npy").status, 0);
  const Csv path = read_csv("path.csv"), c = read_csv("s.csv");
  const auto col = [](const Csv& t, const std::string& name) {
    const auto it = std::find(t.header.begin(), t.header.end(), name);
    EXPECT_NE(it, t.header.end()) << name;
    return static_cast<std::size_t>(it - t.header.begin());
  };
  const std::size_t tx = col(path, "x"), ty = col(path, "y");
  const std::size_t px = col(c, "position_x"), py = col(c, "position_y");
  ASSERT_EQ(c.rows.size(), 60u);
  ASSERT_EQ(path.rows.size(), 60u);
  double moved = 0;
  for (std::size_t i = 0; i < c.rows.size(); ++i) {
    const double dx = std::stod(path.rows[i][tx]) - std::stod(path.rows[0][tx]);
    const double dy = std::stod(path.rows[i][ty]) - std::stod(path.rows[0][ty]);
    EXPECT_NEAR(std::stod(c.rows[i][px]), dx, 0.25) << "frame " << i;
    EXPECT_NEAR(std::stod(c.rows[i][py]), dy, 0.25) << "frame " << i;
    moved = std::max(moved, std::hypot(dx, dy));
  }
  EXPECT_GT(moved, 3.0) << "the camera must move for the test to tell";
  {
    auto w = create_sequence((dir / "flat.npy").string(), 32, 24, PixelType::u16);
    Frame<std::uint16_t> f(32, 24);
    std::fill(f.data(), f.data() + f.pixels(), std::uint16_t{1000});
    for (int k = 0; k < 4; ++k) w->write(ConstView<std::uint16_t>(f.view()));
    w->commit();
  }
  ASSERT_EQ(run("correct flat.npy --method structured --stats f.csv -o fo.npy").status, 0);
  const Csv f = read_csv("f.csv");
  ASSERT_EQ(f.rows.size(), 4u);
  EXPECT_EQ(std::stod(f.rows[0][col(f, "position_x")]), 0.0);
  for (std::size_t i = 1; i < f.rows.size(); ++i) {
    EXPECT_TRUE(std::isnan(std::stod(f.rows[i][col(f, "position_x")]))) << "frame " << i;
    EXPECT_TRUE(std::isnan(std::stod(f.rows[i][col(f, "position_y")]))) << "frame " << i;
  }
}

}  // namespace
