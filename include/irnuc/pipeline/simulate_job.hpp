// SPDX-License-Identifier: Apache-2.0
// A whole simulation run, file to file, shared by `simulate`, `demo` and `compare`.
#pragma once

#include <memory>
#include <string>

#include "irnuc/io.hpp"
#include "irnuc/simulate.hpp"

namespace irnuc {

/// What `irnuc simulate` runs: every field has the meaning of the flag of the same name.
struct SimulateJob {
  SimulationParams p;  ///< the starting values (scenario and motion come from the names below)
  ParamMap given;      ///< parameters set by name (SimulationParams::table()), validated on top
  /// "synthetic", or a path: an image (panned) or a clean sequence (the truth as is); the
  /// scenario and motion by their names (`irnuc simulate --help`).
  std::string scene = "synthetic", scenario = "pan", motion = "pan";
  int width = 128, height = 128;   ///< frame size of a synthetic or IMAGE scene, pixels (>= 1)
  std::string fpn_template;        ///< a measured fixed pattern (image path), or empty
  std::string raw_out, truth_out;  ///< the two sequences written (any writable format)
  /// The true camera path as CSV (frame,x,y,scale; one row a frame: the window corner in scene
  /// pixels and the magnification, as TRUTH.json's `trajectory`), or empty for none.
  std::string trajectory_out;
  RawHints scene_hints;  ///< hints for a raw clean SEQUENCE scene
};

/// The truth source of a simulation, chosen once for `irnuc simulate --scene` and
/// irnuc.simulate(scene=): a sequence of one frame is a still image (panned); a longer one, or
/// one of unknown length, is the truth as is.
struct SimulationScene {
  SceneSource source = SceneSource::synthetic;
  Frame<float> image;                     ///< SceneSource::image
  std::unique_ptr<SequenceReader> clean;  ///< SceneSource::external, before its first frame
};
/// The scene `scene` gives (reads its first frame when it holds exactly one).
SimulationScene scene_from_sequence(std::unique_ptr<SequenceReader> scene);
/// The scene in the file `path`: a single-frame image format (PNG, PGM) is a still image, any
/// other sequence goes through scene_from_sequence. IoError/DataError naming the file.
SimulationScene open_simulation_scene(const std::string& path, const RawHints& hints);

/// What a simulation run wrote: frames of width×height samples of `bits` bits.
struct SimulateSummary {
  std::int64_t frames = 0;
  int width = 0, height = 0, bits = 0;
  std::string meta_path;  ///< the JSON sidecar written beside the truth
};

/// Runs the simulation. Besides RAW and TRUTH it writes TRUTH.json (the parameters; the true
/// camera path `trajectory` {x, y, scale}, per frame the window corner in scene pixels and the
/// magnification; for the ghost scenario the object's timing and rectangle) and, for ghost,
/// TRUTH.ghost.npy (the object's mask, u8 0/1), and the trajectory CSV when
/// `trajectory_out` is set (InvalidArgument, before anything is written, when it names another
/// output). Every output appears only when the whole run succeeded. Memory O(frame) plus the
/// scene's world and 24 bytes a frame, time O(frames · W · H).
SimulateSummary run_simulate_job(const SimulateJob& job, bool progress);

/// The ghost sidecar of a truth file, if `irnuc simulate --scenario ghost` wrote one.
struct GhostSidecar {
  bool present = false;
  long long stare_start = 0, leave = 0, resume = 0;
  Frame<std::uint8_t> mask;
};
GhostSidecar read_ghost_sidecar(const std::string& truth_path);

}  // namespace irnuc
