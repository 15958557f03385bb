// SPDX-License-Identifier: Apache-2.0
// Sequence evaluation against a truth (see evaluate.hpp).
#include "irnuc/pipeline/evaluate.hpp"
#include "irnuc/memory_budget.hpp"
#include "irnuc/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "irnuc/error.hpp"
#include "job_output.hpp"

namespace irnuc {

double default_peak(PixelType t, double max_value) {
  if (t == PixelType::u8) return 255;
  if (t == PixelType::u16) return 65535;
  for (int b : {8, 10, 12, 14, 16})
    if (max_value <= std::ldexp(1.0, b) - 1) return std::ldexp(1.0, b) - 1;
  return std::max(max_value, 1.0);
}

double reference_peak(PixelType t, const Frame<float>& ref, const std::string& path,
                      std::int64_t frame) {
  bool any = false;
  float mx = 0;
  for (const float v : std::span<const float>(ref.data(), ref.pixels()))
    if (std::isfinite(v)) {
      mx = any ? std::max(mx, v) : v;
      any = true;
    }
  if (!any)
    throw DataError(
        "the frame holds no finite value (all NaN or infinite): nothing to score "
        "against",
        {path, frame});
  return default_peak(t, mx);
}

FrameMetrics mean_metrics(const std::vector<FrameMetrics>& rows, std::size_t i0, std::size_t i1) {
  FrameMetrics m{};
  const double n = static_cast<double>(i1 - i0);
  for (const MetricSpec& s : metric_table()) {
    double& v = m.*s.field;
    v = 0;
    for (std::size_t i = i0; i < i1; ++i) v += rows[i].*s.field / n;
  }
  return m;
}

FrameMetrics MetricsTable::last_tenth() const {
  const std::size_t n = rows.size();
  const std::size_t k = std::max<std::size_t>(1, n / 10);
  return mean(n - k, n);
}

std::vector<std::string> evaluate_columns(bool with_raw) {
  std::vector<std::string> c{"frame"};
  for (const MetricSpec& s : metric_table())
    if (s.needs != MetricNeeds::raw) c.emplace_back(s.name);
  if (!with_raw) return c;
  for (const MetricSpec& s : metric_table())
    if (s.needs == MetricNeeds::none) c.push_back(std::string("raw_") + s.name);
  for (const MetricSpec& s : metric_table())
    if (s.better == MetricBetter::near_raw) c.push_back(std::string(s.name) + "_ratio");
  for (const MetricSpec& s : metric_table())
    if (s.needs == MetricNeeds::raw) c.emplace_back(s.name);
  return c;
}

void MetricsTable::write_csv(const std::string& path, const MetricsTable* raw) const {
  AtomicTextFile f(path);
  auto& o = f.out();
  const auto columns = evaluate_columns(raw != nullptr);
  for (std::size_t k = 0; k < columns.size(); ++k) o << (k ? "," : "") << columns[k];
  o << '\n';
  const auto table = metric_table();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const FrameMetrics& r = rows[i];
    o << first_frame + static_cast<std::int64_t>(i);
    for (const MetricSpec& s : table)
      if (s.needs != MetricNeeds::raw) o << ',' << format_number(r.*s.field);
    if (raw) {
      const FrameMetrics& b = raw->rows[i];
      for (const MetricSpec& s : table)
        if (s.needs == MetricNeeds::none) o << ',' << format_number(b.*s.field);
      for (const MetricSpec& s : table)
        if (s.better == MetricBetter::near_raw)
          o << ',' << format_number(ratio_to_raw(r.*s.field, b.*s.field));
      for (const MetricSpec& s : table)
        if (s.needs == MetricNeeds::raw) o << ',' << format_number(r.*s.field);
    }
    o << '\n';
  }
  f.commit();
}

