// SPDX-License-Identifier: Apache-2.0
// Parameter tables bound to struct fields, and the registry built from each method's own entry.
#include <gtest/gtest.h>

#include <set>

#include "irnuc/corrector.hpp"
#include "irnuc/error.hpp"
#include "irnuc/kalman.hpp"
#include "irnuc/kalman_dg.hpp"
#include "irnuc/params.hpp"
#include "irnuc/rivals.hpp"

using namespace irnuc;

namespace {

struct Toy {
  int side = 5;
  double rate = 0.25;
  bool on = true;
  std::optional<double> level;
  long long count = 7;
  static const ParamTable<Toy>& table() {
    static const ParamTable<Toy> t = [] {
      ParamTable<Toy> tab;
      tab.add("side", &Toy::side, 1, 99, "window side").odd();
      tab.add("rate", &Toy::rate, 0, 1, "a rate")
          .used_if([](const Toy& p) { return p.on; }, "unless on = 1");
      tab.flag("on", &Toy::on, "switch");
      tab.add("level", &Toy::level, -10, 10, "a level", "derived");
      tab.add("count", &Toy::count, 0, 1e12, "a count");
      return tab;
    }();
    return t;
  }
};

}  // namespace

TEST(ParamTable, DefaultsAndKindsComeFromTheStruct) {
  const auto& s = Toy::table().specs();
  ASSERT_EQ(s.size(), 5u);
  EXPECT_EQ(s[0].name, "side");
  EXPECT_EQ(s[0].kind, ParamSpec::Kind::integer);
  EXPECT_TRUE(s[0].odd);
  EXPECT_EQ(*s[0].default_value, 5.0);
  EXPECT_EQ(s[1].kind, ParamSpec::Kind::real);
  EXPECT_EQ(*s[1].default_value, 0.25);
  EXPECT_EQ(s[2].kind, ParamSpec::Kind::boolean);
  EXPECT_EQ(*s[2].default_value, 1.0);
  EXPECT_EQ(s[2].max, 1.0);
  EXPECT_FALSE(s[3].default_value.has_value());
  EXPECT_EQ(s[3].auto_rule, "derived");
  EXPECT_EQ(s[4].kind, ParamSpec::Kind::integer);
}

TEST(ParamTable, ReadWriteRoundTrip) {
  const Toy p =
      Toy::table().read("toy", {{"side", 9}, {"rate", 0.5}, {"level", -2}, {"count", 1e10}});
  EXPECT_EQ(p.side, 9);
  EXPECT_EQ(p.rate, 0.5);
  EXPECT_TRUE(p.on);
  ASSERT_TRUE(p.level.has_value());
  EXPECT_EQ(*p.level, -2);
  EXPECT_EQ(p.count, 10000000000LL);
  const ParamMap m = Toy::table().write(p);
  EXPECT_EQ(m.at("side"), 9);
  EXPECT_EQ(m.at("on"), 1);
  EXPECT_EQ(m.at("level"), -2);
  const Toy q = Toy::table().read("toy", m);
  EXPECT_EQ(Toy::table().write(q), m);
  // An unset optional is left out.
  EXPECT_EQ(Toy::table().write(Toy{}).count("level"), 0u);
}

TEST(ParamTable, RefusesBadValuesAndParametersWithoutEffect) {
  const auto& t = Toy::table();
  EXPECT_THROW(t.read("toy", {{"side", 4}}), InvalidArgument);    // even
  EXPECT_THROW(t.read("toy", {{"side", 3.5}}), InvalidArgument);  // not an integer
  EXPECT_THROW(t.read("toy", {{"rate", 2}}), InvalidArgument);    // out of range
  EXPECT_THROW(t.read("toy", {{"speed", 1}}), InvalidArgument);   // unknown
  EXPECT_NO_THROW(t.read("toy", {{"on", 0}}));
  try {
    t.read("toy", {{"on", 0}, {"rate", 0.5}});
    FAIL() << "rate without effect was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("toy: rate has no effect unless on = 1"),
              std::string::npos)
        << e.what();
  }
  Toy bad;
  bad.rate = -1;
  EXPECT_THROW(t.validate("toy", bad), InvalidArgument);
}

