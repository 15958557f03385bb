// SPDX-License-Identifier: Apache-2.0
// The one frame range (--frames A:B) of correct, evaluate, compare, info and convert, the
// per-method help, flag suggestions, and raw frame headers kept from input to output.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "irnuc/io.hpp"

namespace fs = std::filesystem;
using namespace irnuc;
using irnuc::test::CliRun;
using irnuc::test::slurp;

namespace {

class Frames : public irnuc::test::CliFixture {
 protected:
  // Every frame of a sequence as float samples.
  std::vector<std::vector<float>> frames_of(const std::string& name) {
    auto r = open_sequence((dir / name).string());
    std::vector<std::vector<float>> out;
    AnyConstView v;
    while (r->next(v)) {
      Frame<float> f(v.width, v.height);
      to_float(v, f.view());
      out.emplace_back(f.data(), f.data() + f.pixels());
    }
    return out;
  }
  // The CSV's data rows, each split at commas.
  std::vector<std::vector<std::string>> csv(const std::string& name) {
    std::ifstream in(dir / name);
    std::string l;
    std::getline(in, l);
    std::vector<std::vector<std::string>> rows;
    while (std::getline(in, l)) {
      std::vector<std::string> cells;
      std::stringstream ss(l);
      std::string c;
      while (std::getline(ss, c, ',')) cells.push_back(c);
      rows.push_back(cells);
    }
    return rows;
  }
};

constexpr int LW = 6, LH = 4, LN = 7, kHeader = 32;

// A Lepton-like dump: a 32-byte header holding a frame counter before every 6x4 u16 frame.
std::vector<unsigned char> lepton_bytes() {
  std::vector<unsigned char> d;
  for (int k = 0; k < LN; ++k) {
    for (int i = 0; i < kHeader; ++i)
      d.push_back(static_cast<unsigned char>(i == 4 ? k : 0xA0 + i));
    for (int p = 0; p < LW * LH; ++p) {
      const int v = 1000 + 37 * p + 11 * k;
      d.push_back(static_cast<unsigned char>(v & 0xFF));
      d.push_back(static_cast<unsigned char>(v >> 8));
    }
  }
  return d;
}

std::vector<unsigned char> read_all(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// The header of frame k in a raw file of LW x LH u16 frames with 32-byte headers.
std::vector<unsigned char> header(const std::vector<unsigned char>& d, int k) {
  const std::size_t step = kHeader + LW * LH * 2;
  if (d.size() < (static_cast<std::size_t>(k) + 1) * step) return {};
  return {d.begin() + static_cast<long>(k * step),
          d.begin() + static_cast<long>(k * step + kHeader)};
}

}  // namespace

TEST_F(Frames, CorrectRunsTheFilterFromFrameZeroUnlessStartAtRange) {
  simulate(40, 4);
  const std::string m = " --method kalman --mask 7 --threads 1";
  ASSERT_EQ(run("correct raw.npy -o full.npy" + m).status, 0);
  CliRun c = run("correct raw.npy --frames 10:25 -o part.npy --stats s.csv" + m);
  ASSERT_EQ(c.status, 0) << c.err;
  const auto full = frames_of("full.npy"), part = frames_of("part.npy");
  ASSERT_EQ(part.size(), 15u);
  for (int k = 0; k < 15; ++k) EXPECT_EQ(part[k], full[10 + k]) << k;  // bit-identical
  const auto st = csv("s.csv");
  ASSERT_EQ(st.size(), 15u);
  EXPECT_EQ(st.front()[0], "10");  // numbered as in the input
  EXPECT_EQ(st.back()[0], "24");

  // --start-at-range: as if the input began at frame 10.
  ASSERT_EQ(run("correct raw.npy --frames 10:25 --start-at-range -o sar.npy" + m).status, 0);
  ASSERT_EQ(run("convert raw.npy --frames 10:25 -o cut.npy").status, 0);
  ASSERT_EQ(run("correct cut.npy -o cutc.npy" + m).status, 0);
  const auto sar = frames_of("sar.npy");
  EXPECT_EQ(sar, frames_of("cutc.npy"));
  EXPECT_NE(sar, part);  // the filter did not learn from frames 0..9

  // Open ends, and ranges that select nothing.
  ASSERT_EQ(run("correct raw.npy --frames 35: -o tail.npy" + m).status, 0);
  EXPECT_EQ(frames_of("tail.npy").size(), 5u);
  ASSERT_EQ(run("correct raw.npy --frames :3 -o head.npy" + m).status, 0);
  EXPECT_EQ(frames_of("head.npy").size(), 3u);
  CliRun past = run("correct raw.npy --frames 40: -o none.npy" + m);
  EXPECT_EQ(past.status, 2);
  EXPECT_NE(past.err.find("holds 40 frames"), std::string::npos) << past.err;
  EXPECT_FALSE(fs::exists(dir / "none.npy"));
  EXPECT_EQ(run("correct raw.npy --frames 5 -o x.npy").status, 1);
  EXPECT_EQ(run("correct raw.npy --frames 9:3 -o x.npy").status, 1);
  EXPECT_FALSE(fs::exists(dir / "x.npy"));
}

TEST_F(Frames, EvaluateInfoAndCompareTakeTheSameRange) {
  simulate(40, 4);
  ASSERT_EQ(run("correct raw.npy -o cor.npy --method kalman --mask 7").status, 0);
  ASSERT_EQ(run("evaluate --truth truth.npy --test cor.npy --csv all.csv").status, 0);
  CliRun e = run("evaluate --truth truth.npy --test cor.npy --frames 5:15 --csv part.csv");
  ASSERT_EQ(e.status, 0) << e.err;
  EXPECT_NE(e.out.find("frame 5 "), std::string::npos) << e.out;
  const auto all = csv("all.csv"), part = csv("part.csv");
  ASSERT_EQ(part.size(), 10u);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(part[k], all[5 + k]) << k;

  CliRun i = run("info raw.npy --frames 30:");
  ASSERT_EQ(i.status, 0) << i.err;
  EXPECT_NE(i.out.find("frames:  10 (frames 30..39)"), std::string::npos) << i.out;

  CliRun c =
      run("compare raw.npy --truth truth.npy --methods kalman:mask=7 --frames 10:40 "
          "--summary-frames 30: --csv c.csv");
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_NE(c.out.find("30 frames"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("(frames 10..39)"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("summary over frames 30..39"), std::string::npos) << c.out;
  const auto rows = csv("c.csv");
  ASSERT_EQ(rows.size(), 60u);  // raw and kalman, 30 frames each
  EXPECT_EQ(rows.front()[1], "10");
  // The kalman rows score the same frames as `correct` + `evaluate` over the range.
  ASSERT_EQ(run("evaluate --truth truth.npy --test cor.npy --frames 10:40 --csv e.csv").status, 0);
  const auto ev = csv("e.csv");
  EXPECT_EQ(rows[30][2], ev[0][1]);   // rmse of frame 10
  EXPECT_EQ(rows[59][2], ev[29][1]);  // rmse of frame 39
  EXPECT_EQ(run("compare raw.npy --methods kalman --frames 40:").status, 2);
  EXPECT_EQ(run("compare raw.npy --methods kalman --frames 10:40 --summary-frames 0:5").status, 1);
}

TEST_F(Frames, HelpShowsOnlyTheChosenMethodsParameters) {
  CliRun plain = run("correct --help");
  ASSERT_EQ(plain.status, 0);
  // Without --method: the default method's parameters, and how to see another's.
  EXPECT_NE(plain.out.find("parameters listed are those of the default method"), std::string::npos)
      << plain.out;
  EXPECT_NE(plain.out.find("--method NAME --help"), std::string::npos) << plain.out;
  EXPECT_NE(run("compare --help").out.find("--methods NAME[,NAME...] --help"), std::string::npos);
  EXPECT_NE(plain.out.find("--frames"), std::string::npos);
  EXPECT_NE(plain.out.find("--start-at-range"), std::string::npos);
  CliRun lms = run("correct --method lms --help");
  ASSERT_EQ(lms.status, 0);
  EXPECT_NE(lms.out.find("Parameters of lms"), std::string::npos) << lms.out;
  EXPECT_NE(lms.out.find("--rate REAL"), std::string::npos) << lms.out;
  EXPECT_NE(lms.out.find("--mask INT"), std::string::npos) << lms.out;
  EXPECT_NE(lms.out.find("--four-neighbor BOOL"), std::string::npos) << lms.out;
  EXPECT_NE(lms.out.find("range 3..127"), std::string::npos) << lms.out;
  EXPECT_EQ(lms.out.find("--noise-var"), std::string::npos) << lms.out;  // kalman's
  EXPECT_EQ(lms.out.find("FLOAT"), std::string::npos) << lms.out;
  CliRun k = run("correct --help --method kalman");  // order does not matter
  EXPECT_NE(k.out.find("--noise-var"), std::string::npos) << k.out;
  EXPECT_EQ(k.out.find("--rate"), std::string::npos) << k.out;
  CliRun cmp = run("compare --methods kalman,highpass --help");
  EXPECT_NE(cmp.out.find("--time-constant"), std::string::npos) << cmp.out;
  EXPECT_NE(cmp.out.find("--noise-var"), std::string::npos) << cmp.out;
  EXPECT_EQ(cmp.out.find("--rate"), std::string::npos) << cmp.out;
}

TEST_F(Frames, TyposSuggestTheNearestFlag) {
  CliRun r = run("correct in.dat -o out.npy --widht 160 --height 120");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("unknown option --widht; did you mean --width?"), std::string::npos)
      << r.err;
  CliRun m = run("correct in.dat -o out.npy --nosie-var=5");
  EXPECT_EQ(m.status, 1);
  EXPECT_NE(m.err.find("did you mean --noise-var?"), std::string::npos) << m.err;
  CliRun far = run("info in.dat --completely-different 3");
  EXPECT_EQ(far.status, 1);
  EXPECT_NE(far.err.find("unknown option --completely-different"), std::string::npos) << far.err;
  EXPECT_EQ(far.err.find("did you mean"), std::string::npos) << far.err;
}

TEST_F(Frames, RawOutputKeepsEachInputFramesHeader) {
  const auto in = lepton_bytes();
  {
    std::ofstream f(dir / "lepton.dat", std::ios::binary);
    f.write(reinterpret_cast<const char*>(in.data()), static_cast<std::streamsize>(in.size()));
  }
  const std::string hints = " --width 6 --height 4 --frame-header 32";
  CliRun c = run("correct lepton.dat" + hints + " --mask 3 -o out.raw --out-dtype u16");
  ASSERT_EQ(c.status, 0) << c.err;
  const auto out = read_all(dir / "out.raw");
  ASSERT_EQ(out.size(), in.size());
  for (int k = 0; k < LN; ++k) EXPECT_EQ(header(out, k), header(in, k)) << k;
  // Through stdin and stdout too, and for a range (the headers of frames 2..4).
  CliRun s = run("correct -" + hints + " --mask 3 --frames 2:5 -o - --out-dtype u16",
                 (dir / "lepton.dat").string());
  ASSERT_EQ(s.status, 0) << s.err;
  const std::vector<unsigned char> piped(s.out.begin(), s.out.end());
  ASSERT_EQ(piped.size(), 3u * (kHeader + LW * LH * 2));
  for (int k = 0; k < 3; ++k) EXPECT_EQ(header(piped, k), header(in, 2 + k)) << k;
  // convert keeps them as well, byte for byte when the type is unchanged.
  ASSERT_EQ(run("convert lepton.dat" + hints + " --frames 1: -o copy.raw").status, 0);
  const auto copy = read_all(dir / "copy.raw");
  EXPECT_EQ(copy, std::vector<unsigned char>(in.begin() + kHeader + LW * LH * 2, in.end()));
}

TEST_F(Frames, RealLeptonDumpKeepsItsHeaders) {
  const fs::path data = fs::path(IRNUC_SHARED_DATA) / "lepton3";
  if (!fs::exists(data)) GTEST_SKIP() << "no real data at " << data << " (../shared/data absent)";
  const fs::path dat = data / "lepton3_hand_2be2555_with_headers.dat";
  CliRun r = run("correct '" + dat.string() +
                 "' --width 160 --height 120 --frame-header 32 --frames 90: -o c.dat "
                 "--out-dtype u16");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto in = read_all(dat), out = read_all(dir / "c.dat");
  const std::size_t step = 32 + 160 * 120 * 2;
  ASSERT_EQ(out.size(), 10 * step);
  for (std::size_t k = 0; k < 10; ++k) {
    const auto a = in.begin() + static_cast<long>((90 + k) * step);
    const auto b = out.begin() + static_cast<long>(k * step);
    EXPECT_TRUE(std::equal(a, a + 32, b)) << "frame " << 90 + k;
  }
  // The camera's headers are not zeros (otherwise the check above proves nothing).
  EXPECT_NE(std::count(in.begin(), in.begin() + 32, 0), 32);
}
