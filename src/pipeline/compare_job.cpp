// SPDX-License-Identifier: Apache-2.0
// Streaming multi-method comparison (see compare_job.hpp).
#include "irnuc/pipeline/compare_job.hpp"
#include "irnuc/memory_budget.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "irnuc/error.hpp"
#include "irnuc/number_text.hpp"
#include "irnuc/pipeline/evaluate.hpp"
#include "irnuc/pipeline/simulate_job.hpp"
#include "irnuc/pipeline/streaming.hpp"
#include "irnuc/simulate.hpp"
#include "irnuc/two_point.hpp"
#include "job_output.hpp"
#include "progress.hpp"

namespace irnuc {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Reads the truth in lockstep with whatever produces the test frames, and scores each frame.
class Scorer {
 public:
  Scorer(const CompareJob& job, int w, int h, const GhostSidecar* ghost)
      : job_(job), tf_(w, h), cf_(w, h), ghost_(ghost), seq_(w, h) {
    if (!job.truth.empty()) {
      truth_ = restrict_frames(open_sequence(job.truth, job.hints), job.frames, job.truth);
      const auto& ti = truth_->info();
      if (ti.width != w || ti.height != h)
        throw DataError("the truth is " + std::to_string(ti.width) + "x" +
                            std::to_string(ti.height) + ", the input " + std::to_string(w) + "x" +
                            std::to_string(h),
                        {job.truth, -1});
    }
  }
  // `raw`: the raw frame `test` was corrected from (null for the raw row itself).
  void score(std::int64_t i, ConstView<float> test, CompareRow& row,
             const ConstView<float>* raw = nullptr) {
    double pk = 1;
    if (truth_) {
      AnyConstView tv;
      if (!truth_->next(tv))
        throw DataError("the truth ends at frame " + std::to_string(i) + " while the input goes on",
                        {job_.truth, i});
      to_float(tv, tf_.view());
      if (job_.peak) {
        pk = *job_.peak;
      } else {
        pk = reference_peak(truth_->info().type, tf_, job_.truth, i);
      }
    }
    const ConstView<float> tview = tf_.view();
    row.frames.push_back(seq_.next(truth_ ? &tview : nullptr, test, pk, raw));
    if (ghost_ && truth_)
      row.ghost_region.push_back(region_abs_error(tview, test, ghost_->mask.view()));
  }
  void score_any(std::int64_t i, AnyConstView raw, CompareRow& row) {
    to_float(raw, cf_.view());
    score(i, cf_.view(), row);
  }
  void finish(std::int64_t n) {
    AnyConstView tv;
    if (truth_ && truth_->next(tv))
      throw DataError("the truth goes on after the input's last frame " + std::to_string(n - 1),
                      {job_.truth, n});
  }

 private:
  const CompareJob& job_;
  std::unique_ptr<SequenceReader> truth_;
  Frame<float> tf_, cf_;
  const GhostSidecar* ghost_;
  SequenceMetrics seq_;
};

std::string frames_path(const std::string& dir, const std::string& what, const std::string& row) {
  return (std::filesystem::path(dir) / (what + "_" + row + ".npy")).string();
}

// Captures the shown frames of one row and (for a method) the mean correction map.
class Capture {
 public:
  Capture(const CompareJob& job, const CompareResult& res)
      : dir_(job.frames_dir), w_(res.width), h_(res.height), first_(res.first), last_(res.last) {
    for (const auto& s : res.shown) want_.push_back(s.first);
  }
  bool active() const { return !dir_.empty(); }
  void begin(const std::string& row, bool with_map) {
    frames_ = create_sequence(frames_path(dir_, "frames", row), w_, h_, PixelType::f32);
    order_.clear();
    map_.assign(with_map ? static_cast<std::size_t>(w_) * h_ : 0, 0.0);
    if (with_map && !raw_f_.width()) raw_f_ = Frame<float>(w_, h_);
    row_ = row;
  }
  // Frames arrive in index order; shown frames are written in CompareResult::shown order,
  // so buffer them until all are in.
  void frame(std::int64_t i, ConstView<float> img, AnyConstView raw) {
    for (std::size_t k = 0; k < want_.size(); ++k)
      if (want_[k] == i) {
        order_.emplace_back(k, Frame<float>(w_, h_));
        copy_into(img, order_.back().second.view());
      }
    if (!map_.empty() && i >= first_ && i < last_) {
      to_float(raw, raw_f_.view());
      for (int y = 0; y < h_; ++y) {
        const float* c = img.row(y);
        const float* r = raw_f_.view().row(y);
        double* m = map_.data() + static_cast<std::size_t>(y) * w_;
        for (int x = 0; x < w_; ++x) m[x] += static_cast<double>(c[x]) - r[x];
      }
    }
  }
  void end() {
    std::sort(order_.begin(), order_.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& f : order_) frames_->write(f.second.view());
    frames_->commit();
    if (!map_.empty()) {
      Frame<float> m(w_, h_);
      const double n = static_cast<double>(last_ - first_);
      for (std::size_t k = 0; k < map_.size(); ++k) m.data()[k] = static_cast<float>(map_[k] / n);
      auto out = create_sequence(frames_path(dir_, "correction", row_), w_, h_, PixelType::f32);
      out->write(m.view());
      out->commit();
    }
  }

