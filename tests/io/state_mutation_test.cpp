// SPDX-License-Identifier: Apache-2.0
// CRC-valid mutations of real state files of every method (issue 21): each mutated file is
// refused with a DataError or, once loaded, corrects two real frames to finite, bounded values;
// never a signal, never an allocation beyond 300 MB.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "io_test_util.hpp"
#include "irnuc/corrector.hpp"
#include "irnuc/error.hpp"
#include "irnuc/io.hpp"
#include "irnuc/simulate.hpp"
#include "irnuc/state.hpp"

using namespace irnuc;
using namespace iotest;

namespace {

// (y − B)/max(A, 10^-3) with |B| ≤ 2^36 and 16-bit input, and the rivals' equivalents, stay
// far below this; a larger magnitude means a bound let an absurd state through.
constexpr double kOutBound = 1125899906842624.0;  // 2^50

struct Source {
  std::string name;
  int w, h;
  std::vector<Frame<std::uint16_t>> frames;  // 30 to learn from, then 2 to correct
};

Source simulated() {
  Source s;
  s.name = "simulated";
  s.w = 48;
  s.h = 40;
  SimulationParams p;
  p.width = s.w;
  p.height = s.h;
  p.frames = 32;
  p.seed = 11;
  Simulator sim(p);
  Frame<float> truth(s.w, s.h);
  for (int i = 0; i < 32; ++i) {
    Frame<std::uint16_t> raw(s.w, s.h);
    sim.next(truth.view(), raw.view());
    s.frames.push_back(std::move(raw));
  }
  return s;
}

// The Lepton 3 dump of ../shared/data (absent on a fresh machine: then only the simulation).
bool lepton(Source& s) {
  const std::string data = shared_data();
  if (data.empty()) return false;
  RawHints h;
  h.width = 160;
  h.height = 120;
  h.type = PixelType::u16;
  auto r = open_sequence(data + "/lepton3/lepton3_hand_2be2555_100x120x160_u16le.raw", h);
  s.name = "lepton3";
  s.w = 160;
  s.h = 120;
  s.frames.clear();
  AnyConstView v;
  while (s.frames.size() < 32 && r->next(v)) {
    Frame<std::uint16_t> f(160, 120);
    for (int y = 0; y < 120; ++y)
      std::memcpy(
          f.data() + static_cast<std::size_t>(y) * 160,
          static_cast<const unsigned char*>(v.data) + static_cast<std::size_t>(y) * v.stride * 2,
          160 * 2);
    s.frames.push_back(std::move(f));
  }
  return s.frames.size() == 32;
}

Calibration calibration(int w, int h) {
  Calibration c{Frame<float>(w, h), Frame<float>(w, h)};
  for (std::size_t i = 0; i < c.gain.pixels(); ++i) {
    c.gain.data()[i] = 1.0f + 0.002f * static_cast<float>(i % 5);
    c.offset.data()[i] = -2.0f * static_cast<float>(i % 3);
  }
  return c;
}

// Values a hostile writer would try, and scalings of the stored value.
double hostile_value(std::mt19937_64& rng, double old) {
  static const double fixed[] = {3e38,  -3e38, 1e38,  -1e38, 0.0,  -0.0,  -1.0,  1e-38,
                                 1e-45, 1e10,  -1e10, 7e10,  1e20, 65535, 2.0,   0.5,
                                 1e-6,  1e12,  -1e12, 4e9,   1e30, -1e30, 1e-30, 1e15};
  std::uniform_int_distribution<int> pick(0, 3);
  switch (pick(rng)) {
    case 0:
    case 1: return fixed[std::uniform_int_distribution<std::size_t>(0, std::size(fixed) - 1)(rng)];
    case 2: return old * std::pow(10.0, std::uniform_real_distribution<double>(-8, 8)(rng));
    default: return -old + std::uniform_real_distribution<double>(-2, 2)(rng);
  }
}

// One mutation of a saved state: a block value, a run of a block, a header parameter, the frame
// count, or raw bytes of the file (with the CRC made valid again).
void mutate(std::mt19937_64& rng, SavedState& s, int kind) {
  auto& p = s.planes[std::uniform_int_distribution<std::size_t>(0, s.planes.size() - 1)(rng)];
  auto set = [&](std::size_t i, double v) {
    if (p.is_f64)
      p.f64[i] = v;
    else
      p.f32[i] = static_cast<float>(v);
  };
  auto get = [&](std::size_t i) { return p.is_f64 ? p.f64[i] : static_cast<double>(p.f32[i]); };
  if (p.size() == 0) return;
  std::uniform_int_distribution<std::size_t> at(0, p.size() - 1);
  switch (kind) {
    case 0: {  // one value
      const std::size_t i = at(rng);
      set(i, hostile_value(rng, get(i)));
      break;
    }
    case 1: {  // a whole block
      const double v = hostile_value(rng, get(0));
      for (std::size_t i = 0; i < p.size(); ++i) set(i, v);
      break;
    }
    case 2: {  // a header parameter
      if (s.params.empty()) break;
      auto it = s.params.begin();
      std::advance(it, std::uniform_int_distribution<std::size_t>(0, s.params.size() - 1)(rng));
      it->second = hostile_value(rng, it->second);
      break;
    }
    default: {  // the frame count
      const long long cands[] = {-1, 0, 1LL << 53, (1LL << 62), 9223372036854775807LL};
      s.frames = cands[std::uniform_int_distribution<int>(0, 4)(rng)];
      break;
    }
  }
}

// Byte flips inside the file (header text or blocks), the CRC recomputed.
void flip_bytes(std::mt19937_64& rng, std::vector<unsigned char>& b) {
  const int n = std::uniform_int_distribution<int>(1, 8)(rng);
  for (int k = 0; k < n; ++k) {
    const std::size_t i = std::uniform_int_distribution<std::size_t>(8, b.size() - 5)(rng);
    b[i] = static_cast<unsigned char>(rng());
  }
  const std::uint32_t crc = crc32(b.data(), b.size() - 4);
  std::memcpy(b.data() + b.size() - 4, &crc, 4);
}

// Loads `path` and corrects two frames. Returns "" when the file was refused (`refused` set) or
// the output is fine, else what is wrong.
std::string try_case(const std::string& path, const Source& src, const Calibration& cal,
                     const MethodInfo& m, bool& refused) {
  refused = true;
  std::unique_ptr<Corrector> c;
  try {
    const SavedState s = load_state_file(path);
    MethodContext ctx;
    if (m.needs_calibration) ctx.calibration = &cal;
    ParamMap overrides;
    for (const auto& spec : m.params)
      if (spec.name == "threads") overrides["threads"] = 1;
    c = restore_corrector(s, s.method == m.name ? overrides : ParamMap{}, ctx);
  } catch (const DataError&) {
    return "";
  } catch (const InvalidArgument&) {
    return "";
  }
  if (c->width() != src.w || c->height() != src.h) return "";
  Frame<float> out(src.w, src.h);
  for (int f = 30; f < 32; ++f) {
    const auto& in = src.frames[static_cast<std::size_t>(f)];
    try {
      c->process(in.view(), out.view());
    } catch (const DataError&) {
      return "";
    }
    double lo = 1e30, hi = -1e30;
    for (std::size_t i = 0; i < in.pixels(); ++i) {
      lo = std::min(lo, static_cast<double>(in.data()[i]));
      hi = std::max(hi, static_cast<double>(in.data()[i]));
    }
    const bool robust = c->name() == "kalman-robust";
    for (std::size_t i = 0; i < out.pixels(); ++i) {
      const double v = out.data()[i];
      if (!std::isfinite(v)) return "non-finite output at pixel " + std::to_string(i);
      if (std::fabs(v) > kOutBound) return "output " + std::to_string(v) + " beyond 2^50";
      // kalman-robust promises output within the input range widened by its span.
      if (robust && (v < lo - (hi - lo) - 1 || v > hi + (hi - lo) + 1))
        return "kalman-robust output " + std::to_string(v) + " outside its bound";
    }
  }
  refused = false;
  return "";
}

}  // namespace

