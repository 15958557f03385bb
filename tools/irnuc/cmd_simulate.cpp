// SPDX-License-Identifier: Apache-2.0
// `irnuc simulate`: a raw sequence with known truth (scene + gain/bias nonuniformity + drift).
#include <filesystem>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "cli_options.hpp"
#include "commands.hpp"
#include "irnuc/error.hpp"
#include "irnuc/output_guard.hpp"
#include "irnuc/pipeline.hpp"
#include "irnuc/simulate.hpp"
#include "progress.hpp"

namespace irnuc::cli {
namespace {

// "SIGMA[:SIZE]" into the table names `sigma` and `size`; giving both spellings is refused.
void set_pair_option(ParamMap& given, const char* flag, const std::string& v, const char* sigma,
                     const char* size) {
  if (v.empty()) return;
  if (given.count(sigma) || given.count(size))
    throw InvalidArgument(std::string(flag) + " and --" + sigma + "/--" + size +
                          " are two spellings of the same parameters: give one");
  const auto colon = v.find(':');
  const auto number = [&](const std::string& s, const char* what) {
    std::size_t used = 0;
    double d = 0;
    try {
      d = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (s.empty() || used != s.size())
      throw InvalidArgument(std::string(flag) + " '" + v + "': " + what +
                            " is not a number (expected SIGMA[:SIZE], e.g. 150:64)");
    return d;
  };
  given[sigma] = number(v.substr(0, colon), "SIGMA");
  if (colon != std::string::npos) given[size] = number(v.substr(colon + 1), "SIZE");
}

void add(CLI::App& app) {
  auto a = std::make_shared<SimulateJob>();
  auto size = std::make_shared<std::string>("128x128");
  auto raw = std::make_shared<RawOptions>();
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
  c->add_option("--size", *size, "frame size WxH")->capture_default_str();
  c->add_option("--fpn-template", a->fpn_template,
                "a real flat-field frame whose pattern is added to the bias (e.g. a Seek ffc PNG)");
  auto params = std::make_shared<TableOptions>();
  params->add(c, SimulationParams::table().specs(), "Simulation parameters");
  auto shading = std::make_shared<std::string>(), bands = std::make_shared<std::string>();
  c->add_option("--shading", *shading,
                "SIGMA[:CELL]: smooth offset shading of std SIGMA DN over ~CELL-px cells "
                "(default 64); the same as --shading-sigma SIGMA --shading-cell CELL");
  c->add_option("--bands", *bands,
                "SIGMA[:WIDTH]: column bands of std SIGMA DN and row bands of SIGMA/2, ~WIDTH px "
                "wide (default 25); the same as --bands-sigma SIGMA --bands-width WIDTH");
  c->add_option("-o,--output", a->raw_out,
                "raw sequence to write (u16): " + formats_text(/*writing=*/true))
      ->required();
  c->add_option("--truth", a->truth_out,
                "truth sequence to write (float32 where the format allows)")
      ->required();
  c->add_option("--trajectory", a->trajectory_out,
                "CSV of the true camera path to write: frame,x,y,scale, one row a frame (the "
                "camera window's corner in scene pixels and its magnification), to measure a "
                "registration against");
  raw->add(c, "Raw scene input");
  c->callback([a, params, size, raw, shading, bands] {
    a->given = params->given();
    std::tie(a->width, a->height) = parse_size(*size);
    a->scene_hints = raw->hints();
    set_pair_option(a->given, "--shading", *shading, "shading-sigma", "shading-cell");
    set_pair_option(a->given, "--bands", *bands, "bands-sigma", "bands-width");
    // "synthetic" names the built-in scene, not a file.
    protect_inputs({a->scene == "synthetic" ? std::string() : a->scene, a->fpn_template});
    const SimulateSummary s = run_simulate_job(*a, true);
    if (!quiet())
      fmt::print(stderr, "irnuc simulate: {} frames {}x{}, {} bits -> {} (truth {})\n", s.frames,
                 s.width, s.height, s.bits, a->raw_out, a->truth_out);
  });
}

CommandRegistrar reg(20, add);

}  // namespace
}  // namespace irnuc::cli
