// SPDX-License-Identifier: Apache-2.0
// Saved corrector state: for every registered method, frames 0–999 in one run equal frames
// 0–499, save, restore, 500–999 bit for bit; and loads that must be refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "irnuc/corrector.hpp"
#include "irnuc/error.hpp"
#include "irnuc/kalman.hpp"
#include "irnuc/simulate.hpp"
#include "irnuc/two_point.hpp"

namespace irnuc {
namespace {

constexpr int kW = 48, kH = 40;
constexpr long long kFrames = 1000, kSplit = 500;

std::vector<Frame<std::uint16_t>> sequence(long long n) {
  SimulationParams p;
  p.width = kW;
  p.height = kH;
  p.frames = n;
  p.seed = 7;
  Simulator sim(p);
  std::vector<Frame<std::uint16_t>> out;
  Frame<float> truth(kW, kH);
  for (long long i = 0; i < n; ++i) {
    Frame<std::uint16_t> raw(kW, kH);
    EXPECT_TRUE(sim.next(truth.view(), raw.view()));
    out.push_back(std::move(raw));
  }
  return out;
}

const std::vector<Frame<std::uint16_t>>& frames() {
  static const auto seq = sequence(kFrames);
  return seq;
}

Calibration test_calibration() {
  Calibration c{Frame<float>(kW, kH), Frame<float>(kW, kH)};
  for (std::size_t i = 0; i < c.gain.pixels(); ++i) {
    c.gain.data()[i] = 1.0f + 0.01f * static_cast<float>(i % 7);
    c.offset.data()[i] = -3.0f * static_cast<float>(i % 5);
  }
  return c;
}

bool same_bits(const Frame<float>& a, const Frame<float>& b) {
  return std::memcmp(a.data(), b.data(), a.pixels() * sizeof(float)) == 0;
}

class StateResume : public ::testing::TestWithParam<std::string> {};

TEST_P(StateResume, SplitRunEqualsOneRunBitForBit) {
  const std::string name = GetParam();
  const Calibration cal = test_calibration();
  MethodContext ctx;
  if (method(name).needs_calibration) ctx.calibration = &cal;
  // Two threads where the method has them: the split must not depend on it, and a restore may
  // change the thread count.
  ParamMap params;
  for (const auto& s : method(name).params)
    if (s.name == "threads") params["threads"] = 2;
  auto whole = make_corrector(name, kW, kH, params, ctx);
  std::vector<Frame<float>> ref;
  Frame<float> out(kW, kH);
  for (long long i = 0; i < kFrames; ++i) {
    whole->process(frames()[static_cast<std::size_t>(i)].view(), out.view());
    if (i >= kSplit) ref.push_back(out.clone());
  }
  auto first = make_corrector(name, kW, kH, params, ctx);
  for (long long i = 0; i < kSplit; ++i)
    first->process(frames()[static_cast<std::size_t>(i)].view(), out.view());
  const SavedState saved = first->save_state();
  EXPECT_EQ(saved.method, name);
  EXPECT_EQ(saved.frames, kSplit);
  first.reset();
  ParamMap overrides;
  if (params.count("threads")) overrides["threads"] = 1;
  auto second = restore_corrector(saved, overrides, {});
  EXPECT_EQ(second->frames(), kSplit);
  EXPECT_EQ(second->effective_params().size(), whole->effective_params().size());
  for (long long i = kSplit; i < kFrames; ++i) {
    second->process(frames()[static_cast<std::size_t>(i)].view(), out.view());
    ASSERT_TRUE(same_bits(out, ref[static_cast<std::size_t>(i - kSplit)]))
        << name << ": frame " << i << " differs after the restore";
  }
  // The state after the restored run matches the one-run state too.
  const SavedState a = whole->save_state(), b = second->save_state();
  ASSERT_EQ(a.planes.size(), b.planes.size());
  for (std::size_t k = 0; k < a.planes.size(); ++k) {
    EXPECT_EQ(a.planes[k].f32, b.planes[k].f32) << name << ": " << a.planes[k].name;
    EXPECT_EQ(a.planes[k].f64, b.planes[k].f64) << name << ": " << a.planes[k].name;
  }
}

TEST_P(StateResume, LoadIntoAFreshCorrectorOfTheSameParameters) {
  const std::string name = GetParam();
  const Calibration cal = test_calibration();
  MethodContext ctx;
  if (method(name).needs_calibration) ctx.calibration = &cal;
  auto a = make_corrector(name, kW, kH, {}, ctx);
  Frame<float> oa(kW, kH), ob(kW, kH);
  for (int i = 0; i < 3; ++i) a->process(frames()[static_cast<std::size_t>(i)].view(), oa.view());
  auto b = make_corrector(name, kW, kH, {}, ctx);
  b->load_state(a->save_state());
  for (int i = 3; i < 20; ++i) {
    a->process(frames()[static_cast<std::size_t>(i)].view(), oa.view());
    b->process(frames()[static_cast<std::size_t>(i)].view(), ob.view());
    ASSERT_TRUE(same_bits(oa, ob)) << name << ": frame " << i;
  }
}

std::vector<std::string> all_methods() {
  std::vector<std::string> v;
  for (const auto& m : methods()) v.push_back(m.name);
  return v;
}

INSTANTIATE_TEST_SUITE_P(Registry, StateResume, ::testing::ValuesIn(all_methods()),
                         [](const auto& param_info) {
                           std::string s = param_info.param;
                           for (char& c : s)
                             if (c == '-') c = '_';
                           return s;
                         });

TEST(StateLoad, RefusesAnotherMethodShapeOrParameterOrAMissingOne) {
  auto k = make_corrector("kalman", kW, kH);
  Frame<float> out(kW, kH);
  k->process(frames()[0].view(), out.view());
  const SavedState s = k->save_state();
  auto other = make_corrector("kalman-dg", kW, kH);
  EXPECT_THROW(other->load_state(s), DataError);
  auto small = make_corrector("kalman", kW - 1, kH);
  EXPECT_THROW(small->load_state(s), DataError);
  auto masked = make_corrector("kalman", kW, kH, {{"mask", 15}});
  try {
    masked->load_state(s);
    FAIL() << "a state of mask 21 loaded into mask 15";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("mask"), std::string::npos) << e.what();
  }
  // A state of a version without a parameter this one has: said so, not as a value.
  SavedState older = s;
  older.params.erase("mask");
  try {
    k->load_state(older);
    FAIL() << "a state without mask loaded";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("does not record mask"), std::string::npos) << e.what();
  }
}

