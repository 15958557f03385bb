// `irnuc simulate`: a raw sequence with known truth (scene + gain/bias nonuniformity + drift).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "evaluate.hpp"
#include "irnuc/error.hpp"
#include "irnuc/simulate.hpp"
#include "simulate_job.hpp"

namespace irnuc::cli {
namespace {

void add(CLI::App& app) {
  auto a = std::make_shared<SimulateJob>();
  auto* c = app.add_subcommand(
      "simulate", "simulate a raw sequence with a known truth: scene, per-pixel gain and bias, "
                  "stripes, drift, noise, quantisation");
  c->add_option("--scene", a->scene,
                "truth source: 'synthetic' (built-in procedural scene, moving camera), a still "
                "IMAGE file (panned), or a clean SEQUENCE (used as is)")
      ->capture_default_str();
  c->add_option("--scenario", a->scenario, "pan | ghost | drift | stripes")
      ->check(CLI::IsMember({"pan", "ghost", "drift", "stripes"}))
      ->capture_default_str();
  c->add_option("--size", a->size, "frame size WxH")->capture_default_str();
  c->add_option("--frames", a->p.frames, "number of frames")->capture_default_str();
  c->add_option("--bits", a->p.bits, "raw bit depth (14 or 16)")
      ->check(CLI::IsMember({14, 16}))
      ->capture_default_str();
  c->add_option("--gain-sigma", a->p.gain_sigma, "std of the per-pixel gain around 1")
      ->capture_default_str();
  c->add_option("--bias-sigma", a->p.bias_sigma, "std of the per-pixel bias, DN (default 1000 at 16 bits, scaled)");
  c->add_option("--noise-sigma", a->p.noise_sigma, "std of the temporal noise, DN (default 4 at 16 bits, scaled)");
  c->add_option("--stripe-sigma", a->p.col_stripe_sigma, "std of the per-column bias, DN");
  c->add_option("--row-stripe-sigma", a->p.row_stripe_sigma, "std of the per-row bias, DN");
  c->add_option("--drift-alpha", a->p.drift_alpha, "Gauss-Markov gain drift parameter (1 = none)");
  c->add_option("--drift-beta", a->p.drift_beta, "Gauss-Markov bias drift parameter (1 = none)");
  c->add_option("--pan-speed", a->p.pan_speed, "camera speed, pixels/frame")->capture_default_str();
  c->add_option("--motion", a->motion,
                "camera motion over a synthetic or IMAGE scene: pan (smooth random walk) | slow "
                "(<= 0.25 px/frame) | stopgo (still, then moving, repeated) | jitter (hovering "
                "shake) | zoom (forward motion) | still (fixed camera, moving --objects)")
      ->check(CLI::IsMember({"pan", "slow", "stopgo", "jitter", "zoom", "still"}))
      ->capture_default_str();
  c->add_option("--objects", a->p.objects,
                "motion still: number of people/vehicles crossing the view, 0..64 (default 4)");
  c->add_option("--stop-frames", a->p.stop_frames, "motion stopgo: frames still per cycle")
      ->capture_default_str();
  c->add_option("--go-frames", a->p.go_frames, "motion stopgo: frames moving per cycle")
      ->capture_default_str();
  c->add_option("--jitter-amplitude", a->p.jitter_amplitude,
                "motion jitter: largest shake about the fixed point, pixels")
      ->capture_default_str();
  c->add_option("--zoom-rate", a->p.zoom_rate,
                "motion zoom: magnification growth per frame (scale 1 + rate*k)")
      ->capture_default_str();
  c->add_option("--ghost-stare", a->p.ghost_stare_start,
                "ghost scenario: first frame of the stare at the hot object")
      ->capture_default_str();
  c->add_option("--ghost-leave", a->p.ghost_leave,
                "ghost scenario: first frame without the object (camera still staring)")
      ->capture_default_str();
  c->add_option("--ghost-resume", a->p.ghost_resume, "ghost scenario: first frame of renewed panning")
      ->capture_default_str();
  c->add_option("--fpn-template", a->fpn_template,
                "a real flat-field frame whose pattern is added to the bias (e.g. a Seek ffc PNG)");
  c->add_option("--seed", a->p.seed, "random seed")->capture_default_str();
  c->add_option("-o,--output", a->raw_out, "raw sequence to write (u16: .npy, .tif, raw, folder/)")
      ->required();
  c->add_option("--truth", a->truth_out, "truth sequence to write (float32 where the format allows)")
      ->required();
  a->raw.add(c, "Raw scene input");
  c->callback([a] {
    const SimulateSummary s = run_simulate_job(*a, true);
    std::fprintf(stderr, "irnuc simulate: %lld frames %dx%d, %d bits -> %s (truth %s)\n",
                 static_cast<long long>(s.frames), s.width, s.height, s.bits, a->raw_out.c_str(),
                 a->truth_out.c_str());
  });
}

CommandRegistrar reg(20, add);

}  // namespace
}  // namespace irnuc::cli
