// SPDX-License-Identifier: Apache-2.0
// `irnuc report`: the paper's figures and an HTML page for a correction run (Python, matplotlib);
// what is not given (the corrected sequence, the stats, a Python-readable raw) is computed first.
#include <stdlib.h>  // mkdtemp

#include <fmt/core.h>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "cli_options.hpp"
#include "commands.hpp"
#include "irnuc/error.hpp"
#include "irnuc/io.hpp"
#include "irnuc/pipeline.hpp"
#include "progress.hpp"
#include "report_runner.hpp"

namespace irnuc::cli {
namespace {

namespace fs = std::filesystem;

struct ReportArgs {
  std::string raw, corrected, stats, truth, meta, show, state, out = "irnuc-report";
  std::string method = default_method_name(), calibration, bad_pixels;
  RawOptions input;
  FramesOption frames;
  MethodOptions params;
};

// A scratch folder removed with everything in it when the report is done or has failed.
class ScratchDir {
 public:
  ScratchDir() {
    std::string t = (fs::temp_directory_path() / "irnuc-report-XXXXXX").string();
    if (!::mkdtemp(t.data())) throw IoError("cannot create a temporary folder", {t, -1});
    path_ = t;
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

 private:
  fs::path path_;
};

// The Python report opens its inputs by name alone: a headerless raw file (it needs --width
// ...) or stdin is copied into an npy first, with the same frames and sample type.
bool needs_npy_copy(const std::string& path, const RawOptions& o) {
  return path == "-" || o.width > 0 || o.height > 0 || o.file_header > 0 || o.frame_header > 0;
}

std::string copy_to_npy(const std::string& in, const RawHints& hints, const std::string& out) {
  auto r = open_sequence(in, hints);
  const SequenceInfo info = r->info();
  auto w = create_sequence(out, info.width, info.height, info.type);
  Progress prog("irnuc report: reading " + in, info.frames);
  AnyConstView v;
  std::int64_t n = 0;
  while (r->next(v)) {
    w->write(v);
    prog.update(++n);
  }
  prog.finish();
  if (n == 0) throw DataError("the input holds no frames", {in, -1});
  w->commit();
  return out;
}

void run(const ReportArgs& a) {
  const std::unique_ptr<ScratchDir> scratch = a.corrected.empty() || needs_npy_copy(a.raw, a.input)
                                                  ? std::make_unique<ScratchDir>()
                                                  : nullptr;
  const RawHints hints = a.input.hints();
  std::string raw = a.raw, corrected = a.corrected, stats = a.stats, meta = a.meta;
  if (needs_npy_copy(a.raw, a.input)) raw = copy_to_npy(a.raw, hints, scratch->file("raw.npy"));
  if (corrected.empty()) {
    // Corrected here, as `irnuc correct` would, with the stats and the metadata of the run.
    CorrectJob job;
    job.input = raw;
    job.output = corrected = scratch->file("corrected.npy");
    job.out_dtype = "f32";
    job.method = a.method;
    job.params = a.params.params(a.method);
    job.hints = needs_npy_copy(a.raw, a.input) ? RawHints{} : hints;
    job.hints.max_pixels = a.input.max_pixels;
    job.hints.max_memory = hints.max_memory;
    job.calibration_path = a.calibration;
    job.bad_pixels_path = a.bad_pixels;
    if (stats.empty()) job.stats_path = stats = scratch->file("stats.csv");
    if (meta.empty()) job.meta_path = meta = scratch->file("meta.json");
    job.frames = a.frames.range();
    const CorrectSummary s = run_correct_job(job, /*progress=*/true);
    if (!quiet())
      fmt::print(stderr, "irnuc report: corrected {} frames with {} in {:.1f} s\n", s.frames,
                 a.method, s.seconds);
  }
  std::vector<std::string> args = {"--raw", raw, "--corrected", corrected, "-o", a.out};
  if (!stats.empty()) args.insert(args.end(), {"--stats", stats});
  if (!a.truth.empty()) args.insert(args.end(), {"--truth", a.truth});
  if (!meta.empty()) args.insert(args.end(), {"--meta", meta});
  if (!a.frames.text.empty()) args.insert(args.end(), {"--frames", a.frames.text});
  if (!a.show.empty()) args.insert(args.end(), {"--show-frames", a.show});
  if (!a.state.empty()) args.insert(args.end(), {"--state", a.state});
  if (!quiet()) args.push_back("--progress");
  run_python_module("irnuc.report", args, a.out, /*quiet=*/false);
  fmt::print("report: {}\n", (fs::path(a.out) / "index.html").string());
}

void add(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  auto* c = app.add_subcommand(
      "report", "PNG figures like the paper's (frames, P, K, RMSE, Q) and an HTML page");
  c->add_option("--raw", a->raw,
                "raw sequence: any input `irnuc correct` reads (raw files with --width ...; - "
                "for stdin)")
      ->required();
  c->add_option("--corrected", a->corrected,
                "corrected sequence (default: corrected here with --method and its parameters)");
  c->add_option("--stats", a->stats,
                "per-frame stats CSV from `irnuc correct --stats` (computed with the correction "
                "when --corrected is not given; without either, no P and K figures)");
  c->add_option("--truth", a->truth, "truth sequence (adds RMSE and Q figures)");
  c->add_option("--meta", a->meta, "run metadata JSON from `irnuc correct --meta`");
  c->add_option("--state", a->state,
                "saved filter state (.irnuc from --state-out): adds its gain and offset maps");
  c->add_option("-o,--output", a->out, "output folder")->capture_default_str();
  a->frames.add(c,
                "of the raw input (and the truth) the report covers; --corrected and --stats "
                "hold either the whole sequence or exactly this range (from `irnuc correct "
                "--frames A:B`)");
  c->add_option("--show-frames", a->show,
                "comma-separated frame numbers to draw, 0-based as in the raw input (default: "
                "the range's frames 9, 99, 999... (the paper's 10th, 100th...) and its last); "
                "each is also drawn raw | corrected side by side, besides a still and a moving "
                "frame picked from the raw's frame-to-frame differences")
      ->type_name("N,N,...");
  c->add_option("--method", a->method,
                "without --corrected: the method to run (" + default_method_list(true) + ")")
      ->capture_default_str()
      ->group("Correction (without --corrected)");
  c->add_option("--calibration", a->calibration, "calibration file for two-point")
      ->group("Correction (without --corrected)");
  c->add_option("--bad-pixels", a->bad_pixels, "static bad-pixel map, as for `irnuc correct`")
      ->group("Correction (without --corrected)");
  a->input.add(c);
  a->params.add(c, [c, a]() -> std::vector<std::string> {
    if (c->count("--method") == 0) return {};
    return {a->method};
  });
  c->callback([a] { run(*a); });
}

CommandRegistrar reg(60, add);

}  // namespace
}  // namespace irnuc::cli