 private:
  static void copy_into(ConstView<float> src, FrameView<float> dst) {
    for (int y = 0; y < src.height; ++y) std::copy(src.row(y), src.row(y) + src.width, dst.row(y));
  }
  std::string dir_, row_;
  int w_, h_;
  std::int64_t first_, last_;
  std::vector<std::int64_t> want_;
  std::vector<std::pair<std::size_t, Frame<float>>> order_;
  std::vector<double> map_;
  Frame<float> raw_f_;
  std::unique_ptr<SequenceWriter> frames_;
};

void summarise(CompareRow& row, const CompareResult& res, const CompareJob& job,
               const GhostSidecar* ghost) {
  const std::size_t a = static_cast<std::size_t>(res.first - res.range0),
                    b = static_cast<std::size_t>(res.last - res.range0);
  row.summary = mean_metrics(row.frames, a, b);
  if (res.with_truth) {
    // Converged at the frame after the last one below the level (NaN counts as below).
    const MetricSpec& match = metric_of_role(MetricRole::truth_match);
    std::int64_t last_bad = -1;
    for (std::size_t i = 0; i < row.frames.size(); ++i)
      if (!(metric_value(row.frames[i], match) >= job.q_converged))
        last_bad = static_cast<std::int64_t>(i);
    const std::int64_t nf = static_cast<std::int64_t>(row.frames.size());
    row.converged = last_bad + 1 >= nf ? -1 : res.range0 + last_bad + 1;
  }
  row.ghost_excess = kNaN;
  if (ghost && !row.ghost_region.empty()) {
    GhostInfo gi{};
    // The ghost's frame numbers are the input's; ghost_region starts at the range.
    gi.stare_start = ghost->stare_start - res.range0;
    gi.leave = ghost->leave - res.range0;
    gi.resume = ghost->resume - res.range0;
    gi.mask = ghost->mask.view();
    try {
      row.ghost_excess = ghost_excess(row.ghost_region, gi, job.ghost_window);
    } catch (const InvalidArgument&) {
      row.ghost_excess = kNaN;  // the sequence does not reach past the object's departure
    }
  }
}

void add_frame(std::vector<double>& raw_sum, std::vector<double>& cor_sum, ConstView<float> raw,
               ConstView<float> corrected) {
  const int w = raw.width;
  for (int y = 0; y < raw.height; ++y) {
    const float* r = raw.row(y);
    const float* c = corrected.row(y);
    double* rs = raw_sum.data() + static_cast<std::size_t>(y) * w;
    double* cs = cor_sum.data() + static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      rs[x] += r[x];
      cs[x] += c[x];
    }
  }
}

// static_scene() of the temporal means the sums make.
StaticScene static_of(const std::vector<double>& raw_sum, const std::vector<double>& cor_sum,
                      const CompareResult& res) {
  Frame<float> rm(res.width, res.height), cm(res.width, res.height);
  const double n = static_cast<double>(res.range0 + res.frames - res.still_first);
  for (std::size_t k = 0; k < raw_sum.size(); ++k) {
    rm.data()[k] = static_cast<float>(raw_sum[k] / n);
    cm.data()[k] = static_cast<float>(cor_sum[k] / n);
  }
  return static_scene(rm.view(), cm.view());
}

}  // namespace

