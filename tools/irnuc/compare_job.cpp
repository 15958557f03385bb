// SPDX-License-Identifier: Apache-2.0
// Streaming multi-method comparison (see compare_job.hpp).
#include "compare_job.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "evaluate.hpp"
#include "irnuc/error.hpp"
#include "irnuc/simulate.hpp"
#include "irnuc/two_point.hpp"
#include "pipeline.hpp"
#include "simulate_job.hpp"

namespace irnuc::cli {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Reads the truth in lockstep with whatever produces the test frames, and scores each frame.
class Scorer {
 public:
  Scorer(const CompareJob& job, int w, int h, const GhostSidecar* ghost)
      : job_(job), tf_(w, h), cf_(w, h), ghost_(ghost) {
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
  void score(std::int64_t i, ConstView<float> test, CompareRow& row) {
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
        const float mx = *std::max_element(tf_.data(), tf_.data() + tf_.pixels());
        pk = default_peak(truth_->info().type, mx);
      }
    }
    const ConstView<float> tview = tf_.view();
    row.frames.push_back(frame_metrics(truth_ ? &tview : nullptr, test, pk));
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
};

void summarise(CompareRow& row, const CompareResult& res, const CompareJob& job,
               const GhostSidecar* ghost) {
  const std::size_t a = static_cast<std::size_t>(res.first - res.range0),
                    b = static_cast<std::size_t>(res.last - res.range0);
  row.summary = mean_metrics(row.frames, a, b);
  if (res.with_truth) {
    // Converged at the frame after the last one below the level (NaN counts as below).
    std::int64_t last_bad = -1;
    for (std::size_t i = 0; i < row.frames.size(); ++i)
      if (!(row.frames[i].q >= job.q_converged)) last_bad = static_cast<std::int64_t>(i);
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

}  // namespace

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
    const PipelineResult pr = run_pipeline(
        *reader, *corrector, nullptr,
        [&](std::int64_t i, AnyConstView, ConstView<float> corrected, const Corrector&) {
          sc.score(i, corrected, row);
          if (progress) prog.update(i + 1 - r0);
        },
        job.input, 4, PipelineFrames{read.first, r0});
    prog.finish();
    if (pr.emitted != n)
      throw DataError("the input changed length between runs", {job.input, r0 + pr.emitted});
    sc.finish(r0 + n);
    row.correct_seconds = pr.correct_seconds;
    row.mpix_per_s = static_cast<double>(pr.frames) * res.width * res.height /
                     std::max(pr.correct_seconds, 1e-12) / 1e6;
    row.effective_params = corrector->effective_params();
    summarise(row, res, job, gp);
    res.rows.push_back(std::move(row));
  }
  return res;
}

void write_compare_csv(const CompareResult& r, const std::string& path) {
  AtomicTextFile f(path);
  auto& o = f.out();
  o << "method,frame,rmse,q,uqi,psnr,roughness,colnoise,rownoise,ghost_region_error\n";
  for (const auto& row : r.rows)
    for (std::size_t i = 0; i < row.frames.size(); ++i) {
      const FrameMetrics& m = row.frames[i];
      const double g = i < row.ghost_region.size() ? row.ghost_region[i] : kNaN;
      o << row.method << ',' << r.range0 + static_cast<std::int64_t>(i) << ',' << num(m.rmse) << ','
        << num(m.q) << ',' << num(m.uqi) << ',' << num(m.psnr) << ',' << num(m.roughness) << ','
        << num(m.colnoise) << ',' << num(m.rownoise) << ',' << num(g) << '\n';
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
  j["q_converged"] = job.q_converged;
  j["ghost_window"] = job.ghost_window;
  j["rows"] = nlohmann::json::array();
  for (const auto& row : r.rows) {
    nlohmann::json o;
    o["method"] = row.method;
    const FrameMetrics& m = row.summary;
    o["rmse"] = val(m.rmse);
    o["q"] = val(m.q);
    o["uqi"] = val(m.uqi);
    o["psnr"] = val(m.psnr);
    o["roughness"] = val(m.roughness);
    o["colnoise"] = val(m.colnoise);
    o["rownoise"] = val(m.rownoise);
    if (row.converged && *row.converged >= 0)
      o["frames_to_converge"] = *row.converged;
    else
      o["frames_to_converge"] = nullptr;
    o["ghost_excess"] = val(row.ghost_excess);
    o["correct_seconds"] = row.correct_seconds;
    o["mpix_per_s"] = val(row.mpix_per_s);
    for (const auto& [k, v] : row.effective_params) o["params"][k] = v;
    j["rows"].push_back(o);
  }
  AtomicTextFile f(path);
  f.out() << j.dump(2) << "\n";
  f.commit();
}

}  // namespace irnuc::cli