TEST(StateLoad, RefusesDamagedBlocksAndChangesNothing) {
  auto k = make_corrector("kalman", kW, kH);
  Frame<float> out(kW, kH), o2(kW, kH);
  for (int i = 0; i < 5; ++i) k->process(frames()[static_cast<std::size_t>(i)].view(), out.view());
  const SavedState good = k->save_state();
  auto fresh = make_corrector("kalman", kW, kH);
  SavedState nan = good;
  for (auto& p : nan.planes)
    if (p.name == "p-bias") p.f32.back() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(fresh->load_state(nan), DataError);
  SavedState short_plane = good;
  for (auto& p : short_plane.planes)
    if (p.name == "p-cross") p.f32.pop_back();
  EXPECT_THROW(fresh->load_state(short_plane), DataError);
  SavedState missing = good;
  missing.planes.pop_back();
  EXPECT_THROW(fresh->load_state(missing), DataError);
  SavedState extra = good;
  extra.planes.push_back(extra.planes.back());
  EXPECT_THROW(fresh->load_state(extra), DataError);
  // Nothing changed: the refused corrector still starts from scratch like a new one.
  EXPECT_EQ(fresh->frames(), 0);
  auto ref = make_corrector("kalman", kW, kH);
  fresh->process(frames()[0].view(), out.view());
  ref->process(frames()[0].view(), o2.view());
  EXPECT_TRUE(same_bits(out, o2));
}

