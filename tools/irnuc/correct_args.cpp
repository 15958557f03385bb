// SPDX-License-Identifier: Apache-2.0
// The flags of `irnuc correct` (see correct_args.hpp).
#include "correct_args.hpp"

#include <sstream>

#include "irnuc/error.hpp"

namespace irnuc::cli {

void add_correct_options(CLI::App* c, CorrectArgs& a, bool io) {
  if (io) {
    c->add_option("IN", a.in,
                  "input sequence: .npy, .tif, a video (.avi .mp4 .mkv ...), raw file, PNG/PGM "
                  "folder, or - (stdin)")
        ->required();
    c->add_option("-o,--output", a.out,
                  "output sequence (.npy, .tif, .mp4/.mkv video, raw .raw/.bin/.dat/.u8/.u16/"
                  ".f32, folder/, or - for stdout)")
        ->required();
  }
  c->add_option("--method", a.method, methods_help())->capture_default_str();
  c->add_option("--calibration", a.calibration,
                "calibration file from `irnuc calibrate` (two-point)");
  if (io) {
    c->add_option("--stats", a.stats,
                  "per-frame CSV: frame, mean_p_gain, mean_p_bias, mean_k_gain, mean_k_bias "
                  "[, probe_p_gain, probe_p_bias, probe_k_gain, probe_k_bias]");
    c->add_option("--meta", a.meta, "JSON file with the run's method, parameters and timings");
  }
  c->add_option("--probe", a.probe, "probe pixel X,Y whose P and K are added to --stats");
  c->add_option("--out-dtype", a.out_dtype,
                "output sample type (default: f32 where the format allows, else u16); integer "
                "types round and clamp")
      ->check(CLI::IsMember({"u8", "u16", "f32"}));
  a.frames.add(c, "only these frames are written (and in --stats, numbered as in the input)",
               /*with_start=*/true);
  a.raw.add(c);
  a.encode.add(c);
  a.params.add(c, [c, &a]() -> std::vector<std::string> {
    if (c->count("--method") == 0) return {};
    return {a.method};
  });
}

CorrectJob make_correct_job(const CorrectArgs& a) {
  CorrectJob job;
  job.input = a.in;
  job.output = a.out;
  job.method = a.method;
  job.params = a.params.params(a.method);
  job.hints = a.raw.hints();
  a.encode.apply(job.hints);
  job.calibration_path = a.calibration;
  job.stats_path = a.stats;
  job.meta_path = a.meta;
  job.out_dtype = a.out_dtype;
  job.frames = a.frames.range();
  job.start_at_range = a.frames.start_at_range;
  if (!a.probe.empty()) {
    char comma = 0;
    std::istringstream ps(a.probe);
    if (!(ps >> job.probe_x >> comma >> job.probe_y) || comma != ',')
      throw InvalidArgument("--probe expects X,Y (pixel column,row), got '" + a.probe + "'");
  }
  return job;
}

}  // namespace irnuc::cli
