// SPDX-License-Identifier: Apache-2.0
// One background thread running one task at a time behind its caller (behind_worker.hpp).
#include "framework/behind_worker.hpp"

namespace irnuc::detail {

BehindWorker::BehindWorker() : thread_([this] { loop(); }) {}

BehindWorker::~BehindWorker() {
  {
    std::unique_lock<std::mutex> lk(mu_);
    cv_.wait(lk, [this] { return !busy_; });
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void BehindWorker::launch(Fn fn, void* ctx) {
  {
    std::lock_guard<std::mutex> lk(mu_);
    fn_ = fn;
    ctx_ = ctx;
    busy_ = true;
  }
  cv_.notify_all();
}

void BehindWorker::settle() {
  std::exception_ptr e;
  {
    std::unique_lock<std::mutex> lk(mu_);
    cv_.wait(lk, [this] { return !busy_; });
    std::swap(e, error_);
  }
  if (e) std::rethrow_exception(e);
}

void BehindWorker::loop() noexcept {
  std::unique_lock<std::mutex> lk(mu_);
  for (;;) {
    cv_.wait(lk, [this] { return busy_ || stop_; });
    if (stop_ && !busy_) return;
    const Fn fn = fn_;
    void* ctx = ctx_;
    lk.unlock();
    std::exception_ptr e;
    try {
      fn(ctx);
    } catch (...) {
      e = std::current_exception();
    }
    lk.lock();
    error_ = e;
    busy_ = false;
    cv_.notify_all();
  }
}

}  // namespace irnuc::detail
