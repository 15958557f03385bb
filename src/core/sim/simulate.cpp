// SPDX-License-Identifier: Apache-2.0
// Simulation parameters (defaults, table, validation) and the Simulator that renders the frames.
#include "irnuc/simulate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "irnuc/error.hpp"
#include "irnuc/number_text.hpp"
#include "sim/sim_lowfreq.hpp"
#include "sim/sim_motion.hpp"
#include "sim/sim_random.hpp"
#include "sim/sim_scene.hpp"

namespace irnuc {

using detail::CameraPath;
using detail::kBands;
using detail::kDrift;
using detail::kFpn;
using detail::kNoise;
using detail::kObjects;
using detail::kPath;
using detail::kShading;
using detail::kShake;
using detail::kShakeFastPeriod;
using detail::kShakeFastShare;
using detail::kShakeSlowPeriod;
using detail::kShakeSlowShare;
using detail::kSlowScale;
using detail::kWorld;
using detail::make_objects;
using detail::MovingObject;
using detail::paint_objects;
using detail::procedural_world;
using detail::Rng;
using detail::Shake;
using detail::stopgo_time;
using detail::stream_seed;

namespace {

// Limits that depend on other fields (the table holds each field's own range).
void check_range(const char* name, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi))
    throw InvalidArgument(std::string("simulate: ") + name + " = " + format_number(v) +
                          " is outside [" + format_number(lo) + ", " + format_number(hi) + "]");
}