MetricsTable evaluate_sequences(const std::string& truth_path, const std::string& test_path,
                                const RawHints& hints, std::optional<double> peak,
                                FrameRange frames, const std::string& raw_path,
                                MetricsTable* raw_table) {
  check_single_stdin({{"--truth", truth_path}, {"--test", test_path}, {"--raw", raw_path}});
  // The frame before the range is read too (and not scored): the first frame's temporal metrics
  // need its predecessor, so a range scores as the same frames of a whole run do.
  const FrameRange read = frames.first > 0 ? FrameRange{frames.first - 1, frames.last} : frames;
  auto test = restrict_frames(open_sequence(test_path, hints), read, test_path);
  std::unique_ptr<SequenceReader> raw;
  if (!raw_path.empty()) {
    if (!raw_table) throw InvalidArgument("evaluate_sequences: a raw path needs a raw table");
    raw = restrict_frames(open_sequence(raw_path, hints), read, raw_path);
    const auto &a = raw->info(), &b = test->info();
    if (a.width != b.width || a.height != b.height)
      throw DataError("test is " + std::to_string(b.width) + "x" + std::to_string(b.height) +
                          " but the raw " + raw_path + " is " + std::to_string(a.width) + "x" +
                          std::to_string(a.height),
                      {test_path, -1});
    raw_table->rows.clear();
    raw_table->first_frame = frames.first;
  }
  std::unique_ptr<SequenceReader> truth;
  if (!truth_path.empty()) {
    truth = restrict_frames(open_sequence(truth_path, hints), read, truth_path);
    const auto &a = truth->info(), &b = test->info();
    if (a.width != b.width || a.height != b.height)
      throw DataError("test is " + std::to_string(b.width) + "x" + std::to_string(b.height) +
                          " but the truth " + truth_path + " is " + std::to_string(a.width) + "x" +
                          std::to_string(a.height),
                      {test_path, -1});
  }
  const int w = test->info().width, h = test->info().height;
  {
    // Three float frames, the sequence metrics of the test and the raw and the scene leak's
    // planes (64 bytes a pixel together), and each reader's buffers.
    MemoryNeed need;
    need.add("metrics", static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h) * 64);
    for (const auto* r : {test.get(), raw.get(), truth.get()})
      if (r) need.add("reader", reader_buffer_bytes(r->info()));
    check_memory_budget(need, hints.max_memory, test_path, w, h);
  }
  Frame<float> tf(w, h), cf(w, h), rf(w, h);
  MetricsTable table;
  SequenceMetrics seq(w, h), raw_seq(w, h);
  table.first_frame = frames.first;
  AnyConstView tv, cv, rv;
  Progress prog("irnuc evaluate", test->info().frames);
  for (std::int64_t i = read.first;; ++i) {
    const bool have_c = test->next(cv);
    const bool have_t = truth ? truth->next(tv) : have_c;
    if (have_c != have_t)
      throw DataError("the sequences differ in length: this one ends at frame " +
                          std::to_string(i) + " while the other goes on",
                      {have_c ? truth_path : test_path, i});
    if (raw && raw->next(rv) != have_c)
      throw DataError("the raw sequence " + std::string(have_c ? "ends" : "goes on") +
                          " at frame " + std::to_string(i) + " while the test " +
                          (have_c ? "goes on" : "ends"),
                      {raw_path, i});
    if (!have_c) break;
    to_float(cv, cf.view());
    double pk = 0;
    if (truth) to_float(tv, tf.view());
    if (peak) {
      pk = *peak;
    } else {
      pk = truth ? reference_peak(truth->info().type, tf, truth_path, i)
                 : reference_peak(test->info().type, cf, test_path, i);
    }
    const ConstView<float> tview = tf.view();
    const bool scored = i >= frames.first;
    if (raw) to_float(rv, rf.view());
    const ConstView<float> rview = rf.view();
    const FrameMetrics m =
        seq.next(truth ? &tview : nullptr, cf.view(), pk, raw ? &rview : nullptr);
    if (scored) table.rows.push_back(m);
    if (raw) {
      const FrameMetrics rm = raw_seq.next(truth ? &tview : nullptr, rview, pk);
      if (scored) raw_table->rows.push_back(rm);
    }
    prog.update(i + 1 - read.first);
  }
  prog.finish();
  if (table.rows.empty())
    throw DataError(frames.whole() ? "the input holds no frames"
                                   : "--frames " + frames.text() + " selects no frame",
                    {test_path, -1});
  return table;
}

}  // namespace irnuc
