// Simulated sequences with a known truth: procedural or caller-supplied scenes, camera motion
// profiles and moving objects, Gauss–Markov gain/bias nonuniformity, temporal noise and
// quantisation.
#include "irnuc/simulate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "irnuc/error.hpp"

namespace irnuc {
namespace {

constexpr long long kPathPeriod = 50;  // frames between camera-path control points
// slow: per-axis speed scale, so that the Euclidean speed stays ≤ 0.25·pan_speed.
constexpr double kSlowScale = 0.25 * 0.70710678118654752440;
// jitter: periods (frames) and shares of the amplitude of the fast and the slow shake.
constexpr long long kShakeFastPeriod = 4, kShakeSlowPeriod = 32;
constexpr double kShakeFastShare = 0.4, kShakeSlowShare = 0.6;

// Independent random streams, so that e.g. changing the noise level keeps the same scene and
// the same fixed pattern.
enum Stream : std::uint64_t {
  kWorld = 1, kPath = 2, kFpn = 3, kDrift = 4, kNoise = 5, kObjects = 6, kShake = 7
};

std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream) {
  // SplitMix64 finaliser: decorrelates nearby seeds before they reach the Mersenne Twister.
  std::uint64_t z = seed + stream * 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Natural logarithm of a finite x > 0 from frexp (exact) and the series
// ln m = 2·atanh(z), z = (m−1)/(m+1), |z| ≤ 0.172: only basic IEEE arithmetic, so the result
// does not depend on the platform's libm.
double log_pos(double x) {
  int e = 0;
  double m = std::frexp(x, &e);  // x = m·2^e, m in [0.5, 1)
  if (m < 0.70710678118654752440) {
    m *= 2;
    --e;
  }
  const double z = (m - 1) / (m + 1);
  const double z2 = z * z;
  double s = 1.0 / 25;  // z2^12 / 25 ≈ 4e-21: below double precision of the sum
  for (int k = 11; k >= 0; --k) s = s * z2 + 1.0 / (2 * k + 1);
  return 2 * z * s + e * 0.69314718055994530942;
}

// Uniform and normal variates from a std::mt19937_64 (whose output sequence the standard
// fixes); the normal is Marsaglia's polar method.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) : mt_(seed) {}
  /// Uniform in the open interval (0, 1).
  double uniform() { return (static_cast<double>(mt_() >> 11) + 0.5) * 0x1p-53; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2 * uniform() - 1;
      v = 2 * uniform() - 1;
      s = u * u + v * v;
    } while (s >= 1 || s == 0);
    const double f = std::sqrt(-2 * log_pos(s) / s);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }

 private:
  std::mt19937_64 mt_;
  double spare_ = 0;
  bool has_spare_ = false;
};

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

void check_range(const char* name, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi))
    throw InvalidArgument(std::string("simulation parameter ") + name + " = " + num(v) +
                          " is outside [" + num(lo) + ", " + num(hi) + "]");
}