void check_range_ll(const char* name, long long v, long long lo, long long hi) {
  if (v < lo || v > hi)
    throw InvalidArgument(std::string("simulate: ") + name + " = " + std::to_string(v) +
                          " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

}  // namespace

const char* motion_name(Motion m) noexcept {
  switch (m) {
    case Motion::pan: return "pan";
    case Motion::slow: return "slow";
    case Motion::stopgo: return "stopgo";
    case Motion::jitter: return "jitter";
    case Motion::zoom: return "zoom";
    case Motion::still: return "still";
  }
  return "?";
}

std::vector<std::string> motion_names() {
  std::vector<std::string> v;
  for (Motion m :
       {Motion::pan, Motion::slow, Motion::stopgo, Motion::jitter, Motion::zoom, Motion::still})
    v.emplace_back(motion_name(m));
  return v;
}

std::vector<std::string> scenario_names() {
  std::vector<std::string> v;
  for (Scenario s : {Scenario::pan, Scenario::ghost, Scenario::drift, Scenario::stripes})
    v.emplace_back(scenario_name(s));
  return v;
}

Motion parse_motion(const std::string& s) {
  for (Motion v :
       {Motion::pan, Motion::slow, Motion::stopgo, Motion::jitter, Motion::zoom, Motion::still})
    if (s == motion_name(v)) return v;
  throw InvalidArgument("unknown motion '" + s +
                        "' (expected pan, slow, stopgo, jitter, zoom or still)");
}

const char* scenario_name(Scenario s) noexcept {
  switch (s) {
    case Scenario::pan: return "pan";
    case Scenario::ghost: return "ghost";
    case Scenario::drift: return "drift";
    case Scenario::stripes: return "stripes";
  }
  return "?";
}

Scenario parse_scenario(const std::string& s) {
  for (Scenario v : {Scenario::pan, Scenario::ghost, Scenario::drift, Scenario::stripes})
    if (s == scenario_name(v)) return v;
  throw InvalidArgument("unknown scenario '" + s + "' (expected pan, ghost, drift or stripes)");
}

double working_low(int bits) noexcept { return 0.25 * std::ldexp(1.0, bits); }
double working_high(int bits) noexcept { return 0.70 * std::ldexp(1.0, bits); }

SimulationParams SimulationParams::resolved() const {
  SimulationParams r = *this;
  const double s = std::ldexp(1.0, bits - 16);
  const bool stripes = scenario == Scenario::stripes, drift = scenario == Scenario::drift;
  if (!r.bias_sigma) r.bias_sigma = 1000 * s;
  if (!r.col_stripe_sigma) r.col_stripe_sigma = stripes ? 250 * s : 0.0;
  if (!r.row_stripe_sigma) r.row_stripe_sigma = stripes ? 150 * s : 0.0;
  if (!r.noise_sigma) r.noise_sigma = 4 * s;
  if (!r.drift_alpha) r.drift_alpha = drift ? 0.998 : 1.0;
  if (!r.drift_beta) r.drift_beta = drift ? 0.998 : 1.0;
  if (!r.bias_ramp) r.bias_ramp = drift ? 0.5 * s : 0.0;
  if (!r.objects) r.objects = motion == Motion::still ? 4 : 0;
  if (r.no_pattern) {
    r.gain_sigma = 0;
    r.bias_sigma = r.col_stripe_sigma = r.row_stripe_sigma = 0.0;
    r.drift_alpha = r.drift_beta = 1.0;
    r.bias_ramp = 0.0;
    r.shading_sigma = r.bands_sigma = 0;
  }
  return r;
}

const ParamTable<SimulationParams>& SimulationParams::table() {
  using P = SimulationParams;
  static const ParamTable<P> t = [] {
    const auto is = [](Motion m) { return [m](const P& p) { return p.motion == m; }; };
    const auto ghost = [](const P& p) { return p.scenario == Scenario::ghost; };
    ParamTable<P> tab;
    tab.add("frames", &P::frames, 1, 1e12, "sequence length, frames");
    tab.add("bits", &P::bits, 8, 16, "raw bit depth; raw values are clipped to [0, 2^bits - 1]");
    tab.add("gain-sigma", &P::gain_sigma, 0, 0.5, "std of the per-pixel gain around 1");
    // A std in DN, checked against 2^bits once the bit depth is known.
    const auto dn_sigma = [&tab](const char* name, std::optional<double> P::*field,
                                 const std::string& of, const char* auto_rule) {
      tab.add(name, field, 0, 65536, "std of " + of + ", DN (at most 2^bits)", auto_rule);
    };
    dn_sigma("bias-sigma", &P::bias_sigma, "the per-pixel bias",
             "1000 * s, s = 2^bits / 65536 (1000 DN at 16 bits)");
    dn_sigma("col-stripe-sigma", &P::col_stripe_sigma, "a per-column bias",
             "250 * s for the stripes scenario, else 0");
    dn_sigma("row-stripe-sigma", &P::row_stripe_sigma, "a per-row bias",
             "150 * s for the stripes scenario, else 0");
    dn_sigma("noise-sigma", &P::noise_sigma, "the temporal (readout) noise", "4 * s");
    tab.add("drift-alpha", &P::drift_alpha, 0, 1,
            "Gauss-Markov gain drift parameter (1 = no drift; the stationary std stays gain-sigma)",
            "0.998 for the drift scenario, else 1");
    tab.add("drift-beta", &P::drift_beta, 0, 1,
            "Gauss-Markov bias drift parameter of the per-pixel bias and the stripes (1 = none)",
            "0.998 for the drift scenario, else 1");
    tab.add("bias-ramp", &P::bias_ramp, -65536, 65536,
            "global bias added per frame, DN/frame (|value| at most 2^bits)",
            "0.5 * s for the drift scenario, else 0");
    tab.add("fpn-template-scale", &P::fpn_template_scale, -1e9, 1e9,
            "multiplier of the real fixed-pattern template (--fpn-template), mean removed");
    tab.add("pan-speed", &P::pan_speed, 0, 64,
            "camera speed scale, pixels/frame per axis, of the pan, slow and stopgo paths")
        .used_if(
            [](const P& p) {
              return p.motion == Motion::pan || p.motion == Motion::slow ||
                     p.motion == Motion::stopgo;
            },
            "unless motion is pan, slow or stopgo");
    // The ghost scenario's timeline, frame numbers.
    const auto ghost_frame = [&tab, ghost](const char* name, long long P::*field,
                                           const char* what) {
      tab.add(name, field, 1, 1e12, std::string("ghost scenario: first frame ") + what)
          .used_if(ghost, "unless scenario = ghost");
    };
    ghost_frame("ghost-stare-start", &P::ghost_stare_start, "of the stare at the hot object");
    ghost_frame("ghost-leave", &P::ghost_leave, "without the object (camera still staring)");
    ghost_frame("ghost-resume", &P::ghost_resume, "of renewed panning");
    tab.add("seed", &P::seed, 0, 9007199254740992.0,
            "random seed (every random stream derives from it)");
    tab.add("stop-frames", &P::stop_frames, 1, 1e9,
            "motion stopgo: frames the camera stands still per cycle")
        .used_if(is(Motion::stopgo), "unless motion = stopgo");
    tab.add("go-frames", &P::go_frames, 4, 1e9, "motion stopgo: frames the camera moves per cycle")
        .used_if(is(Motion::stopgo), "unless motion = stopgo");
    tab.add("jitter-amplitude", &P::jitter_amplitude, 0, 32,
            "motion jitter: largest distance of the shaking camera from its fixed point, pixels")
        .used_if(is(Motion::jitter), "unless motion = jitter");
    tab.add("zoom-rate", &P::zoom_rate, 0, 0.05,
            "motion zoom: magnification growth per frame (scale 1 + rate * k, at most 16)")
        .used_if(is(Motion::zoom), "unless motion = zoom");
    tab.add("objects", &P::objects, 0, 64,
            "motion still: number of people and vehicles crossing the fixed view",
            "4 with motion = still, else 0")
        .used_if(is(Motion::still), "unless motion = still");
    const auto patterned = [](const P& p) { return !p.no_pattern; };
    tab.add("shading-sigma", &P::shading_sigma, 0, 65536,
            "std of a smooth low-frequency offset shading added to the bias, DN (at most 2^bits; "
            "0 = none)")
        .used_if(patterned, "with no-pattern");
    tab.add("shading-cell", &P::shading_cell, 2, 4096,
            "knot spacing of the shading, pixels (its autocorrelation is about 1/2 at one cell)")
        .used_if([](const P& p) { return !p.no_pattern && p.shading_sigma > 0; },
                 "without shading-sigma");
    tab.add("bands-sigma", &P::bands_sigma, 0, 65536,
            "std of wide column bands (rows: half of it) added to the bias, DN (at most 2^bits; "
            "0 = none)")
        .used_if(patterned, "with no-pattern");
    tab.add("bands-width", &P::bands_width, 2, 4096, "knot spacing of the bands, pixels")
        .used_if([](const P& p) { return !p.no_pattern && p.bands_sigma > 0; },
                 "without bands-sigma");
    tab.flag("no-pattern", &P::no_pattern,
             "the null test: gain 1, bias 0, no stripes, drift, ramp, shading or bands; raw = "
             "truth + temporal noise, quantised");
    return tab;
  }();
  return t;
}

void SimulationParams::validate() const {
  table().validate("simulate", *this);
  const SimulationParams r = resolved();
  const double full = std::ldexp(1.0, bits);
  check_range_ll("width", width, 8, 4096);
  check_range_ll("height", height, 8, 4096);
  check_range("bias-sigma", *r.bias_sigma, 0, full);
  check_range("col-stripe-sigma", *r.col_stripe_sigma, 0, full);
  check_range("row-stripe-sigma", *r.row_stripe_sigma, 0, full);
  check_range("noise-sigma", *r.noise_sigma, 0, full);
  check_range("bias-ramp", *r.bias_ramp, -full, full);
  check_range("shading-sigma", r.shading_sigma, 0, full);
  check_range("bands-sigma", r.bands_sigma, 0, full);
  if (*r.objects > 0 && motion != Motion::still)
    throw InvalidArgument(
        "simulate: objects = " + std::to_string(*r.objects) +
        " needs motion = still (objects cross a fixed view), not motion = " + motion_name(motion));
  if (motion == Motion::zoom && zoom_rate * static_cast<double>(frames - 1) > 15)
    throw InvalidArgument("simulate: zoom-rate = " + format_number(zoom_rate) +
                          " magnifies the last of " + std::to_string(frames) + " frames " +
                          format_number(1 + zoom_rate * static_cast<double>(frames - 1)) +
                          " times; it must stay <= 16 (zoom-rate * (frames - 1) <= 15)");
  if (scenario == Scenario::ghost && motion != Motion::pan)
    throw InvalidArgument(std::string("simulate: motion = ") + motion_name(motion) +
                          " does not apply to the ghost scenario (it has its own pan, stare, "
                          "pan path); use motion = pan");
  if (scenario == Scenario::ghost) {
    // The timeline (stare, leave, resume) must fit the sequence: say so in those terms, not as
    // an empty range of one parameter.
    if (ghost_leave > frames - 1 || ghost_stare_start + 1 > frames - 1)
      throw InvalidArgument(
          "simulate: the ghost scenario's object leaves at frame " + std::to_string(ghost_leave) +
          " (ghost-leave), after a stare from frame " + std::to_string(ghost_stare_start) +
          " (ghost-stare-start), but there are only " + std::to_string(frames) +
          " frames: give at least " +
          std::to_string(std::max(ghost_leave, ghost_stare_start + 1) + 1) +
          " frames, or a ghost-stare-start < ghost-leave < frames (e.g. --ghost-stare-start " +
          std::to_string(std::max(1LL, frames / 4)) + " --ghost-leave " +
          std::to_string(frames / 2) + " --ghost-resume " + std::to_string(frames * 3 / 4) + ")");
    check_range_ll("ghost-leave", ghost_leave, ghost_stare_start + 1, frames - 1);
    check_range_ll("ghost-resume", ghost_resume, ghost_leave,
                   std::numeric_limits<long long>::max());
  }
}

struct Simulator::Impl {
  SimulationParams p;
  SceneSource source = SceneSource::synthetic;
  long long k = 0;  // index of the next frame
  double lo = 0, hi = 0;
  std::uint16_t maxv = 0;

  // Scene (world or rescaled image) with one replicated extra column and row, so bilinear
  // sampling at the far edge may read one past it (with weight 0).
  std::vector<float> scene;
  int sw = 0, sh = 0;
  std::size_t sstride = 0;
  double range_x = 0, range_y = 0;  // camera excursion, scene pixels
  double cam_x = 0, cam_y = 0;

  // Camera path: uniform cubic B-spline over a reflected random walk of control points.
  CameraPath path;
  // The fixed point of jitter, zoom and still (the path's start), and the zoom's magnification.
  double home_x = 0, home_y = 0, zoom_scale = 1;
  Rng shake_rng;
  Shake shake_fast, shake_slow;
  // zoom: per-column and per-row source index and fraction of the current frame.
  std::vector<int> zix, ziy;
  std::vector<double> zfx, zfy;
  // still: the moving objects and the mask of the pixels they touch in the current frame.
  std::vector<MovingObject> objects;
  Frame<std::uint8_t> obj_mask;

  // Nonuniformity: gain A and total bias B (exposed), per-pixel Gauss–Markov bias part,
  // column and row stripes, template.
  Frame<float> gain, bias;
  std::vector<float> bpix, col, row, tmpl;
  std::vector<float> lowfreq;             // shading + bands (fixed), empty when both are 0
  double qa = 0, qb = 0, qc = 0, qr = 0;  // driving-noise stds
  Rng fpn_rng, drift_rng, noise_rng;

  bool has_ghost = false;
  GhostInfo ghost{};
  Frame<std::uint8_t> mask;

  // Path time: the ghost scenario freezes the camera over [stare_start, resume).
  double path_time(long long f) const {
    if (p.motion == Motion::stopgo) return stopgo_time(f, p.stop_frames, p.go_frames);
    if (p.scenario != Scenario::ghost || f < p.ghost_stare_start) return static_cast<double>(f);
    if (f < p.ghost_resume) return static_cast<double>(p.ghost_stare_start);
    return static_cast<double>(f - (p.ghost_resume - p.ghost_stare_start));
  }

  // Camera position of frame f; f never decreases between calls.
  void camera(long long f) {
    if (source == SceneSource::external) return;
    switch (p.motion) {
      case Motion::pan:
      case Motion::slow:
      case Motion::stopgo: break;
      case Motion::jitter: {
        double fx = 0, fy = 0, sx = 0, sy = 0;
        shake_fast.at(f, shake_rng, fx, fy);
        shake_slow.at(f, shake_rng, sx, sy);
        cam_x = std::clamp(home_x + (fx + sx), 0.0, range_x);
        cam_y = std::clamp(home_y + (fy + sy), 0.0, range_y);
        return;
      }
      case Motion::zoom: {
        zoom_scale = 1 + p.zoom_rate * static_cast<double>(f);
        const double hw = 0.5 * p.width, hh = 0.5 * p.height;
        cam_x = home_x + hw - hw / zoom_scale;
        cam_y = home_y + hh - hh / zoom_scale;
        for (int x = 0; x < p.width; ++x) {
          const double sxp = (home_x + hw) + (x + 0.5 - hw) / zoom_scale - 0.5;
          const int i = std::clamp(static_cast<int>(std::floor(sxp)), 0, sw - 1);
          zix[static_cast<std::size_t>(x)] = i;
          zfx[static_cast<std::size_t>(x)] = std::clamp(sxp - i, 0.0, 1.0);
        }
        for (int y = 0; y < p.height; ++y) {
          const double syp = (home_y + hh) + (y + 0.5 - hh) / zoom_scale - 0.5;
          const int i = std::clamp(static_cast<int>(std::floor(syp)), 0, sh - 1);
          ziy[static_cast<std::size_t>(y)] = i;
          zfy[static_cast<std::size_t>(y)] = std::clamp(syp - i, 0.0, 1.0);
        }
        return;
      }
      case Motion::still:
        cam_x = home_x;
        cam_y = home_y;
        return;
    }
    path.at(path_time(f), range_x, range_y, cam_x, cam_y);
  }

  void set_scene(const std::vector<double>& v, int w, int h, double vmin, double vmax) {
    sw = w;
    sh = h;
    sstride = static_cast<std::size_t>(w) + 1;
    scene.assign(sstride * (static_cast<std::size_t>(h) + 1), 0.0f);
    const double scale = vmax > vmin ? (hi - lo) / (vmax - vmin) : 0.0;
    const double base = vmax > vmin ? lo : 0.5 * (lo + hi);
    for (int y = 0; y <= h; ++y)
      for (int x = 0; x <= w; ++x) {
        const std::size_t src =
            static_cast<std::size_t>(std::min(y, h - 1)) * w + std::min(x, w - 1);
        scene[static_cast<std::size_t>(y) * sstride + x] =
            static_cast<float>(base + (v[src] - vmin) * scale);
      }
    range_x = sw - p.width;
    range_y = sh - p.height;
  }

  void render(FrameView<float> truth) {
    if (p.motion == Motion::zoom) {
      render_zoom(truth);
      return;
    }
    const int ix = static_cast<int>(std::floor(cam_x)), iy = static_cast<int>(std::floor(cam_y));
    const double fx = cam_x - ix, fy = cam_y - iy;
    for (int y = 0; y < p.height; ++y) {
      const float* r0 = &scene[static_cast<std::size_t>(iy + y) * sstride + ix];
      const float* r1 = r0 + sstride;
      float* o = truth.row(y);
      for (int x = 0; x < p.width; ++x) {
        const double top = r0[x] + fx * (static_cast<double>(r0[x + 1]) - r0[x]);
        const double bot = r1[x] + fx * (static_cast<double>(r1[x + 1]) - r1[x]);
        o[x] = static_cast<float>(top + fy * (bot - top));
      }
    }
    if (has_ghost && k >= ghost.stare_start && k < ghost.leave) {
      const float v = static_cast<float>(ghost.value);
      for (int y = ghost.y; y < ghost.y + ghost.height; ++y)
        for (int x = ghost.x; x < ghost.x + ghost.width; ++x)
          if (mask(x, y)) truth(x, y) = v;
    }
    if (!objects.empty()) render_objects(truth);
  }

  void render_zoom(FrameView<float> truth) const {
    for (int y = 0; y < p.height; ++y) {
      const float* r0 =
          &scene[static_cast<std::size_t>(ziy[static_cast<std::size_t>(y)]) * sstride];
      const float* r1 = r0 + sstride;
      const double fy = zfy[static_cast<std::size_t>(y)];
      float* o = truth.row(y);
      for (int x = 0; x < p.width; ++x) {
        const int i = zix[static_cast<std::size_t>(x)];
        const double fx = zfx[static_cast<std::size_t>(x)];
        const double top = r0[i] + fx * (static_cast<double>(r0[i + 1]) - r0[i]);
        const double bot = r1[i] + fx * (static_cast<double>(r1[i + 1]) - r1[i]);
        o[x] = static_cast<float>(top + fy * (bot - top));
      }
    }
  }

  // Paints the objects of frame k over the background and records the pixels they touch.
  void render_objects(FrameView<float> truth) {
    paint_objects(objects, k, p.width, p.height, truth, obj_mask);
  }

  // Total bias of frame f into `bias`.
  void update_bias(long long f) {
    const double ramp = *p.bias_ramp * static_cast<double>(f);
    for (int y = 0; y < p.height; ++y)
      for (int x = 0; x < p.width; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * p.width + x;
        double b = static_cast<double>(bpix[i]) + col[x] + row[y] + ramp;
        if (!tmpl.empty()) b += tmpl[i];
        if (!lowfreq.empty()) b += lowfreq[i];
        bias.data()[i] = static_cast<float>(b);
      }
  }

  // Gauss–Markov step from frame k−1 to frame k.
  void drift_step() {
    const double a = *p.drift_alpha, b = *p.drift_beta;
    float* g = gain.data();
    if (a < 1)
      for (std::size_t i = 0; i < gain.pixels(); ++i)
        g[i] = static_cast<float>(a * (g[i] - 1.0) + 1.0 + qa * drift_rng.normal());
    if (b < 1) {
      for (float& v : bpix) v = static_cast<float>(b * v + qb * drift_rng.normal());
      for (float& v : col) v = static_cast<float>(b * v + qc * drift_rng.normal());
      for (float& v : row) v = static_cast<float>(b * v + qr * drift_rng.normal());
    }
  }

  void quantise(ConstView<float> truth, FrameView<std::uint16_t> raw) {
    const double sv = *p.noise_sigma, top = maxv;
    for (int y = 0; y < p.height; ++y) {
      const float* t = truth.row(y);
      const float* g = gain.data() + static_cast<std::size_t>(y) * p.width;
      const float* b = bias.data() + static_cast<std::size_t>(y) * p.width;
      std::uint16_t* o = raw.row(y);
      for (int x = 0; x < p.width; ++x) {
        double v = static_cast<double>(g[x]) * t[x] + b[x];
        if (sv > 0) v += sv * noise_rng.normal();
        double q = std::floor(v + 0.5);
        if (!(q >= 0)) q = 0;  // also maps NaN to 0
        if (q > top) q = top;
        o[x] = static_cast<std::uint16_t>(q);
      }
    }
  }

  void begin_frame() {
    if (k > 0) {
      drift_step();
      update_bias(k);
    }
    camera(k);
  }
};

Simulator::Simulator(const SimulationParams& params, SceneSource source, ConstView<float> image,
                     ConstView<float> fpn_template)
    : impl_(std::make_unique<Impl>()) {
  params.validate();
  Impl& m = *impl_;
  m.p = params.resolved();
  const SimulationParams& p = m.p;
  m.source = source;
  m.lo = working_low(p.bits);
  m.hi = working_high(p.bits);
  m.maxv = static_cast<std::uint16_t>((1u << p.bits) - 1);
  const int w = p.width, h = p.height;

  if (source != SceneSource::image && !image.empty())
    throw InvalidArgument("Simulator: an image is only used with SceneSource::image");
  if (p.scenario == Scenario::ghost && source == SceneSource::external)
    throw InvalidArgument("Simulator: the ghost scenario needs a synthetic or image scene source");
  if (p.motion != Motion::pan && source == SceneSource::external)
    throw InvalidArgument(std::string("Simulator: motion = ") + motion_name(p.motion) +
                          " needs a synthetic or image scene source (an external truth sequence "
                          "brings its own motion)");
  if (p.no_pattern && !fpn_template.empty())
    throw InvalidArgument("Simulator: no-pattern (the null test) takes no fpn template");
  if (!fpn_template.empty() && (fpn_template.width != w || fpn_template.height != h))
    throw InvalidArgument("Simulator: fpn template is " + std::to_string(fpn_template.width) + "x" +
                          std::to_string(fpn_template.height) + " but frames are " +
                          std::to_string(w) + "x" + std::to_string(h));

  if (source == SceneSource::synthetic) {
    Rng world_rng(stream_seed(p.seed, kWorld));
    // The camera may wander up to twice the frame size (at least 64, at most 512 pixels).
    const int W = w + std::clamp(2 * w, 64, 512), H = h + std::clamp(2 * h, 64, 512);
    const std::vector<double> f = procedural_world(W, H, world_rng);
    const auto [mn, mx] = std::minmax_element(f.begin(), f.end());
    m.set_scene(f, W, H, *mn, *mx);
  } else if (source == SceneSource::image) {
    if (image.empty()) throw InvalidArgument("Simulator: SceneSource::image needs an image");
    const bool fixed_view = p.motion == Motion::zoom || p.motion == Motion::still;
    if (image.width < w || image.height < h ||
        (!fixed_view && image.width == w && image.height == h))
      throw InvalidArgument("Simulator: the image (" + std::to_string(image.width) + "x" +
                            std::to_string(image.height) + ") must be at least the frame size (" +
                            std::to_string(w) + "x" + std::to_string(h) + ")" +
                            (fixed_view ? std::string()
                                        : std::string(" and larger in one dimension, to move "
                                                      "over it (motion = ") +
                                              motion_name(p.motion) + ")"));
    std::vector<double> v(image.pixels());
    double mn = std::numeric_limits<double>::infinity(), mx = -mn;
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x) {
        const double d = image(x, y);
        if (!std::isfinite(d))
          throw DataError("Simulator: image has a non-finite value at (" + std::to_string(x) +
                          ", " + std::to_string(y) + ")");
        v[static_cast<std::size_t>(y) * image.width + x] = d;
        mn = std::min(mn, d);
        mx = std::max(mx, d);
      }
    m.set_scene(v, image.width, image.height, mn, mx);
  }

  // Camera path: start at rest on an integer position in the middle of the excursion.
  m.path.rng = Rng(stream_seed(p.seed, kPath));
  m.path.speed_scale = p.motion == Motion::slow ? p.pan_speed * kSlowScale : p.pan_speed;
  const double sx = std::floor(m.range_x / 2), sy = std::floor(m.range_y / 2);
  m.home_x = sx;
  m.home_y = sy;
  if (p.motion == Motion::jitter) {
    m.shake_rng = Rng(stream_seed(p.seed, kShake));
    m.shake_fast.start(m.shake_rng, kShakeFastPeriod, kShakeFastShare * p.jitter_amplitude);
    m.shake_slow.start(m.shake_rng, kShakeSlowPeriod, kShakeSlowShare * p.jitter_amplitude);
  }
  if (p.motion == Motion::zoom) {
    m.zix.resize(static_cast<std::size_t>(w));
    m.zfx.resize(static_cast<std::size_t>(w));
    m.ziy.resize(static_cast<std::size_t>(h));
    m.zfy.resize(static_cast<std::size_t>(h));
  }
  if (*p.objects > 0) {
    Rng orng(stream_seed(p.seed, kObjects));
    m.objects = make_objects(orng, *p.objects, w, h, m.lo, m.hi);
    m.obj_mask = Frame<std::uint8_t>(w, h);
  }
  m.path.start(sx, sy, m.range_x, m.range_y);

  // Initial fixed pattern; every draw is made whatever the sigmas, so that changing one
  // sigma does not change the other components.
  m.fpn_rng = Rng(stream_seed(p.seed, kFpn));
  m.drift_rng = Rng(stream_seed(p.seed, kDrift));
  m.noise_rng = Rng(stream_seed(p.seed, kNoise));
  m.gain = Frame<float>(w, h);
  m.bias = Frame<float>(w, h);
  m.bpix.resize(m.gain.pixels());
  m.col.resize(static_cast<std::size_t>(w));
  m.row.resize(static_cast<std::size_t>(h));
  for (std::size_t i = 0; i < m.gain.pixels(); ++i)
    m.gain.data()[i] = static_cast<float>(1 + p.gain_sigma * m.fpn_rng.normal());
  for (float& v : m.bpix) v = static_cast<float>(*p.bias_sigma * m.fpn_rng.normal());
  for (float& v : m.col) v = static_cast<float>(*p.col_stripe_sigma * m.fpn_rng.normal());
  for (float& v : m.row) v = static_cast<float>(*p.row_stripe_sigma * m.fpn_rng.normal());
  m.qa = std::sqrt(1 - *p.drift_alpha * *p.drift_alpha) * p.gain_sigma;
  const double qbeta = std::sqrt(1 - *p.drift_beta * *p.drift_beta);
  m.qb = qbeta * *p.bias_sigma;
  m.qc = qbeta * *p.col_stripe_sigma;
  m.qr = qbeta * *p.row_stripe_sigma;

  if (!fpn_template.empty()) {
    double mean = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double d = fpn_template(x, y);
        if (!std::isfinite(d))
          throw DataError("Simulator: fpn template has a non-finite value at (" +
                          std::to_string(x) + ", " + std::to_string(y) + ")");
        mean += d;
      }
    mean /= static_cast<double>(fpn_template.pixels());
    m.tmpl.resize(m.gain.pixels());
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        m.tmpl[static_cast<std::size_t>(y) * w + x] =
            static_cast<float>((fpn_template(x, y) - mean) * p.fpn_template_scale);
  }
  if (p.shading_sigma > 0 || p.bands_sigma > 0) {
    std::vector<double> lf(m.gain.pixels(), 0.0);
    if (p.shading_sigma > 0) {
      Rng r(stream_seed(p.seed, kShading));
      lf = detail::smooth_plane(w, h, p.shading_cell, p.shading_sigma, r);
    }
    if (p.bands_sigma > 0) {
      Rng r(stream_seed(p.seed, kBands));
      const std::vector<double> cb = detail::smooth_profile(w, p.bands_width, p.bands_sigma, r);
      const std::vector<double> rb =
          detail::smooth_profile(h, p.bands_width, 0.5 * p.bands_sigma, r);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          lf[static_cast<std::size_t>(y) * w + x] +=
              cb[static_cast<std::size_t>(x)] + rb[static_cast<std::size_t>(y)];
    }
    m.lowfreq.assign(lf.begin(), lf.end());
  }
  m.update_bias(0);

  if (p.scenario == Scenario::ghost) {
    // A hot, hard-edged upright ellipse (a person-sized object) right of the frame centre.
    m.mask = Frame<std::uint8_t>(w, h);
    const double ecx = 0.6 * w, ecy = 0.55 * h;
    const double ax = std::max(2.0, 0.08 * w), ay = std::max(3.0, 0.18 * h);
    int x0 = w, y0 = h, x1 = -1, y1 = -1;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double u = (x + 0.5 - ecx) / ax, v = (y + 0.5 - ecy) / ay;
        if (u * u + v * v <= 1) {
          m.mask(x, y) = 1;
          x0 = std::min(x0, x);
          y0 = std::min(y0, y);
          x1 = std::max(x1, x);
          y1 = std::max(y1, y);
        }
      }
    m.has_ghost = true;
    m.ghost = GhostInfo{p.ghost_stare_start, p.ghost_leave, p.ghost_resume, x0,           y0,
                        x1 - x0 + 1,         y1 - y0 + 1,   m.hi,           m.mask.view()};
  }
  m.camera(0);
}

