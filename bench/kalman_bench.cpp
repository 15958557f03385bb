// SPDX-License-Identifier: Apache-2.0
// Microbenchmarks: the kalman corrector (one thread, all threads), its raw SIMD and scalar
// kernels, each SIMD target, and the local mean alone (irnuc::box_mean vs the kernel's).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/kalman_driver.hpp"
#include "engine/kalman_kernel.hpp"
#include "irnuc/boxmean.hpp"
#include "irnuc/kalman.hpp"

using namespace irnuc;

namespace {

constexpr int kMask = 21;
constexpr int kDistinct = 4;  // distinct input frames cycled through

// kDistinct 14-bit frames of a smooth scene with fixed-pattern noise.
std::vector<std::vector<std::uint16_t>> frames(int w, int h) {
  std::vector<std::vector<std::uint16_t>> seq(kDistinct);
  std::uint32_t s = 1;
  for (int k = 0; k < kDistinct; ++k) {
    seq[k].resize(static_cast<std::size_t>(w) * h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        s = s * 1664525u + 1013904223u;
        const double t = 8000 + 3000 * std::sin(0.013 * (x + 3 * k)) * std::cos(0.009 * y) +
                         static_cast<double>(s >> 24);
        seq[k][static_cast<std::size_t>(y) * w + x] =
            static_cast<std::uint16_t>(std::clamp(t, 0.0, 16383.0));
      }
  }
  return seq;
}

void set_pixels(benchmark::State& st, int w, int h) {
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(w) * h);
  st.counters["Mpix/s"] = benchmark::Counter(static_cast<double>(st.iterations()) * w * h / 1e6,
                                             benchmark::Counter::kIsRate);
}

KalmanParams params(int threads) {
  KalmanParams p;
  p.mask = kMask;
  p.gain_sigma = 0.05;
  p.bias_sigma = 300;
  p.noise_var = 100;
  p.threads = threads;
  return p;
}

// process() of the `kalman` method: range(0)×range(1) pixels, range(2) threads (0 = all).
void BM_KalmanProcess(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0)), h = static_cast<int>(st.range(1));
  const auto seq = frames(w, h);
  auto owner = make_corrector("kalman", w, h, params(static_cast<int>(st.range(2))));
  Corrector& k = *owner;
  Frame<float> out(w, h);
  int i = 0;
  for (auto _ : st) {
    k.process(ConstView<std::uint16_t>(seq[i++ % kDistinct].data(), w, h), out.view());
    benchmark::ClobberMemory();
  }
  set_pixels(st, w, h);
}

// Filter state for driving the raw kernels without a corrector: σ_A = 0.05, σ_B = 300 DN.
struct RawState : detail::KalmanDriver {
  Frame<float> out;
  detail::KalmanConsts c{0.9999f, 0.9999f, 100.0f, 5e-7f, 18.0f, kMask / 2};
  RawState(int w_, int h_) : KalmanDriver(w_, h_, kMask / 2, 0.05, 300.0), out(w_, h_) {}
};

template <bool kScalar>
void BM_KalmanKernel(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0)), h = static_cast<int>(st.range(1));
  const auto seq = frames(w, h);
  RawState s(w, h);
  int i = 0;
  for (auto _ : st) {
    const ConstView<std::uint16_t> in(seq[i++ % kDistinct].data(), w, h);
    if constexpr (kScalar)
      detail::kalman_band_scalar(in, s.out.view(), s.planes(), s.c, 0, h, s.ws, s.rows.data());
    else
      detail::kalman_band(in, s.out.view(), s.planes(), s.c, 0, h, s.ws, s.rows.data());
    benchmark::ClobberMemory();
  }
  set_pixels(st, w, h);
}

// The raw single-thread kernel on one SIMD target (range(2) indexes kalman_simd_targets()).
void BM_KalmanKernelTarget(benchmark::State& st) {
  const auto targets = detail::kalman_simd_targets();
  const auto ti = static_cast<std::size_t>(st.range(2));
  if (ti >= targets.size()) {
    st.SkipWithError("target not supported here");
    for (auto _ : st) {
    }
    return;
  }
  detail::kalman_force_simd_target(targets[ti]);
  st.SetLabel(targets[ti]);
  BM_KalmanKernel<false>(st);
  detail::kalman_force_simd_target("");
}

void BM_BoxMean(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0)), h = static_cast<int>(st.range(1));
  const auto seq = frames(w, h);
  Frame<float> out(w, h);
  for (auto _ : st) {
    box_mean(ConstView<std::uint16_t>(seq[0].data(), w, h), out.view(), kMask / 2);
    benchmark::ClobberMemory();
  }
  set_pixels(st, w, h);
}

void BM_KernelLocalMean(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0)), h = static_cast<int>(st.range(1));
  const auto seq = frames(w, h);
  Frame<float> out(w, h);
  detail::KalmanWorkspace ws(w, kMask / 2);
  for (auto _ : st) {
    detail::kalman_local_mean(ConstView<std::uint16_t>(seq[0].data(), w, h), out.view(), kMask / 2,
                              0, h, ws);
    benchmark::ClobberMemory();
  }
  set_pixels(st, w, h);
}

const std::vector<std::pair<int, int>> kSizes = {
    {128, 128}, {320, 240}, {640, 512}, {1280, 1024}, {2048, 2048}};

void sizes(benchmark::internal::Benchmark* b) {
  for (auto [w, h] : kSizes) b->Args({w, h});
}
void sizes_threads(benchmark::internal::Benchmark* b) {
  b->ArgNames({"w", "h", "threads"});
  for (int t : {1, 0})
    for (auto [w, h] : kSizes) b->Args({w, h, t});
}
void targets(benchmark::internal::Benchmark* b) {
  b->ArgNames({"w", "h", "target"});
  for (int t = 0; t < 5; ++t) b->Args({640, 512, t});
}

}  // namespace

BENCHMARK(BM_KalmanProcess)->Apply(sizes_threads)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_KalmanKernel<false>)
    ->Name("BM_KalmanKernelSimd")
    ->Apply(sizes)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_KalmanKernel<true>)
    ->Name("BM_KalmanKernelScalar")
    ->Apply(sizes)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_KalmanKernelTarget)->Apply(targets)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BoxMean)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_KernelLocalMean)->Apply(sizes)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