// Issue 21, item 1: the kalman kernel's workspaces are sized from the mask; a state's
// c-radius (-3, 500, 736, 10^6, ±10^12 overflowed the heap) must not reach the kernel.
TEST(StateLoad, KernelRadiusIsDerivedFromTheMaskNeverRead) {
  auto k = make_corrector("kalman", kW, kH, {{"threads", 2}});
  Frame<float> out(kW, kH), expect(kW, kH);
  for (int i = 0; i < 5; ++i) k->process(frames()[static_cast<std::size_t>(i)].view(), out.view());
  const SavedState good = k->save_state();
  k->process(frames()[5].view(), expect.view());
  for (double r : {-3.0, 500.0, 736.0, 1e6, 1e12, -1e12}) {
    SavedState bad = good;
    for (auto& p : bad.planes)
      if (p.name == "c-radius") p.f64[0] = r;
    auto fresh = make_corrector("kalman", kW, kH, {{"threads", 2}});
    try {
      fresh->load_state(bad);
    } catch (const DataError&) {
      continue;  // refusing the value is as good as ignoring it
    }
    fresh->process(frames()[5].view(), out.view());
    EXPECT_TRUE(same_bits(out, expect)) << "c-radius " << r;
  }
}

// A counter or flag stored as a value its type cannot hold is refused (no float-to-int UB).
TEST(StateLoad, RefusesCountersAndFlagsOutsideTheirType) {
  for (const std::string name : {"kalman", "kalman-robust", "gated-lms"}) {
    auto k = make_corrector(name, kW, kH);
    Frame<float> out(kW, kH);
    for (int i = 0; i < 3; ++i)
      k->process(frames()[static_cast<std::size_t>(i)].view(), out.view());
    const SavedState good = k->save_state();
    for (double v : {2.0, 0.5, -1.0, 1e300}) {
      SavedState bad = good;
      for (auto& p : bad.planes)
        if (p.name == "initialised") p.f64[0] = v;
      auto fresh = make_corrector(name, kW, kH);
      EXPECT_THROW(fresh->load_state(bad), DataError) << name << " initialised = " << v;
      EXPECT_EQ(fresh->frames(), 0);
    }
  }
}

SavedState state_after(const std::string& name, int n, const ParamMap& params = {}) {
  const Calibration cal = test_calibration();
  MethodContext ctx;
  if (method(name).needs_calibration) ctx.calibration = &cal;
  auto c = make_corrector(name, kW, kH, params, ctx);
  Frame<float> out(kW, kH);
  for (int i = 0; i < n; ++i) c->process(frames()[static_cast<std::size_t>(i)].view(), out.view());
  return c->save_state();
}

void set_block(SavedState& s, const std::string& name, std::size_t i, double v) {
  for (auto& p : s.planes)
    if (p.name == name) {
      if (p.is_f64)
        p.f64.at(i) = v;
      else
        p.f32.at(i) = static_cast<float>(v);
      return;
    }
  FAIL() << "no block " << name;
}

// The load must refuse `bad`, saying why with `what`, and leave the corrector as new.
void expect_refused(const SavedState& bad, const std::string& what, const std::string& why) {
  try {
    auto r = restore_corrector(bad, {}, {});
    FAIL() << why << ": the state was accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << why << ": " << e.what();
  }
}

// expect_refused() of `base` with element i of block `name` set to v.
void expect_refused_with(const SavedState& base, const std::string& name, std::size_t i, double v,
                         const std::string& what, const std::string& why) {
  SavedState bad = base;
  set_block(bad, name, i, v);
  expect_refused(bad, what, why);
}

// Issue 21, item 4: finite but absurd values from a CRC-valid state gave NaN output.
TEST(StateLoad, RefusesValuesNoRunCanProduce) {
  const SavedState k = state_after("kalman", 5);
  for (double v : {3e38, -3e38, 0.0, -1.0, 11.0}) {
    expect_refused_with(k, "gain", 7, v, "'gain'", "gain " + std::to_string(v));
  }
  for (double v : {3e38, -1e12}) {
    expect_refused_with(k, "offset", 3, v, "'offset'", "offset");
  }
  for (const char* p : {"p-gain", "p-bias"}) {
    expect_refused_with(k, p, 0, -1e-3, p, p);
  }
  expect_refused_with(k, "p-cross", 5, 3e38, "'p-cross'", "cross covariance 3e38");
  // Far beyond sqrt(P_AA·P_BB) ~ 150 after 5 frames.
  expect_refused_with(k, "p-cross", 5, 1e4, "'p-cross'", "cross covariance beyond Cauchy-Schwarz");
  expect_refused_with(k, "c-alpha", 0, 0.5, "c-alpha", "kernel constant unlike the parameters");
  expect_refused_with(k, "c-r", 0, 0.0, "c-r", "R = 0");
  expect_refused_with(k, "noise-var", 1, -5.0, "noise-var",
                      "a data-derived parameter out of its range");

  const SavedState lms = state_after("gated-lms", 5);
  for (double v : {0.0, -2.0, 3e38}) {
    expect_refused_with(lms, "s", 0, v, "'s'", "LMS data scale " + std::to_string(v));
  }
  expect_refused_with(lms, "correction-offset", 2, 3e38, "correction-offset", "LMS offset");

  const SavedState rob = state_after("kalman-robust", 5);
  expect_refused_with(rob, "c-clamp", 0, 3e38, "c-clamp", "innovation clamp");
  expect_refused_with(rob, "c-s2", 0, 0.0, "c-s2", "structure reference 0");

  const SavedState cs = state_after("cs", 5);
  expect_refused_with(cs, "deviation", 1, -1.0, "deviation", "negative deviation");
}

