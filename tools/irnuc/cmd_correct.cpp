// `irnuc correct`: run a NUC method over a sequence, file to file, with per-frame diagnostics.
#include <cstdio>
#include <memory>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "correct_job.hpp"
#include "irnuc/error.hpp"
#include "irnuc/two_point.hpp"

namespace irnuc::cli {
namespace {

struct CorrectArgs {
  std::string in, out, method = default_method_name(), calibration, stats, meta, probe, out_dtype;
  std::string bad_pixels;
  RawOptions raw;
  EncodeOptions encode;
  MethodOptions params;
};

void run(const CorrectArgs& a) {
  CorrectJob job;
  job.input = a.in;
  job.output = a.out;
  job.method = a.method;
  job.params = a.params.params(a.method);
  job.hints = a.raw.hints();
  a.encode.apply(job.hints);
  job.calibration_path = a.calibration;
  job.bad_pixels_path = a.bad_pixels;
  job.stats_path = a.stats;
  job.meta_path = a.meta;
  job.out_dtype = a.out_dtype;
  if (!a.probe.empty()) {
    char comma = 0;
    std::istringstream ps(a.probe);
    if (!(ps >> job.probe_x >> comma >> job.probe_y) || comma != ',')
      throw InvalidArgument("--probe expects X,Y (pixel column,row), got '" + a.probe + "'");
  }
  const CorrectSummary s = run_correct_job(job, /*progress=*/true);
  std::fprintf(stderr, "irnuc correct: %lld frames %dx%d with %s in %.2f s (%.1f Mpix/s) -> %s\n",
               static_cast<long long>(s.frames), s.width, s.height, a.method.c_str(), s.seconds,
               s.mpix_per_s, a.out.c_str());
}

void add(CLI::App& app) {
  auto a = std::make_shared<CorrectArgs>();
  auto* c = app.add_subcommand("correct", "correct the nonuniformity of a sequence (scene-based)");
  c->add_option("IN", a->in,
                "input sequence: .npy, .tif, a video (.avi .mp4 .mkv ...), raw file, PNG/PGM "
                "folder, or - (stdin)")
      ->required();
  c->add_option("-o,--output", a->out,
                "output sequence (.npy, .tif, .mp4/.mkv video, raw .raw/.bin/.dat/.u8/.u16/.f32, "
                "folder/, or - for stdout)")
      ->required();
  c->add_option("--method", a->method, methods_help())->capture_default_str();
  c->add_option("--calibration", a->calibration,
                "calibration file from `irnuc calibrate` (two-point)");
  c->add_option("--bad-pixels", a->bad_pixels,
                "static bad-pixel map (from `irnuc badpixels`: PNG/PGM/TIFF or npy, nonzero = "
                "bad): those pixels, like NaN/Inf samples, are filled from their neighbours "
                "before the method, learn nothing and output their neighbours' mean");
  c->add_option("--stats", a->stats,
                "per-frame CSV: frame, mean_p_gain, mean_p_bias, mean_k_gain, mean_k_bias "
                "[, probe_p_gain, probe_p_bias, probe_k_gain, probe_k_bias]");
  c->add_option("--meta", a->meta, "JSON file with the run's method, parameters and timings");
  c->add_option("--probe", a->probe, "probe pixel X,Y whose P and K are added to --stats");
  c->add_option("--out-dtype", a->out_dtype,
                "output sample type (default: f32 where the format allows, else u16); integer "
                "types round and clamp")
      ->check(CLI::IsMember({"u8", "u16", "f32"}));
  a->raw.add(c);
  a->encode.add(c);
  a->params.add(c);
  c->callback([a] { run(*a); });
}

CommandRegistrar reg(10, add);

}  // namespace
}  // namespace irnuc::cli
