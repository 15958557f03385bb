// SPDX-License-Identifier: Apache-2.0
// File-to-file simulation run and its sidecars (see simulate_job.hpp).
#include "irnuc/pipeline/simulate_job.hpp"

#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "irnuc/error.hpp"
#include "irnuc/output_guard.hpp"
#include "irnuc/pipeline/correct_job.hpp"
#include "irnuc/pipeline/evaluate.hpp"
#include "job_output.hpp"

namespace irnuc {

namespace fs = std::filesystem;

SimulationScene scene_from_sequence(std::unique_ptr<SequenceReader> scene) {
  SimulationScene s;
  if (scene->info().frames == 1) {
    s.source = SceneSource::image;
    AnyConstView v;
    scene->next(v);
    s.image = Frame<float>(v.width, v.height);
    to_float(v, s.image.view());
  } else {
    s.source = SceneSource::external;
    s.clean = std::move(scene);
  }
  return s;
}

SimulationScene open_simulation_scene(const std::string& path, const RawHints& hints) {
  const FileFormat* f = file_format(path, /*writing=*/false);
  if (f && f->single_frame && fs::is_regular_file(path)) {
    SimulationScene s;
    s.source = SceneSource::image;
    s.image = read_image(path);
    return s;
  }
  return scene_from_sequence(open_sequence(path, hints));
}

namespace {

// Whether two output paths name one file: the same path once made absolute and normalised
// (through the symlinks of the part that exists), or an existing file reached by both.
bool same_output(const std::string& a, const std::string& b) {
  if (a.empty() || b.empty()) return false;
  if (a == b) return true;
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec)) return true;
  const fs::path ca = fs::weakly_canonical(fs::absolute(a), ec);
  if (ec) return false;
  const fs::path cb = fs::weakly_canonical(fs::absolute(b), ec);
  return !ec && ca == cb;
}

}  // namespace