std::vector<std::pair<std::int64_t, std::string>> pick_shown_frames(
    const std::vector<FrameMetrics>& raw_frames, const std::vector<std::int64_t>& given,
    std::int64_t first) {
  const auto n = static_cast<std::int64_t>(raw_frames.size());
  std::vector<std::pair<std::int64_t, std::string>> out;
  auto add = [&](std::int64_t k, const char* why) {
    for (const auto& o : out)
      if (o.first == first + k) return;
    out.emplace_back(first + k, why);
  };
  for (std::int64_t g : given) {
    const std::int64_t k = g - first;
    if (k < 0 || k >= n)
      throw InvalidArgument("--show-frames " + std::to_string(g) + " is outside " +
                            std::to_string(first) + ".." + std::to_string(first + n - 1) +
                            " (frame numbers are 0-based, as in the input)");
    add(k, "chosen");
  }
  // The raw's frame-to-frame change: the detail role.
  const MetricSpec& detail = metric_of_role(MetricRole::detail);
  const auto change = [&](std::int64_t k) {
    return metric_value(raw_frames[static_cast<std::size_t>(k)], detail);
  };
  std::int64_t still = -1, moving = -1;
  for (std::int64_t k = std::max<std::int64_t>(1, n / 4); k < n; ++k) {
    const double s = change(k);
    if (!std::isfinite(s)) continue;
    if (still < 0 || s < change(still)) still = k;
    if (moving < 0 || s > change(moving)) moving = k;
  }
  if (still >= 0) add(still, "still");
  if (moving >= 0) add(moving, "moving");
  if (out.empty()) add(n - 1, "last");
  return out;
}

// What a method's run of compare allocates at most: the largest method, the pipeline's rings,
// the reader, and the scoring planes (sums of the raw and corrected frames in double, a float
// copy of the raw frame, the scene-leak and metric planes: 64 bytes a pixel).
static MemoryNeed compare_need(const CompareJob& job, const SequenceInfo& info, bool persist) {
  const int w = info.width, h = info.height;
  std::uint64_t most = 0;
  std::string largest;
  for (const auto& name : job.methods) {
    auto it = job.params.find(name);
    const std::uint64_t b =
        method(name).working_bytes(w, h, it == job.params.end() ? ParamMap{} : it->second);
    if (b > most) most = b, largest = name;
  }
  MemoryNeed need;
  need.add("method " + largest, most);
  need.add("pipeline rings", pipeline_ring_bytes(w, h, 4, persist));
  need.add("reader", reader_buffer_bytes(info));
  need.add("scoring", static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h) * 64);
  return need;
}

