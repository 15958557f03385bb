// SPDX-License-Identifier: Apache-2.0
// `irnuc bench`: throughput and latency of a corrector (default kalman) against the machine's
// memory roofline.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fmt/core.h>
#include <stdlib.h>  // getloadavg
#include <unistd.h>

#include "cli_options.hpp"
#include "commands.hpp"
#include "irnuc/corrector.hpp"
#include "irnuc/error.hpp"
#include "irnuc/kalman.hpp"
#include "irnuc/number_text.hpp"
#include "irnuc/simd.hpp"

namespace irnuc::cli {
namespace {

// Bytes the filter must move per pixel and frame: 5 float32 state planes read and written,
// the u16 input read and the float32 output written (no write-allocate counted).
constexpr double kBytesPerPixel = 5 * 2 * 4 + 2 + 4;
constexpr int kRepeats = 5;

struct BenchArgs {
  std::string size = "640x512";
  int frames = 200;
  int threads = 0;
  std::optional<int> mask;  ///< unset: the method's own default
  std::string method = "kalman";
  bool roofline = true;  ///< --no-roofline: the kernel only, no memory-bandwidth pass
};

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
  return v[std::min(i, v.size() - 1)];
}

// A 14-bit scene drifting across a sensor with per-pixel gain and bias and temporal noise:
// enough structure that the filter works as on real data. Generated before timing.
std::vector<std::vector<std::uint16_t>> synthetic_sequence(int w, int h, int count) {
  const std::size_t n = static_cast<std::size_t>(w) * h;
  std::vector<float> gain(n), bias(n);
  std::uint64_t s = 0x9E3779B97F4A7C15ull;
  auto uniform = [&s] {  // splitmix64 → [0, 1)
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  };
  for (std::size_t i = 0; i < n; ++i) {
    gain[i] = static_cast<float>(0.9 + 0.2 * uniform());
    bias[i] = static_cast<float>(600.0 * (uniform() - 0.5));
  }
  std::vector<std::vector<std::uint16_t>> seq(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    auto& f = seq[static_cast<std::size_t>(k)];
    f.resize(n);
    std::vector<double> sx(static_cast<std::size_t>(w));
    for (int x = 0; x < w; ++x) sx[static_cast<std::size_t>(x)] = std::sin(0.013 * (x + 3.0 * k));
    for (int y = 0; y < h; ++y) {
      const double cy = std::cos(0.009 * (y + 2.0 * k));
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        const double t = 8000 + 3000 * sx[static_cast<std::size_t>(x)] * cy;
        const double v = gain[i] * t + bias[i] + 6.0 * (uniform() - 0.5);
        f[i] = static_cast<std::uint16_t>(std::clamp(std::lround(v), 0L, 16383L));
      }
    }
  }
  return seq;
}

struct KernelResult {
  double mpix_median, mpix_min, mpix_max, lat_median_ms, lat_p99_ms;
  ParamMap effective;  ///< the parameters the corrector ran with (defaults and derived ones)
};

KernelResult bench_kernel(const BenchArgs& a, int w, int h) {
  const int distinct = std::clamp(a.frames, 1, 16);
  const auto seq = synthetic_sequence(w, h, distinct);
  // Any registered method: mask and threads are passed where the method has them.
  const MethodInfo& info = method(a.method);
  ParamMap p;
  for (const auto& spec : info.params) {
    if (spec.name == "mask" && a.mask) p["mask"] = *a.mask;
    if (spec.name == "threads") p["threads"] = a.threads;
  }
  const auto corrector = make_corrector(a.method, w, h, p);
  Corrector& k = *corrector;
  Frame<float> out(w, h);
  auto frame = [&](int i) {
    return ConstView<std::uint16_t>(seq[static_cast<std::size_t>(i % distinct)].data(), w, h);
  };
  // Warm-up: the first frame derives the automatic parameters; the rest page in the state.
  for (int i = 0; i < std::min(a.frames, 10); ++i) k.process(frame(i), out.view());
  std::vector<double> mpix, lat;
  lat.reserve(static_cast<std::size_t>(kRepeats) * a.frames);
  const double pixels = static_cast<double>(w) * h;
  for (int r = 0; r < kRepeats; ++r) {
    const auto t0 = Clock::now();
    auto prev = t0;
    for (int i = 0; i < a.frames; ++i) {
      k.process(frame(i), out.view());
      const auto now = Clock::now();
      lat.push_back(seconds(prev, now) * 1e3);
      prev = now;
    }
    mpix.push_back(pixels * a.frames / seconds(t0, prev) / 1e6);
  }
  return {median(mpix),
          *std::min_element(mpix.begin(), mpix.end()),
          *std::max_element(mpix.begin(), mpix.end()),
          median(lat),
          quantile(lat, 0.99),
          k.effective_params()};
}