// kalman-mr's blocks are declared with bounds like kalman's: c = 1e39 is finite as a float64
// but infinite as the float the kernel takes; gains and variances no run can produce.
TEST(StateLoad, KalmanMrBlocksAreBounded) {
  const SavedState mr = state_after("kalman-mr", 5);
  expect_refused_with(mr, "c", 0, 1e39, "'c'", "kalman-mr c = 1e39");
  expect_refused_with(mr, "c", 0, -1e39, "'c'", "kalman-mr c = -1e39");
  for (double v : {3e38, -5.0, 0.0})
    expect_refused_with(mr, "g", 4, v, "'g'", "kalman-mr g = " + std::to_string(v));
  expect_refused_with(mr, "o", 4, 3e38, "'o'", "kalman-mr o = 3e38");
  for (const char* p : {"p-gg", "p-oo"}) expect_refused_with(mr, p, 2, -1.0, p, p);
  expect_refused_with(mr, "p-go", 2, 1e6, "'p-go'", "cross covariance beyond Cauchy-Schwarz");
  expect_refused_with(mr, "guess-dx", 0, 1e6, "'guess-dx'", "a shift beyond the frame");
  expect_refused_with(mr, "key-age", 0, 1e9, "'key-age'", "a key older than key-frames");
  expect_refused_with(mr, "y-prev", 1, -3e38, "'y-prev'", "a frame beyond any level");
}

// The flag the first frame sets must agree with the frame count: a state of 5 frames that says
// it has not started would skip the start while its counters say it has.
TEST(StateLoad, StartFlagAgreesWithTheFrameCount) {
  for (const std::string name : {"kalman", "kalman-dg", "kalman-robust", "lms", "gated-lms"}) {
    const SavedState started = state_after(name, 5);
    expect_refused_with(started, "initialised", 0, 0.0, "'initialised'", name + " unstarted");
    SavedState fresh = state_after(name, 0);
    fresh.frames = 3;
    expect_refused(fresh, "'initialised'", name + " started at frame 3 without a start");
  }
}

// The output of `c` on frames 0..n-1 of the test sequence.
std::vector<Frame<float>> run(Corrector& c, int n) {
  std::vector<Frame<float>> out;
  for (int i = 0; i < n; ++i) {
    Frame<float> o(kW, kH);
    c.process(frames()[static_cast<std::size_t>(i)].view(), o.view());
    out.push_back(std::move(o));
  }
  return out;
}