CompareResult run_compare_job(const CompareJob& job, bool progress) {
  if (job.input == "-")
    throw InvalidArgument("compare reads its input once per method: stdin ('-') cannot be used");
  if (job.methods.empty()) throw InvalidArgument("compare: --methods lists no method");
  for (const auto& name : job.methods) method(name);  // unknown names fail before any work
  std::optional<Calibration> cal;
  if (!job.calibration_path.empty()) cal = load_calibration(job.calibration_path);
  MethodContext ctx;
  ctx.calibration = cal ? &*cal : nullptr;

  CompareResult res;
  GhostSidecar ghost;
  if (!job.truth.empty()) ghost = read_ghost_sidecar(job.truth);
  res.with_truth = !job.truth.empty();
  res.with_ghost = ghost.present;
  const GhostSidecar* gp = ghost.present ? &ghost : nullptr;

  // The raw row first: it also fixes the shape and the frame count.
  {
    auto reader = restrict_frames(open_sequence(job.input, job.hints), job.frames, job.input);
    res.range0 = job.frames.first;
    res.width = reader->info().width;
    res.height = reader->info().height;
    if (gp && (ghost.mask.width() != res.width || ghost.mask.height() != res.height))
      throw DataError("the ghost mask's shape differs from the input's",
                      {job.truth + ".ghost.npy", -1});
    check_memory_budget(compare_need(job, reader->info(), reader->views_persist()),
                        job.hints.max_memory, job.input, res.width, res.height);
    Scorer sc(job, res.width, res.height, gp);
    CompareRow row;
    row.method = "raw";
    AnyConstView v;
    std::int64_t i = 0;
    for (; reader->next(v); ++i) sc.score_any(res.range0 + i, v, row);
    if (i == 0)
      throw DataError(job.frames.whole() ? "the input holds no frames"
                                         : "--frames " + job.frames.text() + " selects no frame",
                      {job.input, -1});
    sc.finish(res.range0 + i);
    res.frames = i;
    row.correct_seconds = 0;
    row.mpix_per_s = kNaN;
    res.rows.push_back(std::move(row));
  }
  const std::int64_t n = res.frames, r0 = res.range0;
  res.last = job.last ? std::min(*job.last, r0 + n) : r0 + n;
  res.first = job.first ? *job.first : r0 + n - std::max<std::int64_t>(1, n / 10);
  if (res.first < r0 || res.first >= res.last)
    throw InvalidArgument("--summary-frames " + std::to_string(res.first) + ":" +
                          std::to_string(job.last.value_or(r0 + n)) + " selects no frame of the " +
                          std::to_string(n) + " scored (frames " + std::to_string(r0) + ".." +
                          std::to_string(r0 + n - 1) + ")");
  summarise(res.rows.front(), res, job, gp);
  res.still_first = n > 1 ? r0 + std::max<std::int64_t>(1, n / 4) : r0;
  if (!job.frames_dir.empty())
    res.shown = pick_shown_frames(res.rows.front().frames, job.show_frames, r0);
  Capture cap(job, res);
  bool raw_captured = false;

  for (const auto& name : job.methods) {
    // Each method runs from frame 0 (learning before the range) unless start_at_range.
    const FrameRange read = job.start_at_range ? job.frames : FrameRange{0, job.frames.last};
    auto reader = restrict_frames(open_sequence(job.input, job.hints), read, job.input);
    auto pit = job.params.find(name);
    const ParamMap params = pit == job.params.end() ? ParamMap{} : pit->second;
    auto corrector = make_corrector(name, res.width, res.height, params, ctx);
    Scorer sc(job, res.width, res.height, gp);
    CompareRow row;
    row.method = name;
    row.frames.reserve(static_cast<std::size_t>(n));
    Progress prog("irnuc compare " + name, n);
    // The raw frames are captured along the first method's run (its callback sees them).
    std::optional<Capture> raw_cap;
    if (cap.active()) {
      cap.begin(name, /*with_map=*/true);
      if (!raw_captured) {
        raw_cap.emplace(job, res);
        raw_cap->begin("raw", false);
      }
    }
    Frame<float> raw_f(res.width, res.height);
    // Temporal sums of the raw and corrected summary frames, for static_scene().
    const std::size_t npix = static_cast<std::size_t>(res.width) * res.height;
    std::vector<double> raw_sum(npix, 0.0), cor_sum(npix, 0.0);
    const PipelineResult pr = run_pipeline(
        *reader, *corrector, nullptr,
        [&](std::int64_t i, AnyConstView raw, ConstView<float> corrected, const Corrector&) {
          to_float(raw, raw_f.view());
          const ConstView<float> raw_v = raw_f.view();
          sc.score(i, corrected, row, &raw_v);
          if (i >= res.still_first) add_frame(raw_sum, cor_sum, raw_f.view(), corrected);
          if (cap.active()) cap.frame(i, corrected, raw);
          if (raw_cap) raw_cap->frame(i, raw_f.view(), raw);
          if (progress) prog.update(i + 1 - r0);
        },
        job.input, 4, PipelineFrames{read.first, r0});
    prog.finish();
    if (cap.active()) cap.end();
    if (raw_cap) {
      raw_cap->end();
      raw_captured = true;
    }
    if (pr.emitted != n)
      throw DataError("the input changed length between runs", {job.input, r0 + pr.emitted});
    sc.finish(r0 + n);
    row.correct_seconds = pr.correct_seconds;
    row.mpix_per_s = static_cast<double>(pr.frames) * res.width * res.height /
                     std::max(pr.correct_seconds, 1e-12) / 1e6;
    row.effective_params = corrector->effective_params();
    row.still = static_of(raw_sum, cor_sum, res);
    summarise(row, res, job, gp);
    res.rows.push_back(std::move(row));
  }
  return res;
}

