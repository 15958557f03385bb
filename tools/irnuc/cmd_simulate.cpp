// SPDX-License-Identifier: Apache-2.0
// `irnuc simulate`: a raw sequence with known truth (scene + gain/bias nonuniformity + drift).
#include <filesystem>
#include <memory>
#include <vector>

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "cli_options.hpp"
#include "commands.hpp"
#include "evaluate.hpp"
#include "irnuc/error.hpp"
#include "irnuc/simulate.hpp"
#include "progress.hpp"
#include "simulate_job.hpp"

namespace irnuc::cli {
namespace {

void add(CLI::App& app) {
  auto a = std::make_shared<SimulateJob>();
  auto* c = app.add_subcommand(
      "simulate",
      "simulate a raw sequence with a known truth: scene, per-pixel gain and bias, "
      "stripes, drift, noise, quantisation");
  c->add_option("--scene", a->scene,
                "truth source: 'synthetic' (built-in procedural scene, moving camera), a still "
                "IMAGE file (panned), or a clean SEQUENCE (used as is)")
      ->capture_default_str();
  const auto names = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& n : v) s += (s.empty() ? "" : " | ") + n;
    return s;
  };
  c->add_option("--scenario", a->scenario, names(scenario_names()))
      ->check(CLI::IsMember(scenario_names()))
      ->capture_default_str();
  c->add_option("--motion", a->motion,
                "camera motion over a synthetic or IMAGE scene: " + names(motion_names()) +
                    " (pan: smooth random walk; slow: <= 0.25 px/frame; stopgo: still, then "
                    "moving, repeated; jitter: hovering shake; zoom: forward motion; still: fixed "
                    "camera, moving --objects)")
      ->check(CLI::IsMember(motion_names()))
      ->capture_default_str();
  c->add_option("--size", a->size, "frame size WxH")->capture_default_str();
  c->add_option("--fpn-template", a->fpn_template,
                "a real flat-field frame whose pattern is added to the bias (e.g. a Seek ffc PNG)");
  auto params = std::make_shared<TableOptions>();
  params->add(c, SimulationParams::table().specs(), "Simulation parameters");
  c->add_option("-o,--output", a->raw_out, "raw sequence to write (u16: .npy, .tif, raw, folder/)")
      ->required();
  c->add_option("--truth", a->truth_out,
                "truth sequence to write (float32 where the format allows)")
      ->required();
  a->raw.add(c, "Raw scene input");
  c->callback([a, params] {
    a->given = params->given();
    const SimulateSummary s = run_simulate_job(*a, true);
    if (!quiet())
      fmt::print(stderr, "irnuc simulate: {} frames {}x{}, {} bits -> {} (truth {})\n", s.frames,
                 s.width, s.height, s.bits, a->raw_out, a->truth_out);
  });
}

CommandRegistrar reg(20, add);

}  // namespace
}  // namespace irnuc::cli