struct TriadResult {
  double gbs_stream, gbs_with_wa, mib_per_array;
};

// STREAM triad a[i] = b[i] + s·c[i] over `threads` threads on arrays sized to 4× the last-level
// cache in total, so every pass streams from DRAM.
TriadResult bench_triad(int threads) {
  long l3 = sysconf(_SC_LEVEL3_CACHE_SIZE);
  if (l3 <= 0) l3 = 64L << 20;
  const std::size_t bytes = std::clamp<std::size_t>(static_cast<std::size_t>(l3) * 4 / 3,
                                                    std::size_t{128} << 20, std::size_t{1} << 30);
  const std::size_t n = bytes / sizeof(double);
  struct Free {
    void operator()(double* p) const noexcept { ::operator delete (p, std::align_val_t{64}); }
  };
  auto alloc = [&] {
    return std::unique_ptr<double, Free>(
        static_cast<double*>(::operator new (n * sizeof(double), std::align_val_t{64})));
  };
  auto pa = alloc(), pb = alloc(), pc = alloc();
  double* A = pa.get();
  double* B = pb.get();
  double* C = pc.get();
  auto parallel = [threads](auto&& body) {
    std::vector<std::thread> ts;
    for (int t = 1; t < threads; ++t) ts.emplace_back(body, t);
    body(0);
    for (auto& t : ts) t.join();
  };
  auto range = [&](int t) {
    return std::pair{n * static_cast<std::size_t>(t) / threads,
                     n * static_cast<std::size_t>(t + 1) / threads};
  };
  // First touch from the thread that will stream the range.
  parallel([&](int t) {
    const auto [lo, hi] = range(t);
    for (std::size_t i = lo; i < hi; ++i) {
      A[i] = 0.0;
      B[i] = 1.0;
      C[i] = 2.0;
    }
  });
  std::vector<double> gbs;
  for (int r = 0; r < kRepeats; ++r) {
    const double s = 0.5 + r;
    const auto t0 = Clock::now();
    parallel([&](int t) {
      const auto [lo, hi] = range(t);
      for (std::size_t i = lo; i < hi; ++i) A[i] = B[i] + s * C[i];
    });
    gbs.push_back(3.0 * sizeof(double) * static_cast<double>(n) / seconds(t0, Clock::now()) / 1e9);
  }
  // Keep the result observable so the passes cannot be dropped.
  volatile double sink = A[n / 2];
  (void)sink;
  const double g = median(gbs);
  return {g, g * 4.0 / 3.0, static_cast<double>(bytes) / (1 << 20)};
}