// A state saved before the first frame holds the fresh corrector's blocks: every block of it is
// bounded too (with initialised = 0 or no frame the bounds used to be skipped, and lms,
// gated-lms and kalman-dg then ran on the loaded planes: NaN or -3e38 output with exit 0). Each
// block set to an absurd value is refused naming it, or the loaded corrector behaves exactly
// like a fresh one.
TEST(StateLoad, NotStartedStatesAreBoundedAndLoadLikeFresh) {
  const Calibration cal = test_calibration();
  for (const auto& m : methods()) {
    MethodContext ctx;
    if (m.needs_calibration) ctx.calibration = &cal;
    auto ref = make_corrector(m.name, kW, kH, {}, ctx);
    const std::vector<Frame<float>> want = run(*ref, 3);
    const SavedState fresh = state_after(m.name, 0);
    {
      auto c = restore_corrector(fresh, {}, ctx);
      const std::vector<Frame<float>> got = run(*c, 3);
      for (int i = 0; i < 3; ++i)
        EXPECT_TRUE(same_bits(got[static_cast<std::size_t>(i)], want[static_cast<std::size_t>(i)]))
            << m.name << ": a loaded fresh state differs from a fresh corrector at frame " << i;
    }
    for (const StatePlane& p : fresh.planes) {
      // two-point's planes are its calibration: a different one is a different corrector.
      if (m.needs_calibration) break;
      if (p.size() == 0) continue;  // a block of what is off (structured's zoom) holds nothing
      for (double v : {-3e38, 1e30, 7.0}) {
        SavedState bad = fresh;
        set_block(bad, p.name, p.size() - 1, v);
        std::unique_ptr<Corrector> c;
        try {
          c = restore_corrector(bad, {}, ctx);
        } catch (const DataError& e) {
          EXPECT_NE(std::string(e.what()).find("'" + p.name + "'"), std::string::npos)
              << m.name << " " << p.name << " = " << v << ": " << e.what();
          continue;
        }
        const std::vector<Frame<float>> got = run(*c, 3);
        for (int i = 0; i < 3; ++i)
          ASSERT_TRUE(
              same_bits(got[static_cast<std::size_t>(i)], want[static_cast<std::size_t>(i)]))
              << m.name << ": block " << p.name << " = " << v << " of a state of no frame was "
              << "accepted and changed frame " << i;
      }
    }
  }
}

// Issue "Untrusted input, second pass", item 3: a CRC-valid lms or gated-lms state that had not
// started, its data-derived parameter marked absent while the header gives it, built the
// corrector from the header (no scratch for the median) and then derived the parameter into a
// null buffer (exit 139). The block must agree with the header either way.
TEST(StateLoad, OptionalParameterBlocksAgreeWithTheHeader) {
  struct Case {
    const char* method;
    ParamMap params;
    const char* block;
  };
  const Case cases[] = {{"gated-lms", {}, "threshold"},
                        {"lms", {{"adaptive", 1}}, "var-ref"},
                        {"gated-lms", {{"adaptive", 1}}, "var-ref"},
                        {"lms", {}, "scale"},
                        {"kalman", {}, "noise-var"},
                        {"kalman-mr", {}, "gain-sigma"}};
  for (const Case& k : cases) {
    const SavedState started = state_after(k.method, 3, k.params);
    ASSERT_TRUE(find_param(started.params, k.block)) << k.method << " " << k.block;
    // Not started, the block absent, the header still giving the value.
    SavedState absent = state_after(k.method, 0, k.params);
    absent.params[k.block] = *find_param(started.params, k.block);
    expect_refused(absent, "'" + std::string(k.block) + "'",
                   std::string(k.method) + ": " + k.block + " absent, header has it");
    // The block present while the header leaves the parameter to the data.
    SavedState present = started;
    present.params.erase(k.block);
    expect_refused(present, "'" + std::string(k.block) + "'",
                   std::string(k.method) + ": " + k.block + " present, header has none");
  }
}

// The LMS correction gain G may leave (0, ∞) in a real run, so its bound admits 0 and negative
// values: on float input a pixel at Y/S = -2 among neighbours at 1 converges to
// G = (1 - a)/(1 + a²) = -0.2 (the step along (Y/S, 1) that makes G·Y/S + O the desired 1),
// with a positive offset; such a state must load.
TEST(StateLoad, LmsStateWithANegativeCorrectionGainOfARealRunLoads) {
  auto c = make_corrector("lms", kW, kH);
  Frame<float> in(kW, kH), out(kW, kH);
  std::fill(in.data(), in.data() + in.pixels(), 1000.0f);
  const std::size_t at = static_cast<std::size_t>(10) * kW + 10;
  in.data()[at] = -2000.0f;
  for (int i = 0; i < 300; ++i) c->process(in.view(), out.view());
  const SavedState s = c->save_state();
  const StatePlane* g = s.find("correction-gain");
  ASSERT_TRUE(g);
  EXPECT_LT(g->f32[at], 0.0f);
  EXPECT_NO_THROW(restore_corrector(s, {}, {}));
}