TEST(StateMutation, CrcValidMutationsOfRealStatesAreRefusedOrHarmless) {
  const std::string dir = scratch();
  std::vector<Source> sources;
  sources.push_back(simulated());
  Source real;
  if (lepton(real)) sources.push_back(std::move(real));
  int pipefd[2];
  ASSERT_EQ(::pipe(pipefd), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(pipefd[0]);
    auto say = [&](const std::string& m) {
      ssize_t k = ::write(pipefd[1], m.data(), m.size());
      (void)k;
    };
#ifndef IRNUC_TEST_ASAN
    // ASan reserves terabytes of shadow: the cap is for the plain build.
    rlimit lim{};
    ::getrlimit(RLIMIT_AS, &lim);
    rlimit small{std::size_t{300} << 20, lim.rlim_max};
    if (::setrlimit(RLIMIT_AS, &small) != 0) say("FAIL setrlimit\n");
#endif
    std::mt19937_64 rng(20261218);
    int cases = 0, refused = 0;
    for (const Source& src : sources) {
      const Calibration cal = calibration(src.w, src.h);
      for (const auto& m : methods()) {
        MethodContext ctx;
        if (m.needs_calibration) ctx.calibration = &cal;
        // The state after 30 frames, and the state before the first frame (whose blocks a load
        // once left unchecked).
        for (const int learn : {30, 0}) {
          auto c = make_corrector(m.name, src.w, src.h, {}, ctx);
          Frame<float> out(src.w, src.h);
          for (int f = 0; f < learn; ++f)
            c->process(src.frames[static_cast<std::size_t>(f)].view(), out.view());
          const std::string good = dir + "/" + m.name + ".irnuc";
          save_state_file(good, c->save_state());
          const std::vector<unsigned char> bytes = read_bytes(good);
          // Per method and source, 70 + 30 cases with the real data, 130 + 40 without: over 1,000.
          const bool real = sources.size() > 1;
          const int per_state = learn > 0 ? (real ? 70 : 130) : (real ? 30 : 40);
          for (int k = 0; k < per_state; ++k, ++cases) {
            const std::string bad = dir + "/case.irnuc";
            const int kind = static_cast<int>(rng() % 10);
            if (kind < 7) {
              SavedState s = load_state_file(good);
              mutate(rng, s, kind < 3 ? 0 : kind < 5 ? 1 : kind < 6 ? 2 : 3);
              save_state_file(bad, s);
            } else {
              std::vector<unsigned char> b = bytes;
              flip_bytes(rng, b);
              write_bytes(bad, b);
            }
            say("case " + std::to_string(cases) + " " + src.name + " " + m.name + " after " +
                std::to_string(learn) + " frames\n");
            bool no = false;
            const std::string what = try_case(bad, src, cal, m, no);
            refused += no;
            if (!what.empty()) {
              // Keep the reproducer for the report.
              const std::string keep = dir + "/failed-" + std::to_string(cases) + ".irnuc";
              std::rename(bad.c_str(), keep.c_str());
              say("FAIL " + src.name + " " + m.name + " (" + std::to_string(learn) +
                  " frames) case " + std::to_string(cases) + ": " + what + " (" + keep + ")\n");
            }
          }
        }
      }
    }
    say("DONE " + std::to_string(cases) + " cases, " + std::to_string(refused) + " refused\n");
    ::_exit(0);
  }
  ::close(pipefd[1]);
  std::string log;
  char buf[4096];
  for (ssize_t k; (k = ::read(pipefd[0], buf, sizeof buf)) > 0;) log.append(buf, buf + k);
  ::close(pipefd[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const std::size_t last = log.rfind("case ");
  const std::string where =
      last == std::string::npos ? "before any case" : log.substr(last, log.find('\n', last) - last);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
      << "the child died (signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0) << ") at "
      << where;
  std::size_t fails = 0;
  for (std::size_t at = 0; (at = log.find("FAIL", at)) != std::string::npos; ++at) {
    ++fails;
    if (fails <= 20) ADD_FAILURE() << log.substr(at, log.find('\n', at) - at);
  }
  EXPECT_EQ(fails, 0u);
  const std::size_t done = log.find("DONE");
  ASSERT_NE(done, std::string::npos) << "the child did not finish: " << where;
  std::printf("%s", log.substr(done).c_str());
  EXPECT_GE(std::stoi(log.substr(done + 5)), 1000);
}
