// SPDX-License-Identifier: Apache-2.0
// A persistent worker pool: one job at a time, each participant a share of its tasks to claim.
#include "framework/thread_pool.hpp"

#include <algorithm>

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

ThreadPool::ThreadPool(int threads) : shares_(static_cast<std::size_t>(std::max(1, threads))) {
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

bool ThreadPool::claim(int share, bool owner, int& task) noexcept {
  std::atomic<std::uint64_t>& w = shares_[static_cast<std::size_t>(share)].word;
  std::uint64_t c = w.load(std::memory_order_acquire);
  for (;;) {
    const auto end = static_cast<std::uint32_t>((c >> 16) & 0xffff);
    const auto next = static_cast<std::uint32_t>(c & 0xffff);
    if (next >= end) return false;
    const std::uint64_t taken = owner ? c + 1 : c - (std::uint64_t{1} << 16);
    if (w.compare_exchange_weak(c, taken, std::memory_order_acquire, std::memory_order_acquire)) {
      task = static_cast<int>(owner ? next : end - 1);
      return true;
    }
    // c reloaded: another participant took a task, or a new job began
  }
}

void ThreadPool::drain(int who) noexcept {
  const int n = static_cast<int>(shares_.size());
  for (int k = 0; k < n; ++k) {
    const int share = (who + k) % n;
    int task = 0;
    while (claim(share, k == 0, task)) {
      // Read before this task counts: once all have, the caller may begin the next job.
      const int total = tasks_;
      fn_(ctx_, task, who);
      if (done_.fetch_add(1, std::memory_order_acq_rel) + 1 == total) done_.notify_one();
    }
  }
}

void ThreadPool::run_impl(int tasks, Fn fn, void* ctx) noexcept {
  if (tasks <= 0) return;
  fn_ = fn;
  ctx_ = ctx;
  tasks_ = tasks;
  done_.store(0, std::memory_order_relaxed);
  ++gen_;
  // The release publishes fn_, ctx_, tasks_ and done_ to any participant whose claim reads a
  // share of this job.
  const auto n = static_cast<std::uint64_t>(shares_.size());
  const auto t = static_cast<std::uint64_t>(tasks);
  for (std::uint64_t i = 0; i < n; ++i)
    shares_[i].word.store(
        static_cast<std::uint64_t>(gen_) << 32 | (t * (i + 1) / n) << 16 | t * i / n,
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
