// SPDX-License-Identifier: Apache-2.0
// `irnuc batch`: correct many sequences on a Dask cluster (runs the Python irnuc.batch module).
#include <unistd.h>

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "commands.hpp"
#include "correct_args.hpp"
#include "irnuc/error.hpp"
#include "report_runner.hpp"

namespace irnuc::cli {
namespace {

struct BatchArgs {
  std::vector<std::string> inputs;
  std::string out_dir, scheduler, format = ".npy", table;
  int workers = 0, retries = 3;
  double task_timeout = 0;
  CorrectArgs correct;
};

void run(const BatchArgs& a, CLI::App* cmd) {
  if (!a.scheduler.empty() && a.workers > 0)
    throw InvalidArgument(
        "--scheduler and --workers exclude each other (--workers starts a "
        "local cluster)");
  // correct's flags are validated here (unknown method, a flag the method does not take, a
  // value out of range: exit 1 before any cluster starts), then passed through verbatim.
  resolve_run(make_correct_job(a.correct));
  static const std::set<std::string> own = {"IN",       "--output",      "--scheduler", "--workers",
                                            "--format", "--retries",     "--table",     "--help",
                                            "--quiet",  "--task-timeout"};
  std::vector<std::string> pass;
  for (const CLI::Option* o : cmd->get_options()) {
    if (o->count() == 0 || o->get_lnames().empty()) continue;
    const std::string name = "--" + o->get_lnames().front();
    if (own.count(name)) continue;
    if (o->get_items_expected_max() == 0)  // a switch (--allow-gaps): no value of its own
      pass.push_back(name);
    else
      for (const auto& v : o->results()) pass.insert(pass.end(), {name, v});
  }
  std::vector<std::string> args = a.inputs;
  args.insert(args.end(),
              {"-o", a.out_dir, "--format", a.format, "--retries", std::to_string(a.retries)});
  if (!a.scheduler.empty()) args.insert(args.end(), {"--scheduler", a.scheduler});
  if (a.workers > 0) args.insert(args.end(), {"--workers", std::to_string(a.workers)});
  if (!a.table.empty()) args.insert(args.end(), {"--table", a.table});
  if (a.task_timeout > 0)
    args.insert(args.end(), {"--task-timeout", std::to_string(a.task_timeout)});
  args.push_back("--");
  args.insert(args.end(), pass.begin(), pass.end());
  if (access("/usr/bin/python3", X_OK) != 0)
    throw IoError("irnuc batch needs /usr/bin/python3 with python3-dask and python3-distributed");
  const int status = spawn_python_module("irnuc.batch", args);
  if (status != 0) throw CLI::RuntimeError(status < 0 ? kExitData : status);
}

void add(CLI::App& app) {
  auto a = std::make_shared<BatchArgs>();
  auto* c = app.add_subcommand(
      "batch",
      "correct many sequences on a Dask cluster (one task per sequence; resumable: a rerun "
      "skips the sequences already done with the same parameters); writes DIR/NAME.EXT, a "
      "NAME.EXT.json sidecar each and DIR/batch.csv");
  c->add_option("IN", a->inputs, "input sequences (any format `irnuc correct` reads, not -)")
      ->required();
  c->add_option("-o,--output", a->out_dir, "output folder (created if missing)")->required();
  c->add_option("--scheduler", a->scheduler,
                "address of a running Dask scheduler (tcp://HOST:8786); the workers must see "
                "the inputs and DIR at the same paths");
  c->add_option("--workers", a->workers,
                "start a local cluster of N worker processes (default: one per core)")
      ->check(CLI::Range(1, 1024));
  c->add_option("--format", a->format,
                "extension of the outputs: .npy (default), .tif, .f32, .raw, .mp4, .mkv ...")
      ->capture_default_str();
  c->add_option("--retries", a->retries,
                "times a failed task is retried (a lost worker's tasks are rerun regardless)")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  c->add_option("--table", a->table, "the summary CSV (default DIR/batch.csv)");
  c->add_option("--task-timeout", a->task_timeout,
                "seconds one sequence may take (its correction and metrics, on one try) before "
                "its worker is killed and the sequence counted as failed (default 0: no limit)")
      ->check(CLI::Range(0.0, 1e7));
  add_correct_options(c, a->correct, /*io=*/false);
  c->callback([a, c] { run(*a, c); });
}

CommandRegistrar reg(12, add);

}  // namespace
}  // namespace irnuc::cli