void check_range_ll(const char* name, long long v, long long lo, long long hi) {
  if (v < lo || v > hi)
    throw InvalidArgument(std::string("simulation parameter ") + name + " = " + std::to_string(v) +
                          " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

// Uniform cubic B-spline of four control points at u in [0, 1].
double bspline(const double c[4], double u) {
  const double b0 = (1 - u) * (1 - u) * (1 - u);
  const double b1 = 3 * u * u * u - 6 * u * u + 4;
  const double b2 = -3 * u * u * u + 3 * u * u + 3 * u + 1;
  const double b3 = u * u * u;
  return (b0 * c[0] + b1 * c[1] + b2 * c[2] + b3 * c[3]) / 6;
}

// A smooth random shake: a B-spline through independent control points uniform in a disc of
// radius r (so the curve stays in the disc), `period` frames apart, starting at the centre.
struct Shake {
  double cx[4] = {}, cy[4] = {};
  long long segment = 0, period = 1;
  double radius = 0;

  void draw(Rng& rng, double& x, double& y) const {
    double u, v;
    do {
      u = rng.uniform(-1, 1);
      v = rng.uniform(-1, 1);
    } while (u * u + v * v > 1);
    x = radius * u;
    y = radius * v;
  }
  void start(Rng& rng, long long per, double r) {
    period = per;
    radius = r;
    draw(rng, cx[3], cy[3]);
  }
  // Offset at frame f; f never decreases between calls.
  void at(long long f, Rng& rng, double& ox, double& oy) {
    const long long seg = f / period;
    while (segment < seg) {
      for (int i = 0; i < 3; ++i) {
        cx[i] = cx[i + 1];
        cy[i] = cy[i + 1];
      }
      draw(rng, cx[3], cy[3]);
      ++segment;
    }
    const double u = static_cast<double>(f - seg * period) / static_cast<double>(period);
    ox = bspline(cx, u);
    oy = bspline(cy, u);
  }
};

// A moving object of the `still` motion, in frame pixels.
struct MovingObject {
  bool person = false;
  double ow = 0, oh = 0, top = 0;  // size and top edge
  double speed = 0, cycle = 0, phase = 0;
  bool rightward = true;
  double value = 0, band = 0;  // body and (vehicles) lower-band truth, DN
};

double clamp01(double v) { return v < 0 ? 0 : (v > 1 ? 1 : v); }

// Length of [a0, a1] ∩ [b0, b1], ≥ 0.
double overlap(double a0, double a1, double b0, double b1) {
  const double d = std::min(a1, b1) - std::max(a0, b0);
  return d > 0 ? d : 0;
}

double fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }

// Adds amp × smooth value noise with lattice spacing `spacing` pixels.
void add_value_noise(std::vector<double>& f, int W, int H, double spacing, double amp, Rng& rng) {
  const int nx = static_cast<int>(W / spacing) + 2, ny = static_cast<int>(H / spacing) + 2;
  std::vector<double> lat(static_cast<std::size_t>(nx) * ny);
  for (double& v : lat) v = rng.uniform(-1, 1);
  for (int y = 0; y < H; ++y) {
    const double gy = y / spacing;
    const int iy = static_cast<int>(gy);
    const double fy = fade(gy - iy);
    for (int x = 0; x < W; ++x) {
      const double gx = x / spacing;
      const int ix = static_cast<int>(gx);
      const double fx = fade(gx - ix);
      const double* l0 = &lat[static_cast<std::size_t>(iy) * nx + ix];
      const double* l1 = l0 + nx;
      const double top = l0[0] + fx * (l0[1] - l0[0]);
      const double bot = l1[0] + fx * (l1[1] - l1[0]);
      f[static_cast<std::size_t>(y) * W + x] += amp * (top + fy * (bot - top));
    }
  }
}

// The procedural thermal world in arbitrary units: a warm-ground gradient, four octaves of
// value noise (large structures down to 2-pixel texture), warm blobs, buildings with windows,
// people and thin oriented bars (sharp edges in every orientation).
std::vector<double> procedural_world(int W, int H, Rng& rng) {
  std::vector<double> f(static_cast<std::size_t>(W) * H);
  const double gx = rng.uniform(-0.25, 0.25), gy = rng.uniform(0.1, 0.4);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      f[static_cast<std::size_t>(y) * W + x] =
          0.5 + gx * (static_cast<double>(x) / W - 0.5) + gy * (static_cast<double>(y) / H - 0.5);
  add_value_noise(f, W, H, 96, 0.30, rng);
  add_value_noise(f, W, H, 24, 0.12, rng);
  // Fine texture stays weak: real thermal scenes are smooth next to the fixed pattern.
  add_value_noise(f, W, H, 6, 0.02, rng);
  add_value_noise(f, W, H, 2, 0.004, rng);

  const double area = static_cast<double>(W) * H;
  auto at = [&](int x, int y) -> double& { return f[static_cast<std::size_t>(y) * W + x]; };
  auto clampi = [](double v, int lo, int hi) {
    return std::clamp(static_cast<int>(std::floor(v)), lo, hi);
  };

  const int blobs = std::max(4, static_cast<int>(area / 8192));
  for (int i = 0; i < blobs; ++i) {
    const double cx = rng.uniform(0, W), cy = rng.uniform(0, H), r = rng.uniform(8, 40);
    const double amp = rng.uniform(0.15, 0.5);
    for (int y = clampi(cy - r, 0, H - 1); y <= clampi(cy + r, 0, H - 1); ++y)
      for (int x = clampi(cx - r, 0, W - 1); x <= clampi(cx + r, 0, W - 1); ++x) {
        const double d2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (r * r);
        if (d2 < 1) at(x, y) += amp * (1 - d2) * (1 - d2);
      }
  }

  const int buildings = std::max(3, static_cast<int>(area / 12000));
  for (int i = 0; i < buildings; ++i) {
    const int bw = static_cast<int>(rng.uniform(16, 70)), bh = static_cast<int>(rng.uniform(20, 90));
    const int x0 = static_cast<int>(rng.uniform(0, std::max(1, W - bw)));
    const int y0 = static_cast<int>(rng.uniform(0, std::max(1, H - bh)));
    const double off = rng.uniform(-0.25, 0.35);
    const bool windows = rng.uniform() < 0.6;
    const double woff = rng.uniform(0.03, 0.08);
    for (int y = y0; y < std::min(H, y0 + bh); ++y)
      for (int x = x0; x < std::min(W, x0 + bw); ++x) {
        at(x, y) += off;
        const int u = x - x0 - 3, v = y - y0 - 3;
        if (windows && u >= 0 && v >= 0 && x < x0 + bw - 3 && y < y0 + bh - 3 && u % 8 < 3 &&
            v % 8 < 4)
          at(x, y) += woff;
      }
  }

  const int people = std::max(4, static_cast<int>(area / 10000));
  for (int i = 0; i < people; ++i) {
    const double cx = rng.uniform(0, W), cy = rng.uniform(0, H);
    const double ax = rng.uniform(2, 4), ay = rng.uniform(6, 10), amp = rng.uniform(0.3, 0.5);
    for (int y = clampi(cy - ay, 0, H - 1); y <= clampi(cy + ay, 0, H - 1); ++y)
      for (int x = clampi(cx - ax, 0, W - 1); x <= clampi(cx + ax, 0, W - 1); ++x) {
        const double u = (x + 0.5 - cx) / ax, v = (y + 0.5 - cy) / ay;
        if (u * u + v * v <= 1) at(x, y) += amp;
      }
  }

  for (int i = 0; i < 3; ++i) {
    double dx = rng.uniform(-1, 1), dy = rng.uniform(-1, 1);
    const double len = std::sqrt(dx * dx + dy * dy) + 1e-9;
    dx /= len;
    dy /= len;
    const double px = rng.uniform(0, W), py = rng.uniform(0, H);
    const double half = rng.uniform(0.8, 2.5), off = rng.uniform(-0.08, 0.08);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x)
        if (std::fabs(-dy * (x - px) + dx * (y - py)) < half) at(x, y) += off;
  }
  return f;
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

Motion parse_motion(const std::string& s) {
  for (Motion v : {Motion::pan, Motion::slow, Motion::stopgo, Motion::jitter, Motion::zoom,
                   Motion::still})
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
  return r;
}

void SimulationParams::validate() const {
  check_range_ll("bits", bits, 8, 16);
  const SimulationParams r = resolved();
  const double full = std::ldexp(1.0, bits);
  check_range_ll("width", width, 8, 4096);
  check_range_ll("height", height, 8, 4096);
  check_range_ll("frames", frames, 1, std::numeric_limits<long long>::max());
  check_range("gain_sigma", gain_sigma, 0, 0.5);
  check_range("bias_sigma", *r.bias_sigma, 0, full);
  check_range("col_stripe_sigma", *r.col_stripe_sigma, 0, full);
  check_range("row_stripe_sigma", *r.row_stripe_sigma, 0, full);
  check_range("noise_sigma", *r.noise_sigma, 0, full);
  check_range("drift_alpha", *r.drift_alpha, 0, 1);
  check_range("drift_beta", *r.drift_beta, 0, 1);
  check_range("bias_ramp", *r.bias_ramp, -full, full);
  check_range("fpn_template_scale", fpn_template_scale, -1e9, 1e9);
  check_range("pan_speed", pan_speed, 0, 64);
  check_range_ll("stop_frames", stop_frames, 1, 1000000000);
  check_range_ll("go_frames", go_frames, 4, 1000000000);
  check_range("jitter_amplitude", jitter_amplitude, 0, 32);
  check_range("zoom_rate", zoom_rate, 0, 0.05);
  check_range_ll("objects", *r.objects, 0, 64);
  if (*r.objects > 0 && motion != Motion::still)
    throw InvalidArgument("simulation parameter objects = " + std::to_string(*r.objects) +
                          " needs motion = still (objects cross a fixed view), not motion = " +
                          motion_name(motion));
  if (motion == Motion::zoom && zoom_rate * static_cast<double>(frames - 1) > 15)
    throw InvalidArgument("simulation parameter zoom_rate = " + num(zoom_rate) +
                          " magnifies the last of " + std::to_string(frames) + " frames " +
                          num(1 + zoom_rate * static_cast<double>(frames - 1)) +
                          " times; it must stay <= 16 (zoom_rate * (frames - 1) <= 15)");
  if (scenario == Scenario::ghost && motion != Motion::pan)
    throw InvalidArgument(std::string("simulation parameter motion = ") + motion_name(motion) +
                          " does not apply to the ghost scenario (it has its own pan, stare, "
                          "pan path); use motion = pan");
  if (scenario == Scenario::ghost) {
    check_range_ll("ghost_stare_start", ghost_stare_start, 1, std::numeric_limits<long long>::max());
    check_range_ll("ghost_leave", ghost_leave, ghost_stare_start + 1, frames - 1);
    check_range_ll("ghost_resume", ghost_resume, ghost_leave, std::numeric_limits<long long>::max());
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
  Rng path_rng;
  double cx[4] = {}, cy[4] = {};
  long long segment = 0;
  double speed_scale = 0;  // control-point step per frame of path time, per axis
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
  double qa = 0, qb = 0, qc = 0, qr = 0;  // driving-noise stds
  Rng fpn_rng, drift_rng, noise_rng;

  bool has_ghost = false;
  GhostInfo ghost{};
  Frame<std::uint8_t> mask;

  double walk(double c, double range) {
    if (range <= 0) return 0;
    const double step = kPathPeriod * speed_scale;
    double v = c + path_rng.uniform(-step, step);
    if (v < 0) v = -v;
    if (v > range) v = 2 * range - v;
    return std::clamp(v, 0.0, range);
  }

  // stopgo's path time: in each cycle of stop_frames + go_frames frames the first stop_frames
  // repeat the previous position; over the go_frames the path-time rate ramps linearly from 0
  // to 1 over a quarter of them, holds 1 and ramps back to 0 (continuous speed).
  double stopgo_time(long long f) const {
    const long long cyc = p.stop_frames + p.go_frames;
    const long long n = f / cyc, r = f % cyc;
    const double m_len = static_cast<double>(p.go_frames), ramp = m_len / 4;
    const double dist = m_len - ramp;  // path time travelled per cycle
    const double base = static_cast<double>(n) * dist;
    if (r < p.stop_frames) return base;
    const double m = static_cast<double>(r - p.stop_frames + 1);  // 1..go_frames
    if (m <= ramp) return base + m * m / (2 * ramp);
    if (m <= m_len - ramp) return base + ramp / 2 + (m - ramp);
    return base + dist - (m_len - m) * (m_len - m) / (2 * ramp);
  }

  // Path time: the ghost scenario freezes the camera over [stare_start, resume).
  double path_time(long long f) const {
    if (p.motion == Motion::stopgo) return stopgo_time(f);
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
    const double t = path_time(f);
    const long long seg = static_cast<long long>(t) / kPathPeriod;
    while (segment < seg) {
      for (int i = 0; i < 3; ++i) {
        cx[i] = cx[i + 1];
        cy[i] = cy[i + 1];
      }
      cx[3] = walk(cx[2], range_x);
      cy[3] = walk(cy[2], range_y);
      ++segment;
    }
    const double u = (t - static_cast<double>(seg * kPathPeriod)) / kPathPeriod;
    // Basis weights times 6 (divided once at the end so an integer start is exact).
    const double b0 = (1 - u) * (1 - u) * (1 - u);
    const double b1 = 3 * u * u * u - 6 * u * u + 4;
    const double b2 = -3 * u * u * u + 3 * u * u + 3 * u + 1;
    const double b3 = u * u * u;
    cam_x = std::clamp((b0 * cx[0] + b1 * cx[1] + b2 * cx[2] + b3 * cx[3]) / 6, 0.0, range_x);
    cam_y = std::clamp((b0 * cy[0] + b1 * cy[1] + b2 * cy[2] + b3 * cy[3]) / 6, 0.0, range_y);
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
        const std::size_t src = static_cast<std::size_t>(std::min(y, h - 1)) * w + std::min(x, w - 1);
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
      const float* r0 = &scene[static_cast<std::size_t>(ziy[static_cast<std::size_t>(y)]) * sstride];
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

  // Paints the objects of frame k over the background (area coverage, so sub-pixel motion is
  // smooth) and records the pixels they touch in obj_mask.
  void render_objects(FrameView<float> truth) {
    std::fill(obj_mask.data(), obj_mask.data() + obj_mask.pixels(), std::uint8_t{0});
    const double kd = static_cast<double>(k);
    for (const MovingObject& o : objects) {
      const double q = o.phase + o.speed * kd;
      const double along = q - o.cycle * std::floor(q / o.cycle);  // in [0, cycle)
      const double left = o.rightward ? along - o.ow : p.width - along;
      const int x0 = std::max(0, static_cast<int>(std::floor(left)));
      const int x1 = std::min(p.width - 1, static_cast<int>(std::floor(left + o.ow)));
      const int y0 = std::max(0, static_cast<int>(std::floor(o.top)));
      const int y1 = std::min(p.height - 1, static_cast<int>(std::floor(o.top + o.oh)));
      const double ecx = left + 0.5 * o.ow, ecy = o.top + 0.5 * o.oh;
      const double ax = 0.5 * o.ow, ay = 0.5 * o.oh;
      const double band_top = o.top + 0.75 * o.oh;
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          double c_body = 0, c_band = 0;
          if (o.person) {
            // Signed distance to the ellipse ≈ (F − 1)/|∇F|, F = u² + v².
            const double u = (x + 0.5 - ecx) / ax, v = (y + 0.5 - ecy) / ay;
            const double F = u * u + v * v;
            const double g2 = u * u / (ax * ax) + v * v / (ay * ay);
            c_body = g2 > 0 ? clamp01(0.5 - (F - 1) / (2 * std::sqrt(g2))) : 1.0;
          } else {
            const double cxv = overlap(x, x + 1.0, left, left + o.ow);
            c_body = cxv * overlap(y, y + 1.0, o.top, band_top);
            c_band = cxv * overlap(y, y + 1.0, band_top, o.top + o.oh);
          }
          if (c_body + c_band <= 0) continue;
          float& t = truth(x, y);
          t = static_cast<float>(t * (1 - c_body - c_band) + o.value * c_body + o.band * c_band);
          obj_mask(x, y) = 1;
        }
    }
  }

  // Total bias of frame f into `bias`.
  void update_bias(long long f) {
    const double ramp = *p.bias_ramp * static_cast<double>(f);
    for (int y = 0; y < p.height; ++y)
      for (int x = 0; x < p.width; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * p.width + x;
        double b = static_cast<double>(bpix[i]) + col[x] + row[y] + ramp;
        if (!tmpl.empty()) b += tmpl[i];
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
                            (fixed_view ? std::string() :
                                          std::string(" and larger in one dimension, to move "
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
  m.path_rng = Rng(stream_seed(p.seed, kPath));
  m.speed_scale = p.motion == Motion::slow ? p.pan_speed * kSlowScale : p.pan_speed;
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
    const double span = m.hi - m.lo;
    for (int i = 0; i < *p.objects; ++i) {
      MovingObject o;
      o.person = orng.uniform() < 0.5;
      if (o.person) {
        o.oh = std::max(3.0, orng.uniform(0.12, 0.25) * h);
        o.ow = std::max(2.0, o.oh * orng.uniform(0.3, 0.4));
        o.speed = orng.uniform(0.3, 1.0);
        o.value = m.lo + orng.uniform(0.80, 0.95) * span;
        o.band = o.value;
      } else {
        o.ow = std::max(4.0, orng.uniform(0.15, 0.30) * w);
        o.oh = std::max(2.0, o.ow * orng.uniform(0.35, 0.5));
        o.speed = orng.uniform(0.8, 2.5);
        const bool warm = orng.uniform() < 0.65;
        o.value = m.lo + (warm ? orng.uniform(0.55, 0.75) : orng.uniform(0.0, 0.15)) * span;
        o.band = m.lo + (warm ? orng.uniform(0.85, 1.0) : orng.uniform(0.5, 0.7)) * span;
      }
      o.rightward = orng.uniform() < 0.5;
      o.top = orng.uniform(0.35, 0.85) * h - 0.5 * o.oh;
      o.cycle = w + o.ow + orng.uniform(0.2, 1.5) * w;
      o.phase = orng.uniform(0, o.cycle);
      m.objects.push_back(o);
    }
    m.obj_mask = Frame<std::uint8_t>(w, h);
  }
  for (int i = 0; i < 3; ++i) {
    m.cx[i] = sx;
    m.cy[i] = sy;
  }
  m.cx[3] = m.walk(sx, m.range_x);
  m.cy[3] = m.walk(sy, m.range_y);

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
    m.ghost = GhostInfo{p.ghost_stare_start, p.ghost_leave, p.ghost_resume, x0, y0,
                        x1 - x0 + 1, y1 - y0 + 1, m.hi, m.mask.view()};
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
ConstView<std::uint8_t> Simulator::object_mask() const noexcept {
  return impl_->obj_mask.view();
}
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

double region_abs_error(ConstView<float> truth, ConstView<float> corrected,
                        ConstView<std::uint8_t> mask) {
  if (truth.width != corrected.width || truth.height != corrected.height ||
      truth.width != mask.width || truth.height != mask.height)
    throw InvalidArgument("region_abs_error: truth, corrected and mask shapes differ");
  double s = 0;
  long long n = 0;
  for (int y = 0; y < truth.height; ++y)
    for (int x = 0; x < truth.width; ++x)
      if (mask(x, y)) {
        s += std::fabs(static_cast<double>(corrected(x, y)) - truth(x, y));
        ++n;
      }
  return n ? s / static_cast<double>(n) : std::numeric_limits<double>::quiet_NaN();
}

double ghost_excess(std::span<const double> region_error, const GhostInfo& info, long long window) {
  if (window < 1) throw InvalidArgument("ghost_excess: window must be >= 1");
  const long long n = static_cast<long long>(region_error.size());
  auto mean = [&](long long a, long long b, const char* what) {
    a = std::max(a, 0LL);
    b = std::min(b, n);
    if (a >= b)
      throw InvalidArgument(std::string("ghost_excess: no frames ") + what + " (have " +
                            std::to_string(n) + " frames)");
    double s = 0;
    for (long long i = a; i < b; ++i) s += region_error[static_cast<std::size_t>(i)];
    return s / static_cast<double>(b - a);
  };
  const double after = mean(info.leave, info.leave + window, "after the object left");
  const double before = mean(info.stare_start - window, info.stare_start, "before the stare");
  return after - before;
}

}  // namespace irnuc
