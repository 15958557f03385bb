// SPDX-License-Identifier: Apache-2.0
// `irnuc demo`: simulate the built-in scene, correct it with the default method, evaluate, report.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "cli_options.hpp"
#include "commands.hpp"
#include "irnuc/pipeline.hpp"
#include "progress.hpp"
#include "report_runner.hpp"

namespace irnuc::cli {
namespace {

struct DemoArgs {
  std::string dir = "irnuc-demo";
  long long frames = 1500;
  std::string method = default_method_name();
  bool no_report = false;
};

void run(const DemoArgs& a) {
  namespace fs = std::filesystem;
  fs::create_directories(a.dir);
  const std::string d = a.dir + "/";
  SimulateJob sj;
  sj.p.frames = a.frames;
  sj.p.bits = 16;
  sj.raw_out = d + "raw.npy";
  sj.truth_out = d + "truth.npy";
  if (!quiet())
    std::fprintf(stderr,
                 "irnuc demo: simulating %lld frames of the built-in 128x128 16-bit scene\n",
                 a.frames);
  run_simulate_job(sj, true);

  CorrectJob cj;
  cj.input = sj.raw_out;
  cj.output = d + "corrected.npy";
  cj.method = a.method;
  cj.stats_path = d + "stats.csv";
  cj.meta_path = d + "meta.json";
  cj.probe_x = 64;
  cj.probe_y = 64;
  const CorrectSummary cs = run_correct_job(cj, true);

  const MetricsTable raw = evaluate_sequences(sj.truth_out, sj.raw_out, {}, 65535.0);
  const MetricsTable cor = evaluate_sequences(sj.truth_out, cj.output, {}, 65535.0);
  raw.write_csv(d + "metrics_raw.csv");
  cor.write_csv(d + "metrics_corrected.csv");

  const FrameMetrics r0 = raw.first(), rl = raw.last_tenth(), c0 = cor.first(),
                     cl = cor.last_tenth();
  const std::size_t k = std::max<std::size_t>(1, cor.rows.size() / 10);
  std::printf("irnuc demo: %s on %lld simulated frames (128x128, 16-bit), against the truth\n",
              a.method.c_str(), static_cast<long long>(cs.frames));
  std::printf("%-28s %12s %12s %10s %10s %11s %11s\n", "", "RMSE first", "RMSE final", "Q first",
              "Q final", "rough first", "rough final");
  std::printf("%-28s %12.2f %12.2f %10.4f %10.4f %11.5f %11.5f\n", "raw", r0.rmse, rl.rmse, r0.q,
              rl.q, r0.roughness, rl.roughness);
  std::printf("%-28s %12.2f %12.2f %10.4f %10.4f %11.5f %11.5f\n",
              ("corrected (" + a.method + ")").c_str(), c0.rmse, cl.rmse, c0.q, cl.q, c0.roughness,
              cl.roughness);
  std::printf(
      "(final = mean of the last %zu frames; truth roughness %.5f; %.1f Mpix/s correcting)\n", k,
      [&] {
        const MetricsTable t = evaluate_sequences("", sj.truth_out, {}, 65535.0);
        return t.last_tenth().roughness;
      }(),
      cs.mpix_per_s);
  if (!a.no_report) {
    const std::string rep = run_report(sj.raw_out, cj.output, cj.stats_path, sj.truth_out,
                                       d + "report", cj.meta_path, /*quiet=*/true);
    if (!rep.empty()) std::printf("report: %s\n", rep.c_str());
  }
  std::printf("files: %s{raw,truth,corrected}.npy, stats.csv, metrics_*.csv\n", d.c_str());
}

void add(CLI::App& app) {
  auto a = std::make_shared<DemoArgs>();
  auto* c =
      app.add_subcommand("demo", "simulate the built-in scene, correct it, evaluate and report");
  c->add_option("DIR", a->dir, "output folder")->capture_default_str();
  c->add_option("--frames", a->frames, "frames to simulate")->capture_default_str();
  c->add_option("--method", a->method, methods_help())->capture_default_str();
  c->add_flag("--no-report", a->no_report, "skip the figures and HTML report");
  c->callback([a] { run(*a); });
}

CommandRegistrar reg(5, add);

}  // namespace
}  // namespace irnuc::cli
