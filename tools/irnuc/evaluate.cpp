// Sequence evaluation against a truth (see evaluate.hpp).
#include "evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cli_common.hpp"
#include "irnuc/error.hpp"

namespace irnuc::cli {

double default_peak(PixelType t, double max_value) {
  if (t == PixelType::u8) return 255;
  if (t == PixelType::u16) return 65535;
  for (int b : {8, 10, 12, 14, 16})
    if (max_value <= std::ldexp(1.0, b) - 1) return std::ldexp(1.0, b) - 1;
  return std::max(max_value, 1.0);
}

FrameMetrics mean_metrics(const std::vector<FrameMetrics>& rows, std::size_t i0, std::size_t i1) {
  FrameMetrics m{0, 0, 0, 0, 0, 0, 0, 0};
  const double n = static_cast<double>(i1 - i0);
  for (std::size_t i = i0; i < i1; ++i) {
    const FrameMetrics& r = rows[i];
    m.rmse += r.rmse / n;
    m.rmse_paper += r.rmse_paper / n;
    m.q += r.q / n;
    m.uqi += r.uqi / n;
    m.psnr += r.psnr / n;
    m.roughness += r.roughness / n;
    m.colnoise += r.colnoise / n;
    m.rownoise += r.rownoise / n;
  }
  return m;
}

FrameMetrics MetricsTable::last_tenth() const {
  const std::size_t n = rows.size();
  const std::size_t k = std::max<std::size_t>(1, n / 10);
  return mean(n - k, n);
}

void MetricsTable::write_csv(const std::string& path) const {
  AtomicTextFile f(path);
  auto& o = f.out();
  o << "frame,rmse,rmse_paper,q,uqi,psnr,roughness,colnoise,rownoise\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const FrameMetrics& r = rows[i];
    o << i << ',' << num(r.rmse) << ',' << num(r.rmse_paper) << ',' << num(r.q) << ',' << num(r.uqi)
      << ',' << num(r.psnr) << ',' << num(r.roughness) << ',' << num(r.colnoise) << ','
      << num(r.rownoise) << '\n';
  }
  f.commit();
}

MetricsTable evaluate_sequences(const std::string& truth_path, const std::string& test_path,
                                const RawHints& hints, std::optional<double> peak) {
  check_single_stdin({{"--truth", truth_path}, {"--test", test_path}});
  auto test = open_sequence(test_path, hints);
  std::unique_ptr<SequenceReader> truth;
  if (!truth_path.empty()) {
    truth = open_sequence(truth_path, hints);
    const auto &a = truth->info(), &b = test->info();
    if (a.width != b.width || a.height != b.height)
      throw DataError("test is " + std::to_string(b.width) + "x" + std::to_string(b.height) +
                          " but the truth " + truth_path + " is " + std::to_string(a.width) + "x" +
                          std::to_string(a.height),
                      {test_path, -1});
  }
  const int w = test->info().width, h = test->info().height;
  Frame<float> tf(w, h), cf(w, h);
  MetricsTable table;
  AnyConstView tv, cv;
  Progress prog("irnuc evaluate", test->info().frames);
  for (std::int64_t i = 0;; ++i) {
    const bool have_c = test->next(cv);
    const bool have_t = truth ? truth->next(tv) : have_c;
    if (have_c != have_t)
      throw DataError("the sequences differ in length: this one ends at frame " +
                          std::to_string(i) + " while the other goes on",
                      {have_c ? truth_path : test_path, i});
    if (!have_c) break;
    to_float(cv, cf.view());
    double pk = 0;
    if (truth) to_float(tv, tf.view());
    if (peak) {
      pk = *peak;
    } else {
      const Frame<float>& ref = truth ? tf : cf;
      const float mx = *std::max_element(ref.data(), ref.data() + ref.pixels());
      pk = default_peak(truth ? truth->info().type : test->info().type, mx);
    }
    const ConstView<float> tview = tf.view();
    table.rows.push_back(frame_metrics(truth ? &tview : nullptr, cf.view(), pk));
    prog.update(i + 1);
  }
  prog.finish();
  if (table.rows.empty()) throw DataError("the input holds no frames", {test_path, -1});
  return table;
}

}  // namespace irnuc::cli
