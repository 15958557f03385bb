// SPDX-License-Identifier: Apache-2.0
// `irnuc demo`: simulate the built-in scene, correct it with the default method, evaluate, report.
#include <fmt/core.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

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

  // The metrics the table shows in the demo: each as "WORD first" and "WORD final".
  std::vector<const MetricSpec*> shown;
  for (const MetricSpec& s : metric_table())
    if (*s.demo) shown.push_back(&s);
  const std::size_t k = std::max<std::size_t>(1, cor.rows.size() / 10);
  std::printf("irnuc demo: %s on %lld simulated frames (128x128, 16-bit), against the truth\n",
              a.method.c_str(), static_cast<long long>(cs.frames));
  std::string head = fmt::format("{:<28}", "");
  for (const MetricSpec* s : shown)
    head += fmt::format(" {:>{}} {:>{}}", fmt::format("{} first", s->demo), s->demo_width,
                        fmt::format("{} final", s->demo), s->demo_width);
  std::printf("%s\n", head.c_str());
  const auto line = [&](const std::string& label, const MetricsTable& t) {
    const FrameMetrics first = t.first(), last = t.last_tenth();
    std::string l = fmt::format("{:<28}", label);
    for (const MetricSpec* s : shown)
      l += fmt::format(" {:>{}.{}f} {:>{}.{}f}", metric_value(first, *s), s->demo_width,
                       s->demo_decimals, metric_value(last, *s), s->demo_width, s->demo_decimals);
    std::printf("%s\n", l.c_str());
  };
  line("raw", raw);
  line("corrected (" + a.method + ")", cor);
  // The truth's own value of each truth-free metric shown: what a perfect correction reaches.
  std::string truth_values;
  const MetricsTable truth = evaluate_sequences("", sj.truth_out, {}, 65535.0);
  for (const MetricSpec* s : shown)
    if (s->needs == MetricNeeds::none)
      truth_values += fmt::format("truth {} {:.{}f}; ", s->name,
                                  metric_value(truth.last_tenth(), *s), s->demo_decimals);
  std::printf("(final = mean of the last %zu frames; %s%.1f Mpix/s correcting)\n", k,
              truth_values.c_str(), cs.mpix_per_s);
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
