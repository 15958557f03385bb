// SPDX-License-Identifier: Apache-2.0
// Every registered method's declared working bytes (MethodInfo::working_bytes) bound what its
// corrector really allocates, within a small factor: counted by this executable's operator new.
#include <gtest/gtest.h>
#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <string>
#include <vector>

#include "core/test_sequences.hpp"
#include "irnuc/corrector.hpp"
#include "irnuc/two_point.hpp"

namespace {

// Live and peak bytes of every operator new of the process (the core allocates only through
// it: Frame's aligned new, std::vector), as malloc reports their usable size.
std::atomic<long long> g_live{0}, g_peak{0};

void* counted(void* p) {
  if (!p) throw std::bad_alloc();
  const long long now = g_live += static_cast<long long>(malloc_usable_size(p));
  long long peak = g_peak.load();
  while (now > peak && !g_peak.compare_exchange_weak(peak, now)) {
  }
  return p;
}

void uncounted(void* p) noexcept {
  if (!p) return;
  g_live -= static_cast<long long>(malloc_usable_size(p));
  std::free(p);
}

void* aligned(std::size_t n, std::align_val_t a) {
  const std::size_t al = std::max(static_cast<std::size_t>(a), sizeof(void*));
  void* p = nullptr;
  if (posix_memalign(&p, al, n ? n : 1) != 0) p = nullptr;
  return counted(p);
}

}  // namespace

void* operator new(std::size_t n) { return counted(std::malloc(n ? n : 1)); }
void* operator new[](std::size_t n) { return counted(std::malloc(n ? n : 1)); }
void* operator new(std::size_t n, std::align_val_t a) { return aligned(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return aligned(n, a); }
void operator delete(void* p) noexcept { uncounted(p); }
void operator delete[](void* p) noexcept { uncounted(p); }
void operator delete(void* p, std::size_t) noexcept { uncounted(p); }
void operator delete[](void* p, std::size_t) noexcept { uncounted(p); }
void operator delete(void* p, std::align_val_t) noexcept { uncounted(p); }
void operator delete[](void* p, std::align_val_t) noexcept { uncounted(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { uncounted(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { uncounted(p); }

namespace irnuc {
namespace {

struct Measured {
  long long peak = 0;  // bytes above what was live before the corrector was made
};

// Builds `m` for w×h with `params`, runs `frames` frames of a panning sequence (the last one f32
// with NaN samples, so the bad-pixel stage is built) and returns the peak of what it allocated.
Measured measure(const MethodInfo& m, int w, int h, const ParamMap& params, int frames) {
  test::Seq14 seq(w, h, 7, 1.3, 0.7, 0.0);
  std::vector<std::vector<std::uint16_t>> in;
  for (int k = 0; k < frames; ++k) in.push_back(seq.frame(k));
  std::vector<float> nan_frame(in.back().begin(), in.back().end());
  for (std::size_t i = 0; i < nan_frame.size(); i += 97)
    nan_frame[i] = std::numeric_limits<float>::quiet_NaN();
  Frame<float> out(w, h);
  Calibration cal{Frame<float>(w, h), Frame<float>(w, h)};
  std::fill(cal.gain.data(), cal.gain.data() + cal.gain.pixels(), 1.0f);
  std::fill(cal.offset.data(), cal.offset.data() + cal.offset.pixels(), 0.0f);
  MethodContext ctx;
  if (m.needs_calibration) ctx.calibration = &cal;
  const long long base = g_live.load();
  g_peak = base;
  {
    auto c = m.make(w, h, params, ctx);
    for (int k = 0; k + 1 < frames; ++k)
      c->process(ConstView<std::uint16_t>(in[static_cast<std::size_t>(k)].data(), w, h, w),
                 out.view());

    c->process(ConstView<float>(nan_frame.data(), w, h, w), out.view());
  }
  return {g_peak.load() - base};
}

// The declared bytes bound the real ones, and are no more than twice them plus 64 kB (what a
// stale declaration that forgot or invented a plane would break).
void expect_declared(const MethodInfo& m, int w, int h, const ParamMap& params) {
  const Measured real = measure(m, w, h, params, 6);
  const double declared = static_cast<double>(m.working_bytes(w, h, params));
  std::string given;
  for (const auto& [k, v] : params) given += " " + k + "=" + std::to_string(v);
  SCOPED_TRACE(m.name + " " + std::to_string(w) + "x" + std::to_string(h) + given + ": declared " +
               std::to_string(static_cast<long long>(declared)) + " bytes, allocated " +
               std::to_string(real.peak));
  EXPECT_GE(declared, static_cast<double>(real.peak));
  EXPECT_LE(declared, 2.0 * static_cast<double>(real.peak) + 65536.0);
}

bool takes_threads(const MethodInfo& m) {
  return std::any_of(m.params.begin(), m.params.end(),
                     [](const ParamSpec& p) { return p.name == "threads"; });
}

TEST(MethodMemory, EveryMethodDeclaresAnUpperBoundOfWhatItAllocates) {
  for (const MethodInfo& m : methods()) {
    ASSERT_TRUE(m.working_bytes) << m.name;
    for (auto [w, h] : {std::pair{160, 128}, std::pair{331, 203}}) {
      expect_declared(m, w, h, {});
      if (takes_threads(m)) {
        expect_declared(m, w, h, {{"threads", 1}});
        expect_declared(m, w, h, {{"threads", 3}});
      }
    }
  }
}

// The bound is per pixel: a frame four times the area is declared about four times the bytes,
// so a huge frame is refused by what its size needs.
TEST(MethodMemory, DeclarationsGrowWithTheFrame) {
  for (const MethodInfo& m : methods()) {
    const ParamMap one = takes_threads(m) ? ParamMap{{"threads", 1}} : ParamMap{};
    const double small = static_cast<double>(m.working_bytes(640, 512, one));
    const double big = static_cast<double>(m.working_bytes(2560, 2048, one));
    EXPECT_GT(big, 12.0 * small) << m.name;
    EXPECT_LT(big, 17.0 * small) << m.name;
  }
}

}  // namespace
}  // namespace irnuc
