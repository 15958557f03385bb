// SPDX-License-Identifier: Apache-2.0
// The flags of `irnuc correct` (see correct_args.hpp).
#include "correct_args.hpp"

#include <sstream>

#include "irnuc/error.hpp"

namespace irnuc::cli {

void add_correct_options(CLI::App* c, CorrectArgs& a, bool io) {
  if (io) {
    c->add_option("IN", a.in, "input sequence: " + formats_text(/*writing=*/false))->required();
    c->add_option("-o,--output", a.out, "output sequence: " + formats_text(/*writing=*/true))
        ->required();
  }
  c->add_option("--method", a.method, methods_help())
      ->capture_default_str()
      ->each([&a](const std::string&) { a.method_given = true; });
  c->add_option("--calibration", a.calibration,
                "calibration file from `irnuc calibrate` (two-point)");
  c->add_option("--bad-pixels", a.bad_pixels,
                "static bad-pixel map (from `irnuc badpixels`: PNG/PGM/TIFF or npy, nonzero = "
                "bad): those pixels, like NaN/Inf samples, are filled from their neighbours "
                "before the method, learn nothing and output their neighbours' mean");
  if (io) {
    c->add_option("--stats", a.stats,
                  "per-frame CSV: frame, then the diagnostics the method declares (`irnuc "
                  "methods NAME` lists them with units; the probe ones with --probe)");
    c->add_option("--meta", a.meta, "JSON file with the run's method, parameters and timings");
  }
  c->add_option(
      "--probe", a.probe,
      "probe pixel X,Y whose diagnostics (P and K of the Kalman methods) are added to --stats");
  c->add_option("--out-dtype", a.out_dtype,
                "output sample type (default: f32 where the format allows, else u16); integer "
                "types round and clamp")
      ->check(CLI::IsMember({"u8", "u16", "f32"}));
  if (io) {  // one state file names one sequence's filter: not for `irnuc batch`
    c->add_option("--state-in", a.state_in,
                  "start from this filter state: a .irnuc file from --state-out (same method, "
                  "shape and parameters; its method is used when --method is not given), or a "
                  "calibration from `irnuc calibrate` as a warm start of a Kalman method");
    c->add_option("--state-out", a.state_out,
                  "save the filter state after the last frame (.irnuc; written to a temporary "
                  "and renamed)");
  }
  a.frames.add(c, "only these frames are written (and in --stats, numbered as in the input)",
               /*with_start=*/true);
  a.raw.add(c);
  a.encode.add(c);
  // Without --method, help lists the default method's parameters (the method a run uses).
  a.params.add(c, [&a]() -> std::vector<std::string> { return {a.method}; });
}

CorrectJob make_correct_job(const CorrectArgs& a) {
  CorrectJob job;
  job.input = a.in;
  job.output = a.out;
  job.method = a.method;
  job.method_given = a.method_given;
  job.params = a.params.given();  // every method's flags: the resolver keeps the run method's
  job.state_in = a.state_in;
  job.hints = a.raw.hints();
  a.encode.apply(job.hints);
  job.calibration_path = a.calibration;
  job.bad_pixels_path = a.bad_pixels;
  job.stats_path = a.stats;
  job.meta_path = a.meta;
  job.out_dtype = a.out_dtype;
  job.frames = a.frames.range();
  job.start_at_range = a.frames.start_at_range;
  job.state_out = a.state_out;
  if (!a.probe.empty()) {
    char comma = 0;
    std::istringstream ps(a.probe);
    if (!(ps >> job.probe_x >> comma >> job.probe_y) || comma != ',')
      throw InvalidArgument("--probe expects X,Y (pixel column,row), got '" + a.probe + "'");
  }
  return job;
}

}  // namespace irnuc::cli