// The header's parameters are checked against the method's table, and frame counts cannot
// overflow when counted on.
TEST(StateLoad, HeaderParametersAndFrameCountAreChecked) {
  const SavedState k = state_after("kalman", 3);
  SavedState alpha = k;
  alpha.params["alpha"] = 7;
  auto fresh = make_corrector("kalman", kW, kH);
  EXPECT_THROW(fresh->load_state(alpha), DataError);
  SavedState unknown = k;
  unknown.params["no-such-parameter"] = 1;
  EXPECT_THROW(fresh->load_state(unknown), DataError);
  for (long long f : {std::numeric_limits<long long>::max(), (1LL << 53) + 1}) {
    SavedState frames_bad = k;
    frames_bad.frames = f;
    EXPECT_THROW(fresh->load_state(frames_bad), DataError) << f;
  }
  EXPECT_EQ(fresh->frames(), 0);
}

// Every method's real state loads (the bounds hold for what the methods produce), also after a
// long run.
TEST(StateLoad, RealStatesOfEveryMethodPassTheBounds) {
  for (const auto& m : methods()) {
    for (int n : {0, 1, 2, 200}) {
      const SavedState s = state_after(m.name, n);
      EXPECT_NO_THROW(restore_corrector(s, {}, {})) << m.name << " after " << n << " frames";
    }
  }
}

// Issue 21, item 4: finite float32 input near the float range gave NaN output. Each method
// either corrects it to finite values or refuses it with a DataError that says so.
TEST(InputRange, AbsurdFiniteInputNeverGivesNaN) {
  for (const auto& m : methods()) {
    for (double scale : {1e34, 1e30, 1e7, 1e5, 1e-15, 1e-25, 1e-40}) {
      const Calibration cal = test_calibration();
      MethodContext ctx;
      if (m.needs_calibration) ctx.calibration = &cal;
      auto c = make_corrector(m.name, kW, kH, {}, ctx);
      Frame<float> in(kW, kH), out(kW, kH);
      try {
        for (int f = 0; f < 4; ++f) {
          const auto& raw = frames()[static_cast<std::size_t>(f)];
          for (std::size_t i = 0; i < in.pixels(); ++i)
            in.data()[i] = static_cast<float>(raw.data()[i] * scale);
          c->process(in.view(), out.view());
          for (std::size_t i = 0; i < out.pixels(); ++i)
            ASSERT_TRUE(std::isfinite(out.data()[i]))
                << m.name << " scale " << scale << " frame " << f << " pixel " << i;
        }
      } catch (const DataError& e) {
        EXPECT_NE(std::string(e.what()).find("scale the input"), std::string::npos) << e.what();
      }
    }
  }
}

TEST(WarmStart, KalmanStartsAtTheCalibrationWithSmallP) {
  const Calibration cal = test_calibration();
  for (const char* name : {"kalman", "kalman-dg", "kalman-robust"}) {
    auto cold = make_corrector(name, kW, kH);
    auto warm = make_corrector(name, kW, kH);
    warm->warm_start(cal);
    Frame<float> out(kW, kH);
    // Frame 0: the start is applied before the first update, so after it the warm gain is
    // still close to 1/gain, and P is about kWarmStartVariance of the cold P.
    cold->process(frames()[0].view(), out.view());
    warm->process(frames()[0].view(), out.view());
    const CorrectorState c = cold->state(), w = warm->state();
    double pc = 0, pw = 0, err = 0;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        pc += c.p_gain(x, y);
        pw += w.p_gain(x, y);
        const std::size_t i = static_cast<std::size_t>(y) * kW + x;
        err =
            std::max(err, std::fabs(static_cast<double>(w.gain(x, y)) - 1.0 / cal.gain.data()[i]));
      }
    EXPECT_LT(pw, 0.05 * pc) << name;
    EXPECT_LT(err, 0.02) << name;
    EXPECT_THROW(warm->warm_start(cal), InvalidArgument) << name << ": after the first frame";
  }
  auto lms = make_corrector("lms", kW, kH);
  EXPECT_THROW(lms->warm_start(cal), InvalidArgument);
  auto k = make_corrector("kalman", kW + 1, kH);
  EXPECT_THROW(k->warm_start(cal), InvalidArgument);
}

}  // namespace
}  // namespace irnuc
