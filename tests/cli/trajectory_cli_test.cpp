// SPDX-License-Identifier: Apache-2.0
// `irnuc simulate --trajectory`: the true camera path as CSV, the Simulator's own numbers.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "irnuc/simulate.hpp"

namespace irnuc::test {
namespace {

class Trajectory : public CliFixture {};

std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

TEST_F(Trajectory, CsvHoldsTheSimulatorsCameraPathRowByRow) {
  const CliRun r =
      run("simulate --size 32x24 --frames 7 --seed 5 --motion slow -o raw.npy --truth truth.npy "
          "--trajectory path.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = read_csv(dir / "path.csv");
  ASSERT_EQ(rows.size(), 8u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"frame", "x", "y", "scale"}));
  // The same simulation in the library (what irnuc.simulate(trajectory=True) runs).
  SimulationParams p;
  p.width = 32;
  p.height = 24;
  p.frames = 7;
  p.seed = 5;
  p.motion = Motion::slow;
  Simulator sim(p);
  Frame<float> truth(32, 24);
  Frame<std::uint16_t> raw(32, 24);
  bool moved = false;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ASSERT_TRUE(sim.next(truth.view(), raw.view()));
    ASSERT_EQ(rows[i].size(), 4u) << "row " << i;
    EXPECT_EQ(rows[i][0], std::to_string(i - 1));
    // Shortest round-trip text: the values read back exactly.
    EXPECT_EQ(std::strtod(rows[i][1].c_str(), nullptr), sim.camera_x()) << "frame " << i - 1;
    EXPECT_EQ(std::strtod(rows[i][2].c_str(), nullptr), sim.camera_y()) << "frame " << i - 1;
    EXPECT_EQ(std::strtod(rows[i][3].c_str(), nullptr), sim.camera_scale()) << "frame " << i - 1;
    moved = moved || rows[i][1] != rows[1][1];
  }
  EXPECT_TRUE(moved) << "a slow pan over 7 frames moves the camera";
}

TEST_F(Trajectory, AnotherOutputOrAnInputIsRefusedAndNothingIsWritten) {
  simulate(3);
  for (const std::string path : {"out.npy", "t2.npy", "t2.npy.json", "./out.npy"}) {
    const CliRun r =
        run("simulate --size 32x24 --frames 3 -o out.npy --truth t2.npy --trajectory " + path);
    EXPECT_NE(r.status, 0) << path;
    EXPECT_NE(r.err.find("--trajectory"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.npy")) << path;
    EXPECT_FALSE(fs::exists(dir / "t2.npy")) << path;
  }
  const auto before = slurp(dir / "truth.npy");
  const CliRun r =
      run("simulate --size 32x24 --frames 3 --scene truth.npy -o out.npy --truth t2.npy "
          "--trajectory truth.npy");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("truth.npy"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir / "truth.npy"), before);
  EXPECT_FALSE(fs::exists(dir / "out.npy"));
}

}  // namespace
}  // namespace irnuc::test
