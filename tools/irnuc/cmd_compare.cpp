// SPDX-License-Identifier: Apache-2.0
// `irnuc compare`: several NUC methods on one sequence, one summary table, per-frame CSV.
#include <fmt/core.h>
#include <algorithm>
#include <filesystem>
#include <memory>
#include <sstream>

#include "cli_options.hpp"
#include "commands.hpp"
#include "irnuc/error.hpp"
#include "irnuc/output_guard.hpp"
#include "irnuc/pipeline.hpp"
#include "job_output.hpp"
#include "report_runner.hpp"

namespace irnuc::cli {
namespace {

struct CompareArgs {
  std::string in, truth, methods, csv, report, frames, calibration, show_frames;
  std::optional<double> peak;
  RawOptions raw;
  FramesOption range;
  MethodOptions params;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) v.push_back(item);
  return v;
}

// "a, b, c".
std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// "a, b" of the metrics with a compare column (only those that need a truth), by their
// MetricSpec::term.
std::string compare_terms(bool truth_only) {
  std::vector<std::string> t;
  for (const MetricSpec& s : metric_table())
    if (*s.compare && (!truth_only || s.needs == MetricNeeds::truth)) t.push_back(s.term);
  return join(t);
}

// "a and b" of the compare columns a winner must keep the scene for (truth-free, lower is
// better: they also fall when a method burns the scene in), as compare_verdict() judges them.
std::string pattern_columns() {
  std::vector<std::string> c;
  for (const MetricSpec& s : metric_table())
    if (*s.compare && s.needs == MetricNeeds::none && s.better == MetricBetter::lower)
      c.push_back(s.compare);
  std::string out;
  for (std::size_t i = 0; i < c.size(); ++i)
    out += (i == 0 ? "" : i + 1 == c.size() ? " and " : ", ") + c[i];
  return out;
}

// A number with `decimals` places, "-" when it is not finite (no truth, never converged).
std::string cell(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  return fmt::format("{:.{}f}", v, decimals);
}

void run(const CompareArgs& a) {
  protect_inputs({a.in, a.truth, a.calibration});
  check_single_stdin({{"IN", a.in}, {"--truth", a.truth}});
  CompareJob job;
  job.input = a.in;
  job.truth = a.truth;
  const auto items =
      split(a.methods.empty() ? default_method_list(!a.calibration.empty()) : a.methods);
  std::vector<ScopedMethod> scoped;
  std::vector<std::string> names;
  for (const auto& item : items) {
    scoped.push_back(parse_scoped_method(item));
    if (std::find(names.begin(), names.end(), scoped.back().name) != names.end())
      throw InvalidArgument("--methods lists " + scoped.back().name + " twice");
    names.push_back(scoped.back().name);
  }
  for (auto& s : scoped) {
    for (const auto& [k, v] : a.params.params_among(s.name, names)) {
      if (s.params.count(k)) throw InvalidArgument(k + " is given twice for " + s.name);
      s.params[k] = v;
    }
    method(s.name).resolve(s.params);
    job.methods.push_back(s.name);
    job.params[s.name] = s.params;
  }
  job.hints = a.raw.hints();
  job.calibration_path = a.calibration;
  job.peak = a.peak;
  job.frames = a.range.range();
  job.start_at_range = a.range.start_at_range;
  if (!a.frames.empty()) {
    const FrameRange s = parse_frame_range(a.frames);
    job.first = s.first;
    if (s.last >= 0) job.last = s.last;
  }
  if (!a.show_frames.empty()) {
    for (const auto& item : split(a.show_frames)) {
      std::size_t used = 0;
      long long k = -1;
      try {
        k = std::stoll(item, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != item.size() || k < 0)
        throw InvalidArgument("--show-frames expects 0-based frame numbers like 100,500, got '" +
                              a.show_frames + "'");
      job.show_frames.push_back(k);
    }
  }
  if (!a.report.empty()) {
    std::filesystem::create_directories(std::filesystem::path(a.report) / "frames");
    job.frames_dir = (std::filesystem::path(a.report) / "frames").string();
  }
  const CompareResult r = run_compare_job(job, /*progress=*/true);

  fmt::print("irnuc compare: {}, {} frames {}x{}{}; summary over frames {}..{}{}\n", a.in, r.frames,
             r.width, r.height,
             r.range0 > 0 || !job.frames.whole()
                 ? fmt::format(" (frames {}..{})", r.range0, r.range0 + r.frames - 1)
                 : std::string(),
             r.first, r.last - 1,
             r.with_truth ? "" : " (no truth: " + compare_terms(true) + ", convergence n/a)");
  const Verdict verdict = compare_verdict(r);
  // A winner's cell is marked with '*'.
  auto mark = [&](const char* column, const std::string& method, std::string text) {
    auto it = verdict.winners.find(column);
    return it != verdict.winners.end() && it->second == method && text != "-" ? text + "*" : text;
  };
  // The metrics with a column: the single-frame ones, then converge, ghost and speed, then the
  // temporal ones (as the CSV).
  auto metric_cells = [&](bool temporal, const CompareRow* row) {
    std::string line;
    for (const MetricSpec& s : metric_table()) {
      if (!*s.compare || s.temporal != temporal) continue;
      const std::string text =
          row ? mark(s.compare, row->method,
                     cell(compared_value(s, row->summary, r.rows.front().summary),
                          s.compare_decimals))
              : std::string(s.compare);
      line += fmt::format(" {:>{}}", text, s.compare_width);
    }
    return line;
  };
  fmt::print("{:<12}{} {:>9} {:>10} {:>9}{} {:>6} {:>6} {:>6}\n", "method",
             metric_cells(false, nullptr), "converge", "ghost", "Mpix/s",
             metric_cells(true, nullptr), "kept", "map", "loss");
  for (const auto& row : r.rows) {
    std::string conv = "-";
    if (row.converged) conv = *row.converged < 0 ? "never" : std::to_string(*row.converged);
    const std::string& m = row.method;
    fmt::print("{:<12}{} {:>9} {:>10} {:>9}{} {:>6} {:>6} {:>6}\n", m, metric_cells(false, &row),
               mark("converge", m, conv), mark("ghost", m, cell(row.ghost_excess, 2)),
               mark("mpix_per_s", m, cell(row.mpix_per_s, 1)), metric_cells(true, &row),
               cell(row.still.kept, 2), cell(row.still.map_scene, 2),
               cell(row.still.scene_loss, 2));
  }
  // The columns of the detail and leak roles, explained here by what the role measures.
  const char* const detail = metric_of_role(MetricRole::detail).compare;
  const char* const leak = metric_of_role(MetricRole::leak).compare;
  fmt::print(
      "* best of its column; {} count only the methods that keep the scene "
      "(they\nalso fall when a method burns the scene in), {} only those that correct (one "
      "that hardly\ncorrects leaks nothing). {}: band-pass energy of frame-to-frame "
      "differences relative to the\nraw's (static fixed pattern cancels): ~1 scene detail "
      "kept, < 1 blurred or burned in, > 1\nflicker. {}: the same band-pass of the "
      "correction's own frame-to-frame change over the raw's:\n~0 = learned only the static "
      "pattern, larger = follows the scene. kept, map, loss: the still scene, from the temporal\n"
      "means over frames {}..{}, 9x9-smoothed and destriped: detail kept (corrected over raw), "
      "how\n"
      "scene-shaped the mean correction map is (its correlation with minus the raw's) and the "
      "share\n"
      "of the scene it takes away; map > {:g} with loss > {:g} burns the still scene in "
      "(docs/metrics.md).\n",
      pattern_columns(), leak, detail, leak, r.still_first, r.range0 + r.frames - 1,
      VerdictRules{}.max_map_scene, VerdictRules{}.max_scene_loss);
  if (verdict.method.empty())
    fmt::print("verdict: none of these methods: {}.\n", verdict.reason);
  else
    fmt::print("verdict: use {}: {}.\n", verdict.method, verdict.reason);
  for (const auto& [m, why] : verdict.others) fmt::print("  not {}: {}.\n", m, why);
  if (!a.csv.empty()) write_compare_csv(r, a.csv);
  if (!a.report.empty()) {
    namespace fs = std::filesystem;
    fs::create_directories(a.report);
    write_compare_csv(r, (fs::path(a.report) / "metrics.csv").string());
    write_compare_json(r, job, (fs::path(a.report) / "summary.json").string());
    AtomicTextFile vj((fs::path(a.report) / "verdict.json").string());
    vj.out() << verdict_json(verdict);
    vj.commit();
    if (run_python_module("irnuc.compare_report", {a.report}, a.report, /*quiet=*/true))
      fmt::print("report: {}/index.html\n", a.report);
    else
      fmt::print("report data: {}/{{metrics.csv,summary.json}}\n", a.report);
  }
}

void add(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  auto* c = app.add_subcommand("compare", "run several NUC methods on one sequence and tabulate " +
                                              compare_terms(false) +
                                              ", convergence, ghost excess and speed");
  c->add_option("IN", a->in, "input sequence (a file or folder; read once per method)")->required();
  c->add_option("--truth", a->truth,
                "truth sequence; a TRUTH.json/TRUTH.ghost.npy sidecar from `irnuc simulate "
                "--scenario ghost` adds the ghost excess");
  c->add_option("--methods", a->methods,
                "comma-separated methods, each NAME or NAME:PARAM=VALUE[:PARAM=VALUE...] (e.g. "
                "kalman:mask=15,lms:rate=0.05); default: every method that needs no calibration (" +
                    default_method_list(false) + ")");
  c->add_option("--csv", a->csv,
                "per-frame long CSV: " + join(compare_csv_columns()) + " (raw rows included)");
  c->add_option("--report", a->report,
                "folder for metrics.csv, summary.json, comparison figures, side-by-side frames "
                "(raw | each method) with the correction maps, and index.html");
  c->add_option("--show-frames", a->show_frames,
                "with --report: comma-separated 0-based frames to show side by side (e.g. "
                "100,500), besides a still and a moving frame picked from the raw's "
                "frame-to-frame differences");
  c->add_option("--summary-frames", a->frames,
                "summary frames A:B (0-based, B excluded, numbered as in the input, within "
                "--frames; default the last 10% of the frames scored)")
      ->type_name("A:B");
  c->add_option("--peak", a->peak, "PSNR peak (default: as irnuc evaluate)");
  c->add_option("--calibration", a->calibration, "calibration file for two-point");
  a->range.add(c,
               "of the input and the truth: the frames scored (the CSV numbers them as in the "
               "input)",
               /*with_start=*/true);
  a->raw.add(c);
  a->params.add(c, [c, a] {
    std::vector<std::string> names;
    if (c->count("--methods") == 0) return names;
    for (const auto& item : split(a->methods)) names.push_back(item.substr(0, item.find(':')));
    return names;
  });
  c->callback([a] { run(*a); });
}

CommandRegistrar reg(15, add);

}  // namespace
}  // namespace irnuc::cli