double compared_value(const MetricSpec& s, const FrameMetrics& m, const FrameMetrics& raw) {
  if (s.over) return ratio_to_raw(m.*s.field, raw.*find_metric(s.over)->field);
  if (s.better == MetricBetter::near_raw) return ratio_to_raw(m.*s.field, raw.*s.field);
  return m.*s.field;
}

std::vector<std::string> compare_csv_columns() {
  // The single-frame metrics, the ghost's region error (also per frame), the temporal ones.
  std::vector<std::string> c{"method", "frame"};
  for (const MetricSpec& s : metric_table())
    if (s.in_compare && !s.temporal) c.emplace_back(s.name);
  c.emplace_back("ghost_region_error");
  for (const MetricSpec& s : metric_table())
    if (s.in_compare && s.temporal) c.emplace_back(s.name);
  return c;
}

void write_compare_csv(const CompareResult& r, const std::string& path) {
  AtomicTextFile f(path);
  auto& o = f.out();
  const auto columns = compare_csv_columns();
  for (std::size_t k = 0; k < columns.size(); ++k) o << (k ? "," : "") << columns[k];
  o << '\n';
  const auto table = metric_table();
  for (const auto& row : r.rows)
    for (std::size_t i = 0; i < row.frames.size(); ++i) {
      const FrameMetrics& m = row.frames[i];
      const double g = i < row.ghost_region.size() ? row.ghost_region[i] : kNaN;
      o << row.method << ',' << r.range0 + static_cast<std::int64_t>(i);
      for (const MetricSpec& s : table)
        if (s.in_compare && !s.temporal) o << ',' << format_number(m.*s.field);
      o << ',' << format_number(g);
      for (const MetricSpec& s : table)
        if (s.in_compare && s.temporal) o << ',' << format_number(m.*s.field);
      o << '\n';
    }
  f.commit();
}

void write_compare_json(const CompareResult& r, const CompareJob& job, const std::string& path) {
  auto val = [](double v) -> nlohmann::json {
    if (!std::isfinite(v)) return nullptr;
    return v;
  };
  nlohmann::json j;
  j["input"] = job.input;
  j["truth"] = job.truth;
  j["width"] = r.width;
  j["height"] = r.height;
  j["frames"] = r.frames;
  j["frame_range"] = {r.range0, r.range0 + r.frames};
  j["start_at_range"] = job.start_at_range;
  j["summary_frames"] = {r.first, r.last};
  j["still_frames"] = {r.still_first, r.range0 + r.frames};
  j["q_converged"] = job.q_converged;
  j["ghost_window"] = job.ghost_window;
  j["shown_frames"] = nlohmann::json::array();
  for (const auto& [k, why] : r.shown) j["shown_frames"].push_back({{"frame", k}, {"label", why}});
  j["rows"] = nlohmann::json::array();
  for (const auto& row : r.rows) {
    nlohmann::json o;
    o["method"] = row.method;
    const FrameMetrics& m = row.summary;
    const FrameMetrics& raw = r.rows.front().summary;
    for (const MetricSpec& s : metric_table()) {
      if (!s.in_compare) continue;
      // Metrics over a raw measure are reported so; near-raw ones in DN and over the raw's.
      o[s.name] = val(s.over ? compared_value(s, m, raw) : m.*s.field);
      if (s.better == MetricBetter::near_raw)
        o[std::string(s.name) + "_ratio"] = val(compared_value(s, m, raw));
    }
    if (row.converged && *row.converged >= 0)
      o["frames_to_converge"] = *row.converged;
    else
      o["frames_to_converge"] = nullptr;
    o["ghost_excess"] = val(row.ghost_excess);
    o["correct_seconds"] = row.correct_seconds;
    o["mpix_per_s"] = val(row.mpix_per_s);
    o["static_kept"] = val(row.still.kept);
    o["map_scene"] = val(row.still.map_scene);
    o["scene_loss"] = val(row.still.scene_loss);
    for (const auto& [k, v] : row.effective_params) o["params"][k] = v;
    j["rows"].push_back(o);
  }
  AtomicTextFile f(path);
  f.out() << j.dump(2) << "\n";
  f.commit();
}

}  // namespace irnuc
