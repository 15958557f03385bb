// SPDX-License-Identifier: Apache-2.0
// Each method reports exactly the diagnostics it declares (MethodInfo::diagnostics), and the
// declared end-of-run rules (DiagnosticNotes) fire as stated.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "irnuc/corrector.hpp"
#include "irnuc/two_point.hpp"
#include "test_sequences.hpp"

namespace irnuc {
namespace {

constexpr int kW = 40, kH = 32;

std::set<std::string> names_of(const std::vector<DiagnosticSpec>& v) {
  std::set<std::string> s;
  for (const auto& d : v) s.emplace(d.name);
  return s;
}

class DeclaredDiagnostics : public ::testing::TestWithParam<std::string> {};

// The stats columns, Python's stats and the GStreamer messages are made from the declaration:
// a value the method sets but does not declare would never reach a user, a declared one it
// does not set would be a NaN column.
TEST_P(DeclaredDiagnostics, SetNamesAreTheDeclaredOnes) {
  const MethodInfo& m = method(GetParam());
  Calibration cal{Frame<float>(kW, kH), Frame<float>(kW, kH)};
  std::fill(cal.gain.data(), cal.gain.data() + cal.gain.pixels(), 1.0f);
  for (bool probe : {false, true}) {
    if (probe && !m.probe) continue;
    MethodContext ctx;
    if (m.needs_calibration) ctx.calibration = &cal;
    if (probe) ctx.probe_x = 3, ctx.probe_y = 4;
    auto c = make_corrector(m.name, kW, kH, {}, ctx);
    test::Seq14 seq(kW, kH, 5, 1.3, 0.4, 0);
    Frame<float> out(kW, kH);
    const auto want = names_of(reported_diagnostics(m, probe));
    for (int k = 0; k < 6; ++k) {
      const auto f = seq.frame(k);
      c->process(AnyConstView(ConstView<std::uint16_t>(f.data(), kW, kH)), out.view());
      std::set<std::string> got;
      for (const auto& v : c->diagnostics()) got.emplace(v.name);
      EXPECT_EQ(got, want) << m.name << " frame " << k << (probe ? " with a probe" : "");
    }
  }
  for (const auto& d : m.diagnostics) {
    EXPECT_FALSE(d.unit.empty()) << m.name << " " << d.name;
    EXPECT_FALSE(d.meaning.empty()) << m.name << " " << d.name;
    EXPECT_EQ(d.column().find('-'), std::string::npos);
  }
}

INSTANTIATE_TEST_SUITE_P(AllMethods, DeclaredDiagnostics, ::testing::ValuesIn([] {
                           std::vector<std::string> v;
                           for (const auto& m : methods()) v.push_back(m.name);
                           return v;
                         }()),
                         [](const auto& param_info) {
                           std::string s = param_info.param;
                           std::replace(s.begin(), s.end(), '-', '_');
                           return s;
                         });

// A method whose rule is "learnt below 0.5 in at least half the frames from frame 1 on".
MethodInfo rule_method() {
  MethodInfo m;
  m.name = "test";
  m.diagnostics.push_back({"learnt",
                           "0 or 1",
                           "learnt from",
                           "",
                           "",
                           "",
                           false,
                           {"nothing learnt in {share} of frames", 0.5, 0.5, 1}});
  m.diagnostics.push_back({"other", "1", "no rule"});
  return m;
}

TEST(DiagnosticNotes, FiresAtTheShareAndCountsFromFirstFrame) {
  const MethodInfo m = rule_method();
  auto run = [&](std::initializer_list<double> learnt) {
    DiagnosticNotes n(m);
    long long k = 0;
    for (double v : learnt) {
      Diagnostics d;
      d.set("learnt", v);
      d.set("other", 0);
      n.add(k++, d);
    }
    return n.notes();
  };
  // Frame 0 is not counted: 2 of frames 1..3 unlearnt is 66 %.
  EXPECT_EQ(run({0, 1, 0, 0}), std::vector<std::string>{"test: nothing learnt in 66 % of frames"});
  // 1 of 3 is below the share: no note.
  EXPECT_TRUE(run({0, 1, 1, 0}).empty());
  // Every frame unlearnt: 100 %.
  EXPECT_EQ(run({0, 0, 0}), std::vector<std::string>{"test: nothing learnt in 100 % of frames"});
  // A run of frame 0 only has nothing counted: no note rather than a share of nothing.
  EXPECT_TRUE(run({0}).empty());
}

TEST(DiagnosticNotes, NanIsNotCountedAsBelow) {
  const MethodInfo m = rule_method();
  DiagnosticNotes n(m);
  for (long long k = 0; k < 4; ++k) {
    Diagnostics d;
    d.set("learnt", std::nan(""));
    n.add(k, d);
  }
  EXPECT_TRUE(n.notes().empty());
}

}  // namespace
}  // namespace irnuc