void run(const BenchArgs& a) {
  const auto [w, h] = parse_size(a.size);
  if (w <= 0 || h <= 0) throw InvalidArgument("bench: --size must be positive");
  if (a.frames < 1) throw InvalidArgument("bench: --frames must be >= 1");
  if (a.threads < 0) throw InvalidArgument("bench: --threads must be >= 0");
  const int threads = a.threads > 0
                          ? a.threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  // Other processes share the machine: the load average says how far to trust the figures.
  double load[1] = {-1.0};
  if (getloadavg(load, 1) != 1) load[0] = -1.0;
  const KernelResult kr = bench_kernel(a, w, h);
  const double pixels = static_cast<double>(w) * h;
  const auto mask = kr.effective.find("mask");
  fmt::print("irnuc bench: {} {}x{}, {}u16 input, {} thread{}, SIMD target {}\n", a.method, w, h,
             mask == kr.effective.end() ? std::string()
                                        : fmt::format("mask {}, ", format_number(mask->second)),
             threads, threads == 1 ? "" : "s", simd_target());
  fmt::print(
      "  {} frames x {} repeats (median; min..max over repeats); load average {:.2f} on {} CPUs\n",
      a.frames, kRepeats, load[0], std::thread::hardware_concurrency());
  fmt::print("  {:<50} {:>10.1f}   ({:.1f} .. {:.1f})\n", "kernel throughput [Mpix/s]",
             kr.mpix_median, kr.mpix_min, kr.mpix_max);
  fmt::print("  {:<50} {:>10.1f}\n", "kernel throughput [frames/s]", kr.mpix_median * 1e6 / pixels);
  // Preemption by other processes shows as latency outliers that the repeat totals include.
  fmt::print("  {:<50} {:>10.1f}   (pixels / median frame time)\n",
             "  at the median frame time [Mpix/s]", pixels / (kr.lat_median_ms * 1e-3) / 1e6);
  fmt::print("  {:<50} {:>10.3f}\n", "process() latency, median [ms]", kr.lat_median_ms);
  fmt::print("  {:<50} {:>10.3f}\n", "process() latency, p99 [ms]", kr.lat_p99_ms);
  if (!a.roofline) {
    fmt::print("{} {}x{}: {:.1f} Mpix/s\n", a.method, w, h, kr.mpix_median);
    return;
  }
  const TriadResult tr = bench_triad(threads);
  // The roofline divides the bytes the memory system really moved per second (the triad's
  // write-allocate read included: its store target is read before being overwritten) by the
  // bytes the filter must move. The STREAM convention (24 B/elem) under-counts the triad's traffic
  // by a quarter, while the kernel's writes are mostly in-place updates of lines it already read.
  const double roof = tr.gbs_with_wa * 1e9 / kBytesPerPixel / 1e6;
  const double roof_stream = tr.gbs_stream * 1e9 / kBytesPerPixel / 1e6;
  const double pct = 100.0 * kr.mpix_median / roof;
  fmt::print("  {:<50} {:>10.1f}   (3 x {:.0f} MiB arrays, {} thread{})\n",
             "triad bandwidth, 24 B/elem (STREAM) [GB/s]", tr.gbs_stream, tr.mib_per_array, threads,
             threads == 1 ? "" : "s");
  fmt::print("  {:<50} {:>10.1f}   (bytes actually moved: used for the roofline)\n",
             "  with the write-allocate read, 32 B/elem [GB/s]", tr.gbs_with_wa);
  fmt::print("  {:<50} {:>10.1f}   (write-allocate bandwidth / {:.0f} B/pixel)\n",
             "roofline [Mpix/s]", roof, kBytesPerPixel);
  fmt::print("  {:<50} {:>10.1f}   ({:.1f}% of it; STREAM-count bandwidth / {:.0f} B/pixel)\n",
             "  STREAM-convention roofline [Mpix/s]", roof_stream,
             100.0 * kr.mpix_median / roof_stream, kBytesPerPixel);
  const long l3 = sysconf(_SC_LEVEL3_CACHE_SIZE);
  const double set_mib = kBytesPerPixel * pixels / (1 << 20);
  if (l3 > 0 && set_mib * (1 << 20) < static_cast<double>(l3))
    fmt::print(
        "  note: the {:.0f} MiB working set fits the {:.0f} MiB last-level cache, which can beat "
        "DRAM\n",
        set_mib, static_cast<double>(l3) / (1 << 20));
  fmt::print("{} {}x{}: {:.1f} Mpix/s, {:.1f}% of roofline\n", a.method, w, h, kr.mpix_median, pct);
}

}  // namespace

static void add_bench(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  auto* c = app.add_subcommand(
      "bench",
      "measure a corrector's throughput and latency (default kalman) against the memory roofline");
  c->add_option("--size", a->size, "frame size WxH")->capture_default_str();
  c->add_option("--frames", a->frames, "frames per timed repeat")->capture_default_str();
  c->add_option("--threads", a->threads, "worker threads, 0 = all hardware threads")
      ->capture_default_str();
  c->add_option("--mask", a->mask,
                "local-mean window side (odd; default: the method's own, as `irnuc correct`)");
  c->add_option(
       "--method", a->method,
       "the method to time (any of `irnuc methods`; the roofline counts kalman's 46 B/pixel)")
      ->capture_default_str();
  c->add_flag("!--no-roofline", a->roofline,
              "time the kernel only: skip the memory-bandwidth (triad) pass and the roofline");
  c->callback([a] { run(*a); });
}

static CommandRegistrar reg(70, add_bench);

}  // namespace irnuc::cli
