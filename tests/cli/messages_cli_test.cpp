// SPDX-License-Identifier: Apache-2.0
// The CLI's messages read as plain English: "1 frame", not "1 frames"; a size under 1 MB is not
// "0 MB"; no internal type name reaches the user; `irnuc help` is the help.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <string>

#include "cli_fixture.hpp"
#include "irnuc/corrector.hpp"

using irnuc::test::CliRun;

namespace {

class MessagesCli : public irnuc::test::CliFixture {};

TEST_F(MessagesCli, OneFrameIsSingular) {
  simulate(1);
  const CliRun r = run("correct raw.npy -o out.npy --frames 3:4");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("the sequence holds 1 frame"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("1 frames"), std::string::npos) << r.err;
}

TEST_F(MessagesCli, SmallFloatOutputSizeIsNotZeroMegabytes) {
  simulate(1);
  ASSERT_EQ(run("convert raw.npy -o raw16.npy --out-dtype u16").status, 0);
  const CliRun r = run("correct raw16.npy -o out.npy");
  ASSERT_EQ(r.status, 0) << r.err;
  // 32x24 float32 samples of one frame: 3072 bytes.
  EXPECT_NE(r.err.find("3 kB for 1 frame)"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("0 MB"), std::string::npos) << r.err;
}

TEST_F(MessagesCli, RawWithoutShapeNamesTheFlagsNotTheType) {
  {
    std::ofstream f(dir / "x.raw", std::ios::binary);
    f << std::string(64, '\0');
  }
  const CliRun r = run("correct - -o out.npy", (dir / "x.raw").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("--width and --height"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("RawHints"), std::string::npos) << r.err;
}

TEST_F(MessagesCli, HelpCommandIsTheHelpFlag) {
  const CliRun top = run("--help"), help = run("help");
  ASSERT_EQ(top.status, 0) << top.err;
  EXPECT_EQ(help.status, 0) << help.err;
  EXPECT_EQ(help.out, top.out);
  const CliRun sub = run("correct --help"), help_sub = run("help correct");
  ASSERT_EQ(sub.status, 0) << sub.err;
  EXPECT_EQ(help_sub.status, 0) << help_sub.err;
  EXPECT_EQ(help_sub.out, sub.out);
  EXPECT_NE(help_sub.out.find("--calibration"), std::string::npos) << help_sub.out;
  const CliRun typo = run("help corect");
  EXPECT_NE(typo.status, 0);
  EXPECT_NE(typo.err.find("did you mean correct?"), std::string::npos) << typo.err;
}

TEST_F(MessagesCli, CorrectHelpListsTheDefaultMethodsParameters) {
  const CliRun r = run("correct --help");
  ASSERT_EQ(r.status, 0) << r.err;
  const irnuc::MethodInfo& def = irnuc::method(irnuc::default_method_name());
  ASSERT_FALSE(def.params.empty());
  EXPECT_NE(r.out.find("Parameters of " + def.name), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("default method, " + def.name), std::string::npos) << r.out;
  for (const auto& p : def.params)
    EXPECT_NE(r.out.find("--" + p.name), std::string::npos) << p.name << "\n" << r.out;
  // A parameter only another method takes is not listed.
  for (const auto& p : irnuc::method("lms").params) {
    const bool shared = std::any_of(def.params.begin(), def.params.end(),
                                    [&](const auto& q) { return q.name == p.name; });
    if (!shared) EXPECT_EQ(r.out.find("--" + p.name + " "), std::string::npos) << p.name;
  }
}

TEST_F(MessagesCli, UnknownMethodSuggestsTheNearest) {
  simulate(2);
  const CliRun r = run("correct raw.npy -o out.npy --method kalmn");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("unknown method 'kalmn'; did you mean kalman?"), std::string::npos) << r.err;
}

}  // namespace
