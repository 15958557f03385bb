// irnuc.simulate(): the C++ simulator (scene, gain/bias nonuniformity, drift, noise) into arrays.
#include "irnuc/simulate.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>

#include "arrays.hpp"
#include "bindings.hpp"
#include "irnuc/error.hpp"
#include "irnuc/io.hpp"

namespace irnuc::python {

namespace {

template <class T>
std::optional<T> opt(py::handle v) {
  if (v.is_none()) return std::nullopt;
  return v.cast<T>();
}

std::string lower_ext(const std::string& p) {
  std::string e = std::filesystem::path(p).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

// A 2-D float copy of frame 0 of `obj` (an array or an image path), for scenes and templates.
Frame<float> still_image(py::handle obj, const char* what) {
  if (is_path(obj)) return read_image(path_str(obj));
  FrameStack s(obj, what, true, false);
  Frame<float> f(s.width(), s.height());
  to_float(s.frame(0), f.view());
  return f;
}

py::object ghost_dict(const GhostInfo& g) {
  py::dict d;
  d["stare_start"] = g.stare_start;
  d["leave"] = g.leave;
  d["resume"] = g.resume;
  d["x"] = g.x;
  d["y"] = g.y;
  d["width"] = g.width;
  d["height"] = g.height;
  d["value"] = g.value;
  py::array_t<std::uint8_t> mask(
      {static_cast<py::ssize_t>(g.mask.height), static_cast<py::ssize_t>(g.mask.width)});
  for (int y = 0; y < g.mask.height; ++y)
    std::memcpy(mask.mutable_data(y, 0), g.mask.row(y), static_cast<std::size_t>(g.mask.width));
  d["mask"] = mask;
  return d;
}

py::tuple simulate(py::handle frames, py::handle size, py::handle width, py::handle height,
                   int bits, const std::string& scenario, std::uint64_t seed, double gain_sigma,
                   py::handle bias_sigma, py::handle noise_sigma, py::handle stripe_sigma,
                   py::handle row_stripe_sigma, py::handle drift_alpha, py::handle drift_beta,
                   py::handle bias_ramp, double pan_speed, py::handle scene,
                   py::handle fpn_template, double fpn_template_scale, py::handle ghost_stare_start,
                   py::handle ghost_leave, py::handle ghost_resume, const std::string& motion,
                   py::handle objects, py::handle stop_frames, py::handle go_frames,
                   py::handle jitter_amplitude, py::handle zoom_rate) {
  SimulationParams p;
  if (!size.is_none()) {
    if (!width.is_none() || !height.is_none())
      throw py::value_error("simulate: give size=(width, height) or width/height, not both");
    if (!py::isinstance<py::sequence>(size) || py::len(size) != 2)
      throw py::value_error("simulate: size must be (width, height), got " +
                            py::repr(size).cast<std::string>());
    auto s = py::reinterpret_borrow<py::sequence>(size);
    p.width = s[0].cast<int>();
    p.height = s[1].cast<int>();
  }
  if (!width.is_none()) p.width = width.cast<int>();
  if (!height.is_none()) p.height = height.cast<int>();
  p.bits = bits;
  p.scenario = parse_scenario(scenario);
  p.seed = seed;
  p.gain_sigma = gain_sigma;
  p.bias_sigma = opt<double>(bias_sigma);
  p.noise_sigma = opt<double>(noise_sigma);
  p.col_stripe_sigma = opt<double>(stripe_sigma);
  p.row_stripe_sigma = opt<double>(row_stripe_sigma);
  p.drift_alpha = opt<double>(drift_alpha);
  p.drift_beta = opt<double>(drift_beta);
  p.bias_ramp = opt<double>(bias_ramp);
  p.pan_speed = pan_speed;
  p.fpn_template_scale = fpn_template_scale;
  if (!ghost_stare_start.is_none()) p.ghost_stare_start = ghost_stare_start.cast<long long>();
  if (!ghost_leave.is_none()) p.ghost_leave = ghost_leave.cast<long long>();
  if (!ghost_resume.is_none()) p.ghost_resume = ghost_resume.cast<long long>();
  p.motion = parse_motion(motion);
  p.objects = opt<int>(objects);
  if (!stop_frames.is_none()) p.stop_frames = stop_frames.cast<long long>();
  if (!go_frames.is_none()) p.go_frames = go_frames.cast<long long>();
  if (!jitter_amplitude.is_none()) p.jitter_amplitude = jitter_amplitude.cast<double>();
  if (!zoom_rate.is_none()) p.zoom_rate = zoom_rate.cast<double>();
  if (!frames.is_none()) {
    p.frames = frames.cast<long long>();
    if (p.frames < 1)
      throw py::value_error("simulate: frames must be >= 1, got " + std::to_string(p.frames));
  }

  // Scene: synthetic, a still image (panned), or a clean sequence used as the truth (the same
  // choice `irnuc simulate --scene` makes).
  SceneSource source = SceneSource::synthetic;
  Frame<float> image;
  std::unique_ptr<FrameSource> clean;
  const bool is_str = py::isinstance<py::str>(scene);
  if (!scene.is_none() && !(is_str && scene.cast<std::string>() == "synthetic")) {
    const bool still_path = is_path(scene) && (lower_ext(path_str(scene)) == ".png" ||
                                               lower_ext(path_str(scene)) == ".pgm");
    const bool still_array =
        py::isinstance<py::array>(scene) && py::reinterpret_borrow<py::array>(scene).ndim() == 2;
    if (still_path || still_array) {
      source = SceneSource::image;
      image = still_image(scene, "scene");
    } else {
      clean = std::make_unique<FrameSource>(scene, "scene", RawHints{});
      std::int64_t n = -1;
      if (is_path(scene))
        n = open_sequence(path_str(scene))->info().frames;
      else
        n = FrameStack(scene, "scene", false, true).count();
      if (n == 1) {
        source = SceneSource::image;
        AnyConstView v;
        clean->next(v);
        image = Frame<float>(v.width, v.height);
        to_float(v, image.view());
        clean.reset();
      } else {
        source = SceneSource::external;
        if (n < 0 && frames.is_none())
          throw py::value_error("simulate: the scene's length is unknown; give frames=");
        if (n == 0) throw py::value_error("simulate: the scene holds no frames");
        p.width = clean->width();
        p.height = clean->height();
        if (frames.is_none() || (n > 0 && n < p.frames)) p.frames = n;
      }
    }
  }
  Frame<float> tmpl;
  if (!fpn_template.is_none()) {
    tmpl = still_image(fpn_template, "fpn_template");
    if (tmpl.width() != p.width || tmpl.height() != p.height)
      throw py::value_error("simulate: fpn_template is " + std::to_string(tmpl.width()) + "x" +
                            std::to_string(tmpl.height()) + ", the frames are " +
                            std::to_string(p.width) + "x" + std::to_string(p.height));
  }
  Simulator sim(p, source, image.pixels() ? ConstView<float>(image.view()) : ConstView<float>{},
                tmpl.pixels() ? ConstView<float>(tmpl.view()) : ConstView<float>{});
  const SimulationParams& rp = sim.params();
  const auto n = static_cast<py::ssize_t>(rp.frames);
  py::array_t<std::uint16_t> raw(
      {n, static_cast<py::ssize_t>(rp.height), static_cast<py::ssize_t>(rp.width)});
  py::array_t<float> truth(
      {n, static_cast<py::ssize_t>(rp.height), static_cast<py::ssize_t>(rp.width)});
  std::uint16_t* rd = raw.mutable_data();
  float* td = truth.mutable_data();
  const std::size_t px = static_cast<std::size_t>(rp.width) * rp.height;
  py::ssize_t produced = 0;
  {
    py::gil_scoped_release nogil;
    for (; produced < n; ++produced) {
      FrameView<float> t(td + produced * px, rp.width, rp.height);
      FrameView<std::uint16_t> r(rd + produced * px, rp.width, rp.height);
      bool ok;
      if (clean) {
        AnyConstView v;
        if (!clean->next(v)) break;
        to_float(v, t);
        ok = sim.corrupt(t, r);
      } else {
        ok = sim.next(t, r);
      }
      if (!ok) break;
    }
  }
  py::object raw_o = raw, truth_o = truth;
  if (produced < n) {  // a clean sequence shorter than announced
    raw_o = raw[py::slice(0, produced, 1)];
    truth_o = truth[py::slice(0, produced, 1)];
  }
  if (const GhostInfo* g = sim.ghost()) return py::make_tuple(raw_o, truth_o, ghost_dict(*g));
  return py::make_tuple(raw_o, truth_o);
}

}  // namespace

void bind_simulate(py::module_& m) {
  m.def("simulate", &simulate, py::kw_only(), py::arg("frames") = py::none(),
        py::arg("size") = py::none(), py::arg("width") = py::none(), py::arg("height") = py::none(),
        py::arg("bits") = 16, py::arg("scenario") = "pan", py::arg("seed") = 1,
        py::arg("gain_sigma") = 0.08, py::arg("bias_sigma") = py::none(),
        py::arg("noise_sigma") = py::none(), py::arg("stripe_sigma") = py::none(),
        py::arg("row_stripe_sigma") = py::none(), py::arg("drift_alpha") = py::none(),
        py::arg("drift_beta") = py::none(), py::arg("bias_ramp") = py::none(),
        py::arg("pan_speed") = 1.0, py::arg("scene") = py::none(),
        py::arg("fpn_template") = py::none(), py::arg("fpn_template_scale") = 1.0,
        py::arg("ghost_stare_start") = py::none(), py::arg("ghost_leave") = py::none(),
        py::arg("ghost_resume") = py::none(), py::arg("motion") = "pan",
        py::arg("objects") = py::none(), py::arg("stop_frames") = py::none(),
        py::arg("go_frames") = py::none(), py::arg("jitter_amplitude") = py::none(),
        py::arg("zoom_rate") = py::none(), R"doc(
Simulates a raw sequence with a known truth, as `irnuc simulate` (same seed and parameters
give the same frames). Returns (raw uint16 (n, h, w), truth float32 (n, h, w)); with
scenario="ghost" a third value, a dict {stare_start, leave, resume, x, y, width, height,
value, mask (uint8 (h, w))} describing the hot object.

frames: default 1500 (or the scene's length). size=(width, height) or width=/height=,
default 128x128. bits: raw bit depth 8..16. scenario: "pan", "ghost", "drift" or
"stripes". motion (synthetic or image scenes): "pan" (smooth random walk), "slow"
(<= 0.25 px/frame), "stopgo" (still stop_frames=120, then moving go_frames=80, repeated),
"jitter" (shake within jitter_amplitude=1.5 px of a point), "zoom" (magnification
1 + zoom_rate*k, zoom_rate=0.002) or "still" (fixed camera, objects=4 people/vehicles
crossing). None for a sigma/drift keeps the scenario's default. scene: None (synthetic
world), a 2-D image array or PNG/PGM path (panned), or a clean (n, h, w) array or sequence
path used as the truth. fpn_template: an (h, w) array or image added to the bias.)doc");
}

}  // namespace irnuc::python