TEST(Registry, EveryMethodResolvesItsDefaultsAndReportsOnlyItsOwnParameters) {
  std::set<std::string> names;
  for (const auto& m : methods()) {
    EXPECT_TRUE(names.insert(m.name).second) << "duplicate " << m.name;
    EXPECT_FALSE(m.summary.empty()) << m.name;
    EXPECT_FALSE(m.citation.empty()) << m.name;
    ASSERT_TRUE(m.resolve) << m.name;
    const ParamMap r = m.resolve({});
    for (const auto& s : m.params)
      EXPECT_EQ(r.count(s.name), s.default_value ? 1u : 0u) << m.name << " " << s.name;
    if (m.name == "two-point") continue;
    auto c = make_corrector(m.name, 16, 12);
    for (const auto& [k, v] : c->effective_params()) {
      bool known = false;
      for (const auto& s : m.params) known = known || s.name == k;
      EXPECT_TRUE(known) << m.name << " reports " << k;
    }
  }
}

TEST(Registry, ModesThatIgnoreAParameterRefuseIt) {
  EXPECT_THROW(make_corrector("lms", 16, 12, {{"mask", 9}}), InvalidArgument);
  EXPECT_NO_THROW(make_corrector("lms", 16, 12, {{"mask", 9}, {"four-neighbor", 0}}));
  EXPECT_THROW(make_corrector("lms", 16, 12, {{"var-mask", 5}}), InvalidArgument);
  EXPECT_NO_THROW(make_corrector("gated-lms", 16, 12, {{"var-mask", 5}}));
  EXPECT_THROW(make_corrector("kalman-dg", 16, 12, {{"destripe", 0}, {"destripe-rows", 1}}),
               InvalidArgument);
  EXPECT_THROW(make_corrector("kalman-dg", 16, 12, {{"gate", 0}, {"gate-source", 0}}),
               InvalidArgument);
  EXPECT_THROW(method("lms").resolve({{"mask", 9}}), InvalidArgument);
}

TEST(Registry, ProbeOnlyForMethodsWithProbeDiagnostics) {
  MethodContext ctx;
  ctx.probe_x = 2;
  ctx.probe_y = 3;
  EXPECT_NO_THROW(make_corrector("kalman", 16, 12, {}, ctx));
  EXPECT_NO_THROW(make_corrector("kalman-dg", 16, 12, {}, ctx));
  EXPECT_THROW(make_corrector("lms", 16, 12, {}, ctx), InvalidArgument);
  EXPECT_THROW(make_corrector("cs", 16, 12, {}, ctx), InvalidArgument);
  EXPECT_TRUE(method("kalman").probe);
  EXPECT_FALSE(method("highpass").probe);
}

TEST(Registry, ProcessChecksTheShapeForEveryMethodAndCountsFrames) {
  for (const auto& m : methods()) {
    if (m.name == "two-point") continue;
    auto c = make_corrector(m.name, 8, 6);
    std::vector<std::uint16_t> in(8 * 6, 1000);
    std::vector<float> out(8 * 6);
    std::vector<float> small(4 * 6);
    EXPECT_THROW(
        c->process(ConstView<std::uint16_t>(in.data(), 8, 6), FrameView<float>(small.data(), 4, 6)),
        InvalidArgument)
        << m.name;
    EXPECT_THROW(
        c->process(ConstView<std::uint16_t>(in.data(), 4, 6), FrameView<float>(out.data(), 8, 6)),
        InvalidArgument)
        << m.name;
    EXPECT_EQ(c->frames(), 0) << m.name;
    c->process(ConstView<std::uint16_t>(in.data(), 8, 6), FrameView<float>(out.data(), 8, 6));
    c->process(ConstView<std::uint16_t>(in.data(), 8, 6), FrameView<float>(out.data(), 8, 6));
    EXPECT_EQ(c->frames(), 2) << m.name;
  }
}

TEST(Registry, EveryMethodDeclaresWhetherItCanBeTiled) {
  for (const auto& m : methods()) {
    EXPECT_NE(static_cast<bool>(m.halo), !m.whole_frame_stage.empty()) << m.name;
    if (m.halo) {
      EXPECT_GE(m.halo(m.resolve({})), 0) << m.name;
    }
  }
  const MethodInfo& k = method("kalman");
  ASSERT_TRUE(k.halo);
  EXPECT_EQ(k.halo(k.resolve({{"mask", 7}})), 3);
  EXPECT_EQ(k.halo(k.resolve({{"mask", 1}})), 0);
  EXPECT_FALSE(method("kalman-robust").halo);
  EXPECT_NE(method("kalman-robust").whole_frame_stage.find("destriping"), std::string::npos);
}
