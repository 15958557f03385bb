// SPDX-License-Identifier: Apache-2.0
// `irnuc correct --state-in/--state-out` and `irnuc info` on a state: a split run equals one
// run bit for bit; a state that does not fit is refused (exit 2, the file named, nothing
// written); a calibration warm-starts a Kalman method.
#include <cmath>
#include <cstring>
#include <vector>

#include "cli_fixture.hpp"
#include "irnuc/io.hpp"

namespace irnuc::test {
namespace {

class StateCli : public CliFixture {
 protected:
  // Writes frames [a, b) of `src` to `dst` (npy, u16).
  void slice(const std::string& src, const std::string& dst, long long a, long long b) {
    auto r = open_sequence((dir / src).string());
    auto w =
        create_sequence((dir / dst).string(), r->info().width, r->info().height, PixelType::u16);
    AnyConstView v;
    for (long long i = 0; r->next(v); ++i)
      if (i >= a && i < b) w->write(v);
    w->commit();
  }
  std::vector<std::vector<float>> frames(const std::string& path) {
    auto r = open_sequence((dir / path).string());
    std::vector<std::vector<float>> out;
    AnyConstView v;
    while (r->next(v)) {
      const auto f = v.as<float>();
      std::vector<float> d(static_cast<std::size_t>(f.width) * f.height);
      for (int y = 0; y < f.height; ++y)
        std::memcpy(d.data() + static_cast<std::size_t>(y) * f.width, f.row(y), f.width * 4);
      out.push_back(std::move(d));
    }
    return out;
  }
};

TEST_F(StateCli, SplitRunEqualsOneRun) {
  ASSERT_EQ(run("simulate --size 32x24 --frames 1000 -o all.npy --truth t.npy").status, 0);
  slice("all.npy", "a.npy", 0, 500);
  slice("all.npy", "b.npy", 500, 1000);
  for (const std::string m : {"kalman-robust", "kalman", "gated-lms"}) {
    SCOPED_TRACE(m);
    const std::string meth = " --method " + m + " --out-dtype f32";
    ASSERT_EQ(run("correct all.npy -o whole.npy" + meth).status, 0);
    CliRun r = run("correct a.npy -o a_out.npy --state-out s.irnuc" + meth);
    ASSERT_EQ(r.status, 0) << r.err;
    // The state's method is used when --method is not given.
    r = run("correct b.npy -o b_out.npy --out-dtype f32 --state-in s.irnuc --state-out s2.irnuc");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto whole = frames("whole.npy"), b = frames("b_out.npy");
    ASSERT_EQ(whole.size(), 1000u);
    ASSERT_EQ(b.size(), 500u);
    for (std::size_t i = 0; i < 500; ++i)
      ASSERT_EQ(std::memcmp(b[i].data(), whole[500 + i].data(), b[i].size() * 4), 0)
          << "frame " << 500 + i;
    r = run("info s2.irnuc");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("method:  " + m), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("frames:  1000 seen"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("32 x 24"), std::string::npos) << r.out;
  }
}

TEST_F(StateCli, ResumeWithFramesEqualsOneRun) {
  // Issue 20 item 2: the same file, resumed with --frames A: --state-in, is one long run.
  ASSERT_EQ(run("simulate --size 32x24 --frames 600 -o all.npy --truth t.npy").status, 0);
  for (const std::string m : {"kalman-robust", "kalman"}) {
    SCOPED_TRACE(m);
    const std::string meth = " --method " + m + " --out-dtype f32";
    ASSERT_EQ(run("correct all.npy -o whole.npy" + meth).status, 0);
    CliRun r = run("correct all.npy --frames 0:300 -o a.npy --state-out s.irnuc" + meth);
    ASSERT_EQ(r.status, 0) << r.err;
    r = run("correct all.npy --frames 300: -o b.npy --state-in s.irnuc --state-out s2.irnuc" +
            meth);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto whole = frames("whole.npy"), b = frames("b.npy");
    ASSERT_EQ(b.size(), 300u);
    for (std::size_t i = 0; i < 300; ++i)
      ASSERT_EQ(std::memcmp(b[i].data(), whole[300 + i].data(), b[i].size() * 4), 0)
          << "frame " << 300 + i;
    r = run("info s2.irnuc");
    EXPECT_NE(r.out.find("frames:  600 seen"), std::string::npos) << r.out;
    // A range after the state's end: frames 300..399 are learned (not output), 0..299 are not
    // fed again.
    r = run("correct all.npy --frames 400: -o c.npy --state-in s.irnuc" + meth);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto c = frames("c.npy");
    ASSERT_EQ(c.size(), 200u);
    for (std::size_t i = 0; i < 200; ++i)
      ASSERT_EQ(std::memcmp(c[i].data(), whole[400 + i].data(), c[i].size() * 4), 0)
          << "frame " << 400 + i;
  }
  // A range that overlaps the frames the state has seen: a usage error saying so, nothing out.
  CliRun r = run("correct all.npy --frames 200: -o o.npy --state-in s.irnuc");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("s.irnuc"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("300"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--frames 300:"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "o.npy"));
  // --start-at-range feeds the range into the state whatever it has seen (e.g. another file).
  r = run("correct all.npy --frames 200:250 --start-at-range -o o.npy --state-in s.irnuc");
  EXPECT_EQ(r.status, 0) << r.err;
}

TEST_F(StateCli, RefusedStatesLeaveNothingBehind) {
  ASSERT_EQ(run("simulate --size 32x24 --frames 20 -o a.npy --truth t.npy").status, 0);
  ASSERT_EQ(run("simulate --size 16x24 --frames 5 -o small.npy --truth ts.npy").status, 0);
  ASSERT_EQ(run("correct a.npy -o o.npy --method kalman --state-out s.irnuc").status, 0);
  const std::string good = slurp(dir / "s.irnuc");
  {
    std::ofstream(dir / "cut.irnuc", std::ios::binary) << good.substr(0, good.size() - 50);
    std::string flip = good;
    flip[flip.size() / 2] ^= 1;
    std::ofstream(dir / "flip.irnuc", std::ios::binary) << flip;
  }
  struct Case {
    std::string args, needle;
  };
  const std::vector<Case> cases = {
      {"small.npy --state-in s.irnuc", "16x24"},
      {"a.npy --method kalman-dg --state-in s.irnuc", "method kalman"},
      {"a.npy --method kalman --mask 15 --state-in s.irnuc", "mask"},
      {"a.npy --state-in cut.irnuc", "truncated"},
      {"a.npy --state-in flip.irnuc", "checksum"},
  };
  for (const auto& c : cases) {
    fs::remove(dir / "x.npy");
    CliRun r = run("correct " + c.args + " -o x.npy --state-out s.irnuc");
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(".irnuc"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / "x.npy")) << c.args;
    EXPECT_EQ(slurp(dir / "s.irnuc"), good) << c.args << ": the state was overwritten";
  }
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".irnuc-tmp."), std::string::npos) << e.path();
}

TEST_F(StateCli, CalibrationWarmStart) {
  ASSERT_EQ(run("simulate --size 32x24 --frames 40 -o a.npy --truth t.npy").status, 0);
  // Uniform blackbody sequences seen through a per-pixel gain and offset.
  auto make = [&](const std::string& name, double level) {
    auto wr = create_sequence((dir / name).string(), 32, 24, PixelType::u16);
    Frame<std::uint16_t> f(32, 24);
    for (int k = 0; k < 4; ++k) {
      for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 32; ++x)
          f(x, y) = static_cast<std::uint16_t>(
              std::lround((1.0 + 0.01 * ((x * 7 + y * 3) % 9 - 4)) * level + 5 * (x % 4) + k % 2));
      wr->write(ConstView<std::uint16_t>(f.view()));
    }
    wr->commit();
  };
  make("cold.npy", 3000);
  make("hot.npy", 9000);
  CliRun r = run("calibrate --cold cold.npy --hot hot.npy -o cal.npy");
  ASSERT_EQ(r.status, 0) << r.err;
  r = run("correct a.npy -o w.npy --method kalman --state-in cal.npy --state-out w.irnuc");
  ASSERT_EQ(r.status, 0) << r.err;
  r = run("correct a.npy -o c.npy --method kalman --state-out c.irnuc");
  ASSERT_EQ(r.status, 0) << r.err;
  const SavedState w = load_state_file((dir / "w.irnuc").string()),
                   c = load_state_file((dir / "c.irnuc").string());
  // The warm start keeps P small: its mean gain variance stays below the cold start's.
  auto mean = [](const SavedState& s, const char* name) {
    const StatePlane* p = s.find(name);
    double sum = 0;
    for (float v : p->f32) sum += v;
    return sum / static_cast<double>(p->f32.size());
  };
  EXPECT_LT(mean(w, "p-gain"), mean(c, "p-gain"));
  // Not for a method without a Kalman state.
  r = run("correct a.npy -o l.npy --method lms --state-in cal.npy");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("warm start"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace irnuc::test
