// SPDX-License-Identifier: Apache-2.0
// The simulator's scenes: the procedural thermal world and the objects crossing a still view.
#include "sim/sim_scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace irnuc::detail {
namespace {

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

}  // namespace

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
    const int bw = static_cast<int>(rng.uniform(16, 70)),
              bh = static_cast<int>(rng.uniform(20, 90));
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

std::vector<MovingObject> make_objects(Rng& rng, int n, int w, int h, double lo, double hi) {
  std::vector<MovingObject> objs;
  const double span = hi - lo;
  for (int i = 0; i < n; ++i) {
    MovingObject o;
    o.person = rng.uniform() < 0.5;
    if (o.person) {
      o.oh = std::max(3.0, rng.uniform(0.12, 0.25) * h);
      o.ow = std::max(2.0, o.oh * rng.uniform(0.3, 0.4));
      o.speed = rng.uniform(0.3, 1.0);
      o.value = lo + rng.uniform(0.80, 0.95) * span;
      o.band = o.value;
    } else {
      o.ow = std::max(4.0, rng.uniform(0.15, 0.30) * w);
      o.oh = std::max(2.0, o.ow * rng.uniform(0.35, 0.5));
      o.speed = rng.uniform(0.8, 2.5);
      const bool warm = rng.uniform() < 0.65;
      o.value = lo + (warm ? rng.uniform(0.55, 0.75) : rng.uniform(0.0, 0.15)) * span;
      o.band = lo + (warm ? rng.uniform(0.85, 1.0) : rng.uniform(0.5, 0.7)) * span;
    }
    o.rightward = rng.uniform() < 0.5;
    o.top = rng.uniform(0.35, 0.85) * h - 0.5 * o.oh;
    o.cycle = w + o.ow + rng.uniform(0.2, 1.5) * w;
    o.phase = rng.uniform(0, o.cycle);
    objs.push_back(o);
  }
  return objs;
}

void paint_objects(const std::vector<MovingObject>& objects, long long k, int width, int height,
                   FrameView<float> truth, Frame<std::uint8_t>& mask) {
  std::fill(mask.data(), mask.data() + mask.pixels(), std::uint8_t{0});
  const double kd = static_cast<double>(k);
  for (const MovingObject& o : objects) {
    const double q = o.phase + o.speed * kd;
    const double along = q - o.cycle * std::floor(q / o.cycle);  // in [0, cycle)
    const double left = o.rightward ? along - o.ow : width - along;
    const int x0 = std::max(0, static_cast<int>(std::floor(left)));
    const int x1 = std::min(width - 1, static_cast<int>(std::floor(left + o.ow)));
    const int y0 = std::max(0, static_cast<int>(std::floor(o.top)));
    const int y1 = std::min(height - 1, static_cast<int>(std::floor(o.top + o.oh)));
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
        mask(x, y) = 1;
      }
  }
}

}  // namespace irnuc::detail
