// SPDX-License-Identifier: Apache-2.0
// Reader → corrector → writer pipeline with bounded rings (see pipeline.hpp).
#include "irnuc/pipeline/streaming.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "irnuc/error.hpp"

namespace irnuc {
namespace {

// A bounded queue of slot indices; close() wakes every waiter so a failed stage ends the others.
class SlotQueue {
 public:
  void push(int v) {
    {
      std::lock_guard<std::mutex> l(m_);
      q_.push_back(v);
    }
    cv_.notify_one();
  }
  // Returns -1 once closed.
  int pop() {
    std::unique_lock<std::mutex> l(m_);
    cv_.wait(l, [&] { return closed_ || !q_.empty(); });
    if (q_.empty()) return -1;
    int v = q_.front();
    q_.pop_front();
    return v;
  }
  void close() {
    {
      std::lock_guard<std::mutex> l(m_);
      closed_ = true;
    }
    cv_.notify_all();
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<int> q_;
  bool closed_ = false;
};

// Reads one byte of every cache line of a mapped frame, so that its page faults and cache
// misses fall on the reader thread, ahead of the corrector, which then finds it in memory and in
// the shared cache.
void touch(const AnyConstView& v, std::size_t psize) noexcept {
  const auto* base = static_cast<const unsigned char*>(v.data);
  const std::size_t row = static_cast<std::size_t>(v.width) * psize;
  unsigned char acc = 0;
  for (int y = 0; y < v.height; ++y) {
    const unsigned char* r = base + static_cast<std::size_t>(y) * v.stride * psize;
    for (std::size_t i = 0; i < row; i += 64) acc ^= r[i];
    if (row > 0) acc ^= r[row - 1];
  }
  static std::atomic<unsigned char> sink{0};
  sink.store(acc, std::memory_order_relaxed);
}

struct InSlot {
  Frame<float> storage;  // 4 bytes per pixel holds any input type
  AnyConstView view;
  std::vector<unsigned char> header;  // the input frame's raw header bytes (usually none)
  std::int64_t index = 0;
  bool end = false;
};

struct OutSlot {
  Frame<float> frame;
  std::vector<unsigned char> header;
  std::int64_t index = 0;
  bool end = false;
};

}  // namespace

std::uint64_t pipeline_ring_bytes(int width, int height, int depth, bool views_persist) {
  const std::uint64_t frame = static_cast<std::uint64_t>(width) * height * sizeof(float);
  return static_cast<std::uint64_t>(depth) * frame * (views_persist ? 1 : 2);
}

PipelineResult run_pipeline(SequenceReader& reader, Corrector& corrector, SequenceWriter* writer,
                            const FrameCallback& on_frame, const std::string& input_path, int depth,
                            PipelineFrames frames) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const SequenceInfo& info = reader.info();
  const int w = info.width, h = info.height;
  const std::size_t psize = pixel_size(info.type);
  const bool zero_copy = reader.views_persist();
  std::vector<InSlot> in(static_cast<std::size_t>(depth));
  std::vector<OutSlot> out(static_cast<std::size_t>(depth));
  if (!zero_copy)
    for (auto& s : in) s.storage = Frame<float>(w, h);
  for (auto& s : out) s.frame = Frame<float>(w, h);
  SlotQueue in_free, in_full, out_free, out_full;
  for (int i = 0; i < depth; ++i) {
    in_free.push(i);
    out_free.push(i);
  }
  std::mutex err_m;
  std::exception_ptr err;
  auto fail = [&](std::exception_ptr e) {
    {
      std::lock_guard<std::mutex> l(err_m);
      if (!err) err = e;
    }
    in_free.close();
    in_full.close();
    out_free.close();
    out_full.close();
  };

  std::thread read_thread([&] {
    try {
      for (std::int64_t i = frames.first_index;; ++i) {
        const int s = in_free.pop();
        if (s < 0) return;
        AnyConstView v;
        const bool ok = reader.next(v);
        InSlot& slot = in[static_cast<std::size_t>(s)];
        slot.index = i;
        slot.end = !ok;
        if (ok) {
          const auto hdr = reader.frame_header();  // copied: capacity reused from frame to frame
          slot.header.assign(hdr.begin(), hdr.end());
          if (v.width != w || v.height != h || v.type != info.type)
            throw DataError("frame shape or type differs from the first frame's", {input_path, i});
          if (zero_copy) {
            touch(v, psize);
            slot.view = v;  // a mapped file: the view outlives the next read
            in_full.push(s);
            continue;
          }
          // One copy into the ring lets the reader run ahead of the corrector.
          auto* dst = reinterpret_cast<unsigned char*>(slot.storage.data());
          const auto* src = static_cast<const unsigned char*>(v.data);
          const std::size_t row = static_cast<std::size_t>(w) * psize;
          for (int y = 0; y < h; ++y)
            std::memcpy(dst + y * row, src + static_cast<std::size_t>(y) * v.stride * psize, row);
          slot.view = AnyConstView(info.type, dst, w, h, w);
        }
        in_full.push(s);
        if (!ok) return;
      }
    } catch (...) {
      fail(std::current_exception());
    }
  });

  std::thread write_thread([&] {
    try {
      for (;;) {
        const int s = out_full.pop();
        if (s < 0) return;
        OutSlot& slot = out[static_cast<std::size_t>(s)];
        if (slot.end) return;
        if (writer) {
          writer->set_frame_header(slot.header);
          writer->write(ConstView<float>(slot.frame.view()));
        }
        out_free.push(s);
      }
    } catch (...) {
      fail(std::current_exception());
    }
  });

  PipelineResult res;
  try {
    for (;;) {
      const int si = in_full.pop();
      if (si < 0) break;
      InSlot& is = in[static_cast<std::size_t>(si)];
      const int so = out_free.pop();
      if (so < 0) break;
      OutSlot& os = out[static_cast<std::size_t>(so)];
      os.end = is.end;
      os.index = is.index;
      if (is.end) {
        out_full.push(so);
        break;
      }
      const auto c0 = clock::now();
      try {
        corrector.process(is.view, os.frame.view());
      } catch (const InvalidArgument& e) {
        throw DataError(e.message(), {input_path, is.index});
      }
      res.correct_seconds += std::chrono::duration<double>(clock::now() - c0).count();
      ++res.frames;
      if (is.index < frames.emit_from) {  // before the range: the filter learns, nothing out
        in_free.push(si);
        out_free.push(so);
        continue;
      }
      if (on_frame) on_frame(is.index, is.view, os.frame.view(), corrector);
      ++res.emitted;
      os.header.assign(is.header.begin(), is.header.end());
      in_free.push(si);
      out_full.push(so);
    }
  } catch (...) {
    fail(std::current_exception());
  }
  read_thread.join();
  write_thread.join();
  if (err) std::rethrow_exception(err);
  res.seconds = std::chrono::duration<double>(clock::now() - t0).count();
  return res;
}

}  // namespace irnuc
