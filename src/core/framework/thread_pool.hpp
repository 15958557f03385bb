// SPDX-License-Identifier: Apache-2.0
// Internal: a persistent pool of worker threads that runs one indexed job at a time.
#pragma once

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace irnuc::detail {

/// `threads` participants: the calling thread plus threads−1 workers created once in the
/// constructor. run() gives each participant a contiguous share of the task indices, the same
/// share in every job, so that a band of rows a pass wrote is read by the next pass on the core
/// whose caches hold it; a participant done with its share takes tasks from the end of the
/// others', so one delayed by other load on the machine takes fewer, and run() returns as soon
/// as every task is done: it never waits for a worker that has not woken up yet (that worker then
/// finds the job exhausted). Idle workers spin briefly, then sleep on a futex
/// (std::atomic::wait): an idle pool costs no CPU.
class ThreadPool {
 public:
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  /// Participants, including the caller.
  int size() const noexcept { return static_cast<int>(workers_.size()) + 1; }

  /// Calls f(task, participant) for every task in [0, tasks) and returns when all are done.
  /// participant is 0 for the caller and 1..size()−1 for the workers: an index for per-thread
  /// scratch. f must not throw. tasks < 65536. Not reentrant: one run() at a time.
  template <class F>
  void run(int tasks, F& f) noexcept {
    run_impl(
        tasks, [](void* ctx, int task, int who) noexcept { (*static_cast<F*>(ctx))(task, who); },
        &f);
  }

 private:
  using Fn = void (*)(void* ctx, int task, int who) noexcept;
  void run_impl(int tasks, Fn fn, void* ctx) noexcept;
  void drain(int who) noexcept;
  void worker(int who) noexcept;
  void stop_and_join() noexcept;

  std::vector<std::thread> workers_;
  Fn fn_ = nullptr;
  void* ctx_ = nullptr;
  std::uint32_t gen_ = 0;  // job number, written by the caller only
  // One share per participant, each on its own cache line: job number (bits 32..63), end
  // (16..31) and next task (0..15) in one word. The owner claims `next`, the others `end − 1`,
  // with a compare-exchange that also proves the job is still the current one, so fn_/ctx_ stay
  // valid until the task is counted in done_.
  struct alignas(64) Share {
    std::atomic<std::uint64_t> word{0};
  };
  bool claim(int share, bool owner, int& task) noexcept;
  std::vector<Share> shares_;
  int tasks_ = 0;                       // tasks of the current job, written by the caller only
  std::atomic<int> done_{0};            // tasks of the current job finished
  std::atomic<std::uint32_t> wake_{0};  // bumped once per job; sleeping workers wait on it
  std::atomic<bool> stop_{false};
};

}  // namespace irnuc::detail
