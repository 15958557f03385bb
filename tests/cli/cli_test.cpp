// SPDX-License-Identifier: Apache-2.0
// End-to-end tests of the irnuc command-line tool on tiny data: exit statuses, outputs, errors.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_fixture.hpp"
#include "irnuc/io.hpp"
#include "irnuc/two_point.hpp"

namespace fs = std::filesystem;
using namespace irnuc;
using irnuc::test::CliRun;
using irnuc::test::slurp;

namespace {

class Cli : public irnuc::test::CliFixture {
 protected:
  std::vector<std::string> leftovers() {
    std::vector<std::string> v;
    for (auto& e : fs::directory_iterator(dir)) {
      const std::string n = e.path().filename().string();
      if (n.find(".tmp") != std::string::npos) v.push_back(n);
    }
    return v;
  }
};

}  // namespace

TEST_F(Cli, HelpAndUsageErrors) {
  EXPECT_EQ(run("--help").status, 0);
  CliRun r = run("correct --method kalman --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("--noise-var"), std::string::npos);
  EXPECT_NE(r.out.find("--mask"), std::string::npos);
  EXPECT_EQ(run("no-such-command").status, 1);
  EXPECT_EQ(run("correct").status, 1);  // IN and -o are required
}

TEST_F(Cli, SimulateInfoCorrectEvaluate) {
  simulate(60);
  CliRun info = run("info raw.npy");
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_NE(info.out.find("32 x 24"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("frames:  60"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("u16"), std::string::npos);
  CliRun c =
      run("correct raw.npy -o corrected.npy --mask 7 --stats stats.csv --probe 5,6 --meta m.json");
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_EQ(lines(dir / "stats.csv"), 61u);
  EXPECT_NE(slurp(dir / "stats.csv").find("probe_k_bias"), std::string::npos);
  EXPECT_NE(slurp(dir / "m.json").find("\"noise-var\""), std::string::npos);
  auto rd = open_sequence((dir / "corrected.npy").string());
  EXPECT_EQ(rd->info().type, PixelType::f32);
  EXPECT_EQ(rd->info().frames, 60);
  CliRun e = run("evaluate --truth truth.npy --test corrected.npy --csv eval.csv");
  ASSERT_EQ(e.status, 0) << e.err;
  EXPECT_EQ(lines(dir / "eval.csv"), 61u);
  const std::string csv = slurp(dir / "eval.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "frame,rmse,rmse_paper,q,uqi,psnr,roughness,colnoise,rownoise,sharpness");
  CliRun nr = run("evaluate --test corrected.npy");
  ASSERT_EQ(nr.status, 0) << nr.err;
  EXPECT_NE(nr.out.find("roughness"), std::string::npos);
  // u16 output rounds and clamps
  ASSERT_EQ(run("correct raw.npy -o c16.tif --out-dtype u16").status, 0);
  EXPECT_EQ(open_sequence((dir / "c16.tif").string())->info().type, PixelType::u16);
}

TEST_F(Cli, BadParametersLeaveNoOutput) {
  simulate(10);
  CliRun r = run("correct raw.npy -o out.npy --mask 4");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("mask"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.npy"));
  r = run("correct raw.npy -o out.npy --alpha 2");
  EXPECT_EQ(r.status, 1);
  r = run("correct raw.npy -o out.npy --method two-point");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("calibration"), std::string::npos);
  r = run("correct raw.npy -o out.npy --method no-such");
  EXPECT_EQ(r.status, 1);
  // A flag the method's mode ignores, and a probe for a method without probe diagnostics.
  r = run("correct raw.npy -o out.npy --method lms --mask 9");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("mask has no effect unless four-neighbor = 0"), std::string::npos) << r.err;
  EXPECT_EQ(run("correct raw.npy -o out.npy --method lms --mask 9 --four-neighbor 0").status, 0);
  fs::remove(dir / "out.npy");
  r = run("correct raw.npy -o out.npy --method cs --probe 1,1");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("probe"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.npy"));
  EXPECT_TRUE(leftovers().empty());
}

TEST_F(Cli, TruncatedInputIsDataErrorWithNoOutput) {
  // 5 frames of 16x8 u16, the last one cut short.
  {
    std::ofstream f(dir / "cut.raw", std::ios::binary);
    std::vector<std::uint16_t> px(16 * 8 * 5 - 20, 1000);
    f.write(reinterpret_cast<const char*>(px.data()), static_cast<std::streamsize>(px.size() * 2));
  }
  CliRun r = run("correct cut.raw --width 16 --height 8 -o out.npy --stats s.csv");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("cut.raw"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("frame 4"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.npy"));
  EXPECT_FALSE(fs::exists(dir / "s.csv"));
  EXPECT_TRUE(leftovers().empty());
  // A file that is not a sequence at all.
  { std::ofstream(dir / "junk.npy") << "not numpy"; }
  r = run("info junk.npy");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("junk.npy"), std::string::npos);
  r = run("correct missing.npy -o out.npy");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("missing.npy"), std::string::npos);
}

TEST_F(Cli, EvaluateMismatchedLengths) {
  simulate(12);
  ASSERT_EQ(run("simulate --size 32x24 --frames 10 -o raw10.npy --truth t10.npy").status, 0);
  CliRun r = run("evaluate --truth truth.npy --test raw10.npy");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("frame 10"), std::string::npos) << r.err;
  ASSERT_EQ(run("simulate --size 16x24 --frames 12 -o small.npy --truth ts.npy").status, 0);
  r = run("evaluate --truth truth.npy --test small.npy");
  EXPECT_EQ(r.status, 2);
}

TEST_F(Cli, StdinToStdoutStream) {
  simulate(20);
  // raw.npy → raw u16 stream on disk, then through stdin.
  {
    auto rd = open_sequence((dir / "raw.npy").string());
    auto wr = create_sequence((dir / "raw.u16").string(), 32, 24, PixelType::u16, {32, 24});
    AnyConstView v;
    while (rd->next(v)) wr->write(v);
    wr->commit();
  }
  const std::string in = (dir / "raw.u16").string();
  CliRun r = run("correct - --width 32 --height 24 --dtype u16 --mask 5 -o piped.npy", in);
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_EQ(run("correct raw.npy --mask 5 -o direct.npy").status, 0);
  auto a = open_sequence((dir / "piped.npy").string()),
       b = open_sequence((dir / "direct.npy").string());
  AnyConstView va, vb;
  int n = 0;
  while (a->next(va)) {
    ASSERT_TRUE(b->next(vb));
    for (int i = 0; i < 32 * 24; ++i)
      ASSERT_EQ(static_cast<const float*>(va.data)[i], static_cast<const float*>(vb.data)[i]);
    ++n;
  }
  EXPECT_EQ(n, 20);
  // stdout: raw f32 frames
  r = run("correct raw.npy --mask 5 -o - > out.f32 && test -s out.f32");
  EXPECT_EQ(r.status, 0);
}

TEST_F(Cli, CalibrateAndTwoPoint) {
  const int w = 12, h = 9;
  auto make = [&](const std::string& name, double level) {
    auto wr = create_sequence((dir / name).string(), w, h, PixelType::u16);
    Frame<std::uint16_t> f(w, h);
    for (int k = 0; k < 4; ++k) {
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          f(x, y) = static_cast<std::uint16_t>(
              std::lround((1.0 + 0.01 * (x - y)) * level + 7 * x + k % 2));
      wr->write(ConstView<std::uint16_t>(f.view()));
    }
    wr->commit();
  };
  make("cold.npy", 3000);
  make("hot.npy", 9000);
  make("mid.npy", 6000);
  CliRun r = run("calibrate --cold cold.npy --hot hot.npy -o cal.npy");
  ASSERT_EQ(r.status, 0) << r.err;
  const Calibration cal = load_calibration((dir / "cal.npy").string());
  EXPECT_EQ(cal.gain.width(), w);
  r = run("correct mid.npy --method two-point --calibration cal.npy -o flat.npy");
  ASSERT_EQ(r.status, 0) << r.err;
  auto rd = open_sequence((dir / "flat.npy").string());
  AnyConstView v;
  ASSERT_TRUE(rd->next(v));
  const auto f = v.as<float>();
  float lo = 1e9f, hi = -1e9f;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      lo = std::min(lo, f(x, y));
      hi = std::max(hi, f(x, y));
    }
  EXPECT_LT(hi - lo, 2.0f) << "a uniform scene between the two blackbodies comes out flat";
  // cold == hot is bad data
  r = run("calibrate --cold cold.npy --hot cold.npy -o bad.npy");
  EXPECT_EQ(r.status, 2);
  EXPECT_FALSE(fs::exists(dir / "bad.npy"));
}

TEST_F(Cli, LeptonDumpWithFrameHeaders) {
  const fs::path data = fs::path(IRNUC_SHARED_DATA) / "lepton3";
  if (!fs::exists(data)) GTEST_SKIP() << "no real data at " << data << " (../shared/data absent)";
  const std::string dat = (data / "lepton3_hand_2be2555_with_headers.dat").string();
  CliRun r = run("info '" + dat + "' --width 160 --height 120 --frame-header 32");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("frames:  100"), std::string::npos) << r.out;
  r = run("correct '" + dat + "' --width 160 --height 120 --frame-header 32 --mask 15 -o c.npy");
  ASSERT_EQ(r.status, 0) << r.err;
  r = run("evaluate --test c.npy");
  EXPECT_EQ(r.status, 0) << r.err;
}

TEST_F(Cli, ConvertRangeAndType) {
  simulate(30);
  CliRun r = run("convert raw.npy --frames 10:15 -o part.tif");
  ASSERT_EQ(r.status, 0) << r.err;
  auto a = open_sequence((dir / "part.tif").string());
  EXPECT_EQ(a->info().frames, 5);
  EXPECT_EQ(a->info().type, PixelType::u16);
  auto full = open_sequence((dir / "raw.npy").string());
  AnyConstView va, vf;
  for (int i = 0; i <= 10; ++i) ASSERT_TRUE(full->next(vf));
  ASSERT_TRUE(a->next(va));
  for (int i = 0; i < 32 * 24; ++i)
    ASSERT_EQ(static_cast<const std::uint16_t*>(va.data)[i],
              static_cast<const std::uint16_t*>(vf.data)[i]);
  EXPECT_EQ(run("convert raw.npy --frames 50:60 -o none.npy").status, 2);
  EXPECT_FALSE(fs::exists(dir / "none.npy"));
  EXPECT_EQ(run("convert raw.npy --frames 9 -o bad.npy").status, 1);
  ASSERT_EQ(run("convert raw.npy --out-dtype f32 -o f.npy").status, 0);
  EXPECT_EQ(open_sequence((dir / "f.npy").string())->info().type, PixelType::f32);
}

TEST_F(Cli, LynredVideoThroughFfmpegPipe) {
  const fs::path avi = fs::path(IRNUC_SHARED_DATA) / "lynred" / "car_origin_1.avi";
  if (!fs::exists(avi)) GTEST_SKIP() << "no real data at " << avi << " (../shared/data absent)";
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg is not installed";
  // The README's worked example: decode, stream through stdin, correct with the defaults.
  const std::string pipe =
      "cd '" + dir.string() + "' && ffmpeg -v error -i '" + avi.string() +
      "' -f rawvideo -pix_fmt gray16le - | '" IRNUC_CLI
      "' correct - --width 640 --height 480 --dtype u16 -o car.npy --stats car.csv";
  ASSERT_EQ(std::system(pipe.c_str()), 0);
  EXPECT_EQ(lines(dir / "car.csv"), 601u);
  const std::string dec = "cd '" + dir.string() + "' && ffmpeg -v error -i '" + avi.string() +
                          "' -f rawvideo -pix_fmt gray16le car.u16";
  ASSERT_EQ(std::system(dec.c_str()), 0);
  ASSERT_EQ(run("convert car.u16 --width 640 --height 480 --frames 500:600 -o raw_500.npy").status,
            0);
  ASSERT_EQ(run("convert car.npy --frames 500:600 -o cor_500.npy").status, 0);
  ASSERT_EQ(run("evaluate --test raw_500.npy --csv raw.csv").status, 0);
  ASSERT_EQ(run("evaluate --test cor_500.npy --csv cor.csv").status, 0);
  auto column_mean = [&](const std::string& csv, int col) {
    std::ifstream in(dir / csv);
    std::string line;
    std::getline(in, line);
    double s = 0;
    int n = 0;
    while (std::getline(in, line)) {
      std::stringstream ls(line);
      std::string cell;
      for (int c = 0; c <= col; ++c) std::getline(ls, cell, ',');
      s += std::stod(cell);
      ++n;
    }
    return s / n;
  };
  const double rough_raw = column_mean("raw.csv", 6), rough_cor = column_mean("cor.csv", 6);
  const double col_raw = column_mean("raw.csv", 7), col_cor = column_mean("cor.csv", 7);
  RecordProperty("car_colnoise", std::to_string(col_raw) + " -> " + std::to_string(col_cor));
  RecordProperty("car_roughness", std::to_string(rough_raw) + " -> " + std::to_string(rough_cor));
  EXPECT_LT(col_cor, col_raw / 4) << "column noise " << col_raw << " -> " << col_cor;
  EXPECT_LT(rough_cor, rough_raw / 1.5) << "roughness " << rough_raw << " -> " << rough_cor;
}

// --motion: stopgo really stops (bit-identical truth frames), the sidecar records the motion,
// still + --objects runs, and nonsensical combinations are refused naming the parameter.
TEST_F(Cli, SimulateMotionProfiles) {
  CliRun r =
      run("simulate --size 32x24 --frames 12 --motion stopgo --stop-frames 5 "
          "--go-frames 4 -o raw.npy --truth truth.npy");
  ASSERT_EQ(r.status, 0) << r.err;
  auto seq = open_sequence((dir / "truth.npy").string());
  std::vector<std::vector<float>> frames;
  AnyConstView v;
  while (seq->next(v)) {
    const auto f = v.as<float>();
    std::vector<float> copy;
    for (int y = 0; y < f.height; ++y)
      for (int x = 0; x < f.width; ++x) copy.push_back(f(x, y));
    frames.push_back(std::move(copy));
  }
  ASSERT_EQ(frames.size(), 12u);
  for (int k = 1; k < 5; ++k) EXPECT_EQ(frames[k], frames[0]) << "frame " << k;
  EXPECT_NE(frames[8], frames[5]);  // moving over frames 5..8
  for (int k = 10; k < 12; ++k) EXPECT_EQ(frames[k], frames[9]) << "frame " << k;
  const std::string meta = slurp(dir / "truth.npy.json");
  EXPECT_NE(meta.find("\"motion\": \"stopgo\""), std::string::npos) << meta;

  r = run("simulate --size 32x24 --frames 6 --motion still --objects 2 -o r2.npy --truth t2.npy");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(slurp(dir / "t2.npy.json").find("\"objects\": 2"), std::string::npos);
  r = run("simulate --size 32x24 --frames 6 --motion pan --objects 2 -o r3.npy --truth t3.npy");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("objects"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "r3.npy"));
  r = run("simulate --size 32x24 --frames 6 --motion orbit -o r4.npy --truth t4.npy");
  EXPECT_NE(r.status, 0);
  r =
      run("simulate --size 32x24 --frames 900 --scenario ghost --motion zoom -o r5.npy "
          "--truth t5.npy");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("ghost"), std::string::npos) << r.err;
}
