// `irnuc compare`: several NUC methods on one sequence, one summary table, per-frame CSV.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "compare_job.hpp"
#include "report_runner.hpp"
#include "irnuc/error.hpp"

namespace irnuc::cli {
namespace {

struct CompareArgs {
  std::string in, truth, methods = "kalman-robust,kalman,kalman-dg,cs,lms,gated-lms,highpass", csv, report,
                         frames, calibration;
  std::optional<double> peak;
  RawOptions raw;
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

std::string cell(double v, const char* fmt) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

void run(const CompareArgs& a) {
  CompareJob job;
  job.input = a.in;
  job.truth = a.truth;
  job.methods = split(a.methods);
  for (const auto& m : job.methods) job.params[m] = a.params.params_for(m);
  job.hints = a.raw.hints();
  job.calibration_path = a.calibration;
  job.peak = a.peak;
  if (!a.frames.empty()) {
    long long f0 = 0, f1 = 0;
    char colon = 0, extra = 0;
    std::istringstream fs(a.frames);
    if (!(fs >> f0 >> colon >> f1) || colon != ':' || (fs >> extra) || f0 < 0 || f1 <= f0)
      throw InvalidArgument("--summary-frames expects A:B with 0 <= A < B, got '" + a.frames + "'");
    job.first = f0;
    job.last = f1;
  }
  const CompareResult r = run_compare_job(job, /*progress=*/true);

  std::printf("irnuc compare: %s, %lld frames %dx%d; summary over frames %lld..%lld%s\n",
              a.in.c_str(), static_cast<long long>(r.frames), r.width, r.height,
              static_cast<long long>(r.first), static_cast<long long>(r.last - 1),
              r.with_truth ? "" : " (no truth: RMSE, Q, convergence n/a)");
  std::printf("%-12s %10s %8s %10s %9s %9s %10s %9s\n", "method", "rmse", "q", "roughness",
              "colnoise", "converge", "ghost", "Mpix/s");
  for (const auto& row : r.rows) {
    std::string conv = "-";
    if (row.converged) conv = *row.converged < 0 ? "never" : std::to_string(*row.converged);
    std::printf("%-12s %10s %8s %10s %9s %9s %10s %9s\n", row.method.c_str(),
                cell(row.summary.rmse, "%.2f").c_str(), cell(row.summary.q, "%.4f").c_str(),
                cell(row.summary.roughness, "%.5f").c_str(),
                cell(row.summary.colnoise, "%.2f").c_str(), conv.c_str(),
                cell(row.ghost_excess, "%.2f").c_str(), cell(row.mpix_per_s, "%.1f").c_str());
  }
  if (!a.csv.empty()) write_compare_csv(r, a.csv);
  if (!a.report.empty()) {
    namespace fs = std::filesystem;
    fs::create_directories(a.report);
    write_compare_csv(r, (fs::path(a.report) / "metrics.csv").string());
    write_compare_json(r, job, (fs::path(a.report) / "summary.json").string());
    if (run_python_module("irnuc.compare_report", {a.report}, a.report, /*quiet=*/true))
      std::printf("report: %s/index.html\n", a.report.c_str());
    else
      std::printf("report data: %s/{metrics.csv,summary.json}\n", a.report.c_str());
  }
}

void add(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  auto* c = app.add_subcommand(
      "compare", "run several NUC methods on one sequence and tabulate RMSE, Q, roughness, column "
                 "noise, convergence, ghost excess and speed");
  c->add_option("IN", a->in, "input sequence (a file or folder; read once per method)")->required();
  c->add_option("--truth", a->truth,
                "truth sequence; a TRUTH.json/TRUTH.ghost.npy sidecar from `irnuc simulate "
                "--scenario ghost` adds the ghost excess");
  c->add_option("--methods", a->methods, "comma-separated method names")->capture_default_str();
  c->add_option("--csv", a->csv,
                "per-frame long CSV: method, frame, rmse, q, uqi, psnr, roughness, colnoise, "
                "rownoise, ghost_region_error (raw rows included)");
  c->add_option("--report", a->report, "folder for metrics.csv, summary.json, comparison figures and index.html");
  c->add_option("--summary-frames", a->frames,
                "summary frames A:B (half-open; default the last 10%)");
  c->add_option("--peak", a->peak, "PSNR peak (default: as irnuc evaluate)");
  c->add_option("--calibration", a->calibration, "calibration file for two-point");
  a->raw.add(c);
  a->params.add(c);
  c->callback([a] { run(*a); });
}

CommandRegistrar reg(15, add);

}  // namespace
}  // namespace irnuc::cli
