// SPDX-License-Identifier: Apache-2.0
// The flags of `irnuc correct`, declared once for the CLI, `irnuc batch` and the Python module.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "cli_options.hpp"
#include "irnuc/pipeline.hpp"

namespace irnuc::cli {

/// Everything `irnuc correct` reads from its command line.
struct CorrectArgs {
  std::string in, out, method = default_method_name(), calibration, stats, meta, probe, out_dtype;
  RawOptions raw;
  EncodeOptions encode;
  FramesOption frames;
  MethodOptions params;
  std::string state_in, state_out, bad_pixels;
  bool method_given = false;  ///< --method was on the command line
};

/// Adds correct's options to `cmd`, bound to `a`. `io`: also the IN positional and -o/--output
/// (`irnuc batch` declares its own inputs and output folder, and leaves out --stats/--meta,
/// which name one file).
void add_correct_options(CLI::App* cmd, CorrectArgs& a, bool io = true);

/// The job the parsed `a` describes: its method, parameters and --state-in are resolved (and
/// checked) by resolve_run(), which run_correct_job calls. InvalidArgument for a bad --probe.
CorrectJob make_correct_job(const CorrectArgs& a);

}  // namespace irnuc::cli