Simulator::~Simulator() = default;
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;

int Simulator::width() const noexcept { return impl_->p.width; }
int Simulator::height() const noexcept { return impl_->p.height; }
int Simulator::bits() const noexcept { return impl_->p.bits; }
std::uint16_t Simulator::max_value() const noexcept { return impl_->maxv; }
const SimulationParams& Simulator::params() const noexcept { return impl_->p; }
SceneSource Simulator::source() const noexcept { return impl_->source; }
long long Simulator::frame_index() const noexcept { return impl_->k; }
ConstView<float> Simulator::gain() const noexcept { return impl_->gain.view(); }
ConstView<float> Simulator::bias() const noexcept { return impl_->bias.view(); }
double Simulator::camera_x() const noexcept { return impl_->cam_x; }
double Simulator::camera_y() const noexcept { return impl_->cam_y; }
double Simulator::camera_scale() const noexcept { return impl_->zoom_scale; }
ConstView<std::uint8_t> Simulator::object_mask() const noexcept { return impl_->obj_mask.view(); }
const GhostInfo* Simulator::ghost() const noexcept {
  return impl_->has_ghost ? &impl_->ghost : nullptr;
}

namespace {
template <class A, class B>
void check_frame_shapes(const char* fn, const A& a, const B& b, int w, int h) {
  if (a.width != w || a.height != h || b.width != w || b.height != h || a.empty() || b.empty())
    throw InvalidArgument(std::string("Simulator::") + fn + ": truth is " +
                          std::to_string(a.width) + "x" + std::to_string(a.height) + " and raw " +
                          std::to_string(b.width) + "x" + std::to_string(b.height) +
                          " but the simulation is " + std::to_string(w) + "x" + std::to_string(h));
}
}  // namespace

