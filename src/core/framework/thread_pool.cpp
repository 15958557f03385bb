// SPDX-License-Identifier: Apache-2.0
// A persistent worker pool: one job at a time, tasks claimed from an atomic counter.
#include "framework/thread_pool.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace irnuc::detail {
namespace {

inline void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

// Spins (~70 µs: a pause is ~18 ns on the reference machine) before sleeping: back-to-back
// frames then find the workers awake (a futex wake-up costs tens of µs in a VM), while a pool
// idle for longer costs nothing.
constexpr int kSpins = 4000;

}  // namespace

ThreadPool::ThreadPool(int threads) {
  const int n = threads > 1 ? threads - 1 : 0;
  workers_.reserve(static_cast<std::size_t>(n));
  try {
    for (int i = 0; i < n; ++i) workers_.emplace_back([this, i] { worker(i + 1); });
  } catch (...) {
    stop_and_join();  // joinable threads must not reach ~thread
    throw;
  }
}

ThreadPool::~ThreadPool() { stop_and_join(); }

void ThreadPool::stop_and_join() noexcept {
  stop_.store(true, std::memory_order_relaxed);
  wake_.fetch_add(1, std::memory_order_release);
  wake_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::drain(int who) noexcept {
  std::uint64_t c = claim_.load(std::memory_order_acquire);
  for (;;) {
    const auto tasks = static_cast<std::uint32_t>((c >> 16) & 0xffff);
    const auto next = static_cast<std::uint32_t>(c & 0xffff);
    if (next >= tasks) return;
    if (!claim_.compare_exchange_weak(c, c + 1, std::memory_order_acquire,
                                      std::memory_order_acquire))
      continue;  // c reloaded: another participant took a task, or a new job began
    fn_(ctx_, static_cast<int>(next), who);
    if (done_.fetch_add(1, std::memory_order_acq_rel) + 1 == static_cast<int>(tasks))
      done_.notify_one();
    c = claim_.load(std::memory_order_acquire);
  }
}

void ThreadPool::run_impl(int tasks, Fn fn, void* ctx) noexcept {
  if (tasks <= 0) return;
  fn_ = fn;
  ctx_ = ctx;
  done_.store(0, std::memory_order_relaxed);
  ++gen_;
  // The release publishes fn_, ctx_ and done_ to any worker whose claim reads this word.
  claim_.store(static_cast<std::uint64_t>(gen_) << 32 | static_cast<std::uint64_t>(tasks) << 16,
               std::memory_order_release);
  if (!workers_.empty()) {
    wake_.fetch_add(1, std::memory_order_release);
    wake_.notify_all();
  }
  drain(0);
  for (int spin = 0;; ++spin) {
    const int d = done_.load(std::memory_order_acquire);
    if (d == tasks) break;
    if (spin < kSpins)
      cpu_relax();
    else
      done_.wait(d, std::memory_order_acquire);
  }
}

void ThreadPool::worker(int who) noexcept {
  std::uint32_t seen = 0;
  for (;;) {
    std::uint32_t now = wake_.load(std::memory_order_acquire);
    for (int spin = 0; now == seen && spin < kSpins; ++spin) {
      cpu_relax();
      now = wake_.load(std::memory_order_acquire);
    }
    if (now == seen) {
      wake_.wait(seen, std::memory_order_acquire);
      now = wake_.load(std::memory_order_acquire);
    }
    seen = now;
    if (stop_.load(std::memory_order_relaxed)) return;
    drain(who);
  }
}

}  // namespace irnuc::detail