SimulateSummary run_simulate_job(const SimulateJob& job, bool progress) {
  if (!job.trajectory_out.empty()) {
    const std::pair<const char*, std::string> others[] = {
        {"-o", job.raw_out},
        {"--truth", job.truth_out},
        {"the truth's sidecar", job.truth_out + ".json"},
        {"the ghost mask", job.truth_out + ".ghost.npy"}};
    for (const auto& [what, path] : others)
      if (same_output(job.trajectory_out, path))
        throw InvalidArgument("--trajectory " + job.trajectory_out + " is the same file as " +
                              what + " " + path + ": choose another path");
    // Before the simulation runs rather than when the file is created at the end.
    check_output_is_not_protected(job.trajectory_out);
  }
  SimulationParams base = job.p;
  base.scenario = parse_scenario(job.scenario);
  base.motion = parse_motion(job.motion);
  SimulationParams p = SimulationParams::table().read("simulate", job.given, base);
  SimulationScene scene;
  if (job.scene != "synthetic") {
    if (!fs::exists(job.scene) && job.scene != "-")
      throw InvalidArgument("--scene: '" + job.scene +
                            "' is neither 'synthetic' nor an existing file");
    scene = open_simulation_scene(job.scene, job.scene_hints);
  }
  const SceneSource source = scene.source;
  const Frame<float>& image = scene.image;
  std::unique_ptr<SequenceReader>& clean = scene.clean;
  Frame<float> tmpl;
  if (source == SceneSource::external) {
    p.width = clean->info().width;
    p.height = clean->info().height;
    if (clean->info().frames > 0 && clean->info().frames < p.frames)
      p.frames = clean->info().frames;
  } else {
    p.width = job.width;
    p.height = job.height;
  }
  if (!job.fpn_template.empty()) {
    Frame<float> t = read_image(job.fpn_template);
    if (t.width() != p.width || t.height() != p.height)
      throw InvalidArgument("--fpn-template " + job.fpn_template + " is " +
                            std::to_string(t.width()) + "x" + std::to_string(t.height()) +
                            ", the frames are " + std::to_string(p.width) + "x" +
                            std::to_string(p.height) + " (use --size to match)");
    tmpl = std::move(t);
  }
  Simulator sim(p, source, image.pixels() ? ConstView<float>(image.view()) : ConstView<float>{},
                tmpl.pixels() ? ConstView<float>(tmpl.view()) : ConstView<float>{});
  const SimulationParams& rp = sim.params();
  auto raw_w = create_sequence(job.raw_out, p.width, p.height, PixelType::u16, {});
  auto truth_w =
      create_sequence(job.truth_out, p.width, p.height, default_output_type(job.truth_out), {});
  Frame<float> truth(p.width, p.height);
  Frame<std::uint16_t> raw(p.width, p.height);
  Progress prog("irnuc simulate", rp.frames);
  std::int64_t n = 0;
  // The true camera path, for the sidecar: registrations are measured against it.
  std::vector<double> cam_x, cam_y, cam_s;
  for (;;) {
    bool ok;
    if (source == SceneSource::external) {
      AnyConstView v;
      if (!clean->next(v)) break;
      to_float(v, truth.view());
      ok = sim.corrupt(truth.view(), raw.view());
    } else {
      ok = sim.next(truth.view(), raw.view());
    }
    if (!ok) break;
    cam_x.push_back(sim.camera_x());
    cam_y.push_back(sim.camera_y());
    cam_s.push_back(sim.camera_scale());
    raw_w->write(ConstView<std::uint16_t>(raw.view()));
    truth_w->write(ConstView<float>(truth.view()));
    if (progress)
      prog.update(++n);
    else
      ++n;
  }
  prog.finish();

  nlohmann::json j;
  j["scene"] = job.scene;
  j["scenario"] = scenario_name(rp.scenario);
  j["width"] = rp.width;
  j["height"] = rp.height;
  j["frames"] = n;
  j["bits"] = rp.bits;
  j["gain_sigma"] = rp.gain_sigma;
  j["bias_sigma"] = rp.bias_sigma.value_or(0);
  j["noise_sigma"] = rp.noise_sigma.value_or(0);
  j["col_stripe_sigma"] = rp.col_stripe_sigma.value_or(0);
  j["row_stripe_sigma"] = rp.row_stripe_sigma.value_or(0);
  j["drift_alpha"] = rp.drift_alpha.value_or(1);
  j["drift_beta"] = rp.drift_beta.value_or(1);
  j["bias_ramp"] = rp.bias_ramp.value_or(0);
  j["pan_speed"] = rp.pan_speed;
  j["motion"] = motion_name(rp.motion);
  if (rp.motion == Motion::stopgo) {
    j["stop_frames"] = rp.stop_frames;
    j["go_frames"] = rp.go_frames;
  }
  if (rp.motion == Motion::jitter) j["jitter_amplitude"] = rp.jitter_amplitude;
  if (rp.motion == Motion::zoom) j["zoom_rate"] = rp.zoom_rate;
  if (rp.motion == Motion::still) j["objects"] = rp.objects.value_or(0);
  j["seed"] = rp.seed;
  j["no_pattern"] = rp.no_pattern;
  j["shading_sigma"] = rp.shading_sigma;
  if (rp.shading_sigma > 0) j["shading_cell"] = rp.shading_cell;
  j["bands_sigma"] = rp.bands_sigma;
  if (rp.bands_sigma > 0) j["bands_width"] = rp.bands_width;
  // The fixed pattern's provenance: a measured template, or null for the Gaussian gain/bias.
  if (job.fpn_template.empty())
    j["fpn_template"] = nullptr;
  else
    j["fpn_template"] = job.fpn_template;
  j["raw"] = job.raw_out;
  j["trajectory"] = {{"x", cam_x}, {"y", cam_y}, {"scale", cam_s}};
  std::unique_ptr<SequenceWriter> mask_w;
  const std::string mask_path = job.truth_out + ".ghost.npy";
  if (const GhostInfo* g = sim.ghost()) {
    nlohmann::json& gj = j["ghost"];
    for_each_ghost_number(*g, [&gj](const char* name, auto v) { gj[name] = v; });
    gj["mask"] = fs::path(mask_path).filename().string();
    mask_w = create_sequence(mask_path, p.width, p.height, PixelType::u8, {});
    mask_w->write(g->mask);
  }
  std::unique_ptr<AtomicTextFile> traj;
  if (!job.trajectory_out.empty()) {
    traj = std::make_unique<AtomicTextFile>(job.trajectory_out);
    traj->out() << "frame,x,y,scale\n";
    for (std::size_t i = 0; i < cam_x.size(); ++i)
      traj->out() << i << ',' << format_number(cam_x[i]) << ',' << format_number(cam_y[i]) << ','
                  << format_number(cam_s[i]) << '\n';
    traj->flush();
  }
  SimulateSummary s;
  s.frames = n;
  s.width = rp.width;
  s.height = rp.height;
  s.bits = rp.bits;
  s.meta_path = job.truth_out + ".json";
  AtomicTextFile meta(s.meta_path);
  meta.out() << j.dump(2) << "\n";
  raw_w->commit();
  truth_w->commit();
  if (mask_w) mask_w->commit();
  meta.commit();
  if (traj) traj->commit();
  return s;
}

GhostSidecar read_ghost_sidecar(const std::string& truth_path) {
  GhostSidecar g;
  const std::string meta = truth_path + ".json";
  if (!fs::exists(meta)) return g;
  std::ifstream in(meta);
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw DataError(std::string("not valid JSON: ") + e.what(), {meta, -1});
  }
  if (!j.contains("ghost")) return g;
  const auto& gh = j["ghost"];
  g.present = true;
  // Frame indices must be whole numbers: converting a float such as 1e300 would be undefined.
  auto index = [&](const char* key) -> long long {
    if (!gh.is_object() || !gh.contains(key) || !gh[key].is_number_integer())
      throw DataError(std::string("'ghost.") + key + "' is missing or not a whole number",
                      {meta, -1});
    return gh[key].get<long long>();
  };
  g.stare_start = index("stare_start");
  g.leave = index("leave");
  g.resume = index("resume");
  auto r = open_sequence(truth_path + ".ghost.npy");
  AnyConstView v;
  if (!r->next(v) || v.type != PixelType::u8)
    throw DataError("ghost mask missing or not u8", {truth_path + ".ghost.npy", 0});
  g.mask = Frame<std::uint8_t>(v.width, v.height);
  const auto src = v.as<std::uint8_t>();
  for (int y = 0; y < v.height; ++y)
    for (int x = 0; x < v.width; ++x) g.mask(x, y) = src(x, y);
  return g;
}

}  // namespace irnuc
