// SPDX-License-Identifier: Apache-2.0
// A whole simulation run, file to file, shared by `simulate`, `demo` and `compare`.
#pragma once

#include <string>

#include "cli_common.hpp"
#include "irnuc/simulate.hpp"

namespace irnuc::cli {

struct SimulateJob {
  SimulationParams p;  ///< the starting values (scenario and motion come from the names below)
  ParamMap given;      ///< parameters set by name (SimulationParams::table()), validated on top
  std::string scene = "synthetic", scenario = "pan", motion = "pan", size = "128x128";
  std::string fpn_template;
  std::string raw_out, truth_out;
  RawOptions raw;  ///< hints for a raw clean SEQUENCE scene
};

struct SimulateSummary {
  std::int64_t frames = 0;
  int width = 0, height = 0, bits = 0;
  std::string meta_path;  ///< the JSON sidecar written beside the truth
};

/// Runs the simulation. Besides RAW and TRUTH it writes TRUTH.json (parameters and, for the
/// ghost scenario, the object's timing and rectangle) and, for ghost, TRUTH.ghost.npy (the
/// object's mask, u8 0/1). Every output appears only when the whole run succeeded.
SimulateSummary run_simulate_job(const SimulateJob& job, bool progress);

/// The ghost sidecar of a truth file, if `irnuc simulate --scenario ghost` wrote one.
struct GhostSidecar {
  bool present = false;
  long long stare_start = 0, leave = 0, resume = 0;
  Frame<std::uint8_t> mask;
};
GhostSidecar read_ghost_sidecar(const std::string& truth_path);

}  // namespace irnuc::cli
