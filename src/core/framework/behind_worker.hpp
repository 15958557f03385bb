// SPDX-License-Identifier: Apache-2.0
// Internal: one background thread that runs one task at a time behind its caller.
#pragma once

#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

namespace irnuc::detail {

/// A thread created once that runs the task launch() gives it while the caller goes on, for a
/// method that learns from a frame after it has written that frame's output. One task at a
/// time: launch() requires the last one settled. No allocation after construction.
class BehindWorker {
 public:
  using Fn = void (*)(void* ctx);
  BehindWorker();
  /// Settles the running task (what it threw is dropped) and joins the thread.
  ~BehindWorker();
  BehindWorker(const BehindWorker&) = delete;
  BehindWorker& operator=(const BehindWorker&) = delete;

  /// Runs fn(ctx) on the worker and returns at once. The previous task must be settled.
  void launch(Fn fn, void* ctx);
  /// Returns when no task runs; rethrows (once) what the last task threw. O(1) when idle.
  void settle();

 private:
  void loop() noexcept;
  std::mutex mu_;
  std::condition_variable cv_;
  Fn fn_ = nullptr;
  void* ctx_ = nullptr;
  bool busy_ = false, stop_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: started once the members above exist
};

}  // namespace irnuc::detail