bool Simulator::next(FrameView<float> truth, FrameView<std::uint16_t> raw) {
  Impl& m = *impl_;
  if (m.source == SceneSource::external)
    throw InvalidArgument("Simulator::next: the scene source is external; use corrupt()");
  if (m.k >= m.p.frames) return false;
  check_frame_shapes("next", truth, raw, m.p.width, m.p.height);
  m.begin_frame();
  m.render(truth);
  m.quantise(truth, raw);
  ++m.k;
  return true;
}

bool Simulator::corrupt(ConstView<float> truth, FrameView<std::uint16_t> raw) {
  Impl& m = *impl_;
  if (m.source != SceneSource::external)
    throw InvalidArgument("Simulator::corrupt: only for an external scene source; use next()");
  if (m.k >= m.p.frames) return false;
  check_frame_shapes("corrupt", truth, raw, m.p.width, m.p.height);
  for (int y = 0; y < truth.height; ++y)
    for (int x = 0; x < truth.width; ++x)
      if (!std::isfinite(truth(x, y)))
        throw DataError("Simulator::corrupt: non-finite truth at (" + std::to_string(x) + ", " +
                            std::to_string(y) + ")",
                        ErrorContext{"", m.k});
  m.begin_frame();
  m.quantise(truth, raw);
  ++m.k;
  return true;
}

}  // namespace irnuc
