// SPDX-License-Identifier: Apache-2.0
// irnuc.simulate(): the C++ simulator (scene, gain/bias nonuniformity, drift, noise) into arrays.
#include "irnuc/simulate.hpp"

#include <cstring>

#include "bindings.hpp"
#include "irnuc/error.hpp"
#include "irnuc/io.hpp"
#include "irnuc/pipeline.hpp"
#include "numpy_frames.hpp"

namespace irnuc::python {

namespace {

// A (n, h, w) array as a sequence, for the scene choice `irnuc simulate` makes
// (scene_from_sequence). Frames are views into the array, which this object keeps alive.
class StackReader final : public SequenceReader {
 public:
  explicit StackReader(py::handle obj) : s_(obj, "scene", false, true) {
    info_.width = s_.width();
    info_.height = s_.height();
    info_.type = s_.type();
    info_.frames = s_.count();
    info_.format = "array";
  }
  const SequenceInfo& info() const override { return info_; }
  bool next(AnyConstView& frame) override {
    if (i_ >= s_.count()) return false;
    frame = s_.frame(i_++);
    return true;
  }
  bool views_persist() const override { return true; }

 private:
  FrameStack s_;
  SequenceInfo info_;
  std::int64_t i_ = 0;
};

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
  for_each_ghost_number(g, [&d](const char* name, auto v) { d[name] = v; });
  d["value"] = g.value;
  py::array_t<std::uint8_t> mask(
      {static_cast<py::ssize_t>(g.mask.height), static_cast<py::ssize_t>(g.mask.width)});
  for (int y = 0; y < g.mask.height; ++y)
    std::memcpy(mask.mutable_data(y, 0), g.mask.row(y), static_cast<std::size_t>(g.mask.width));
  d["mask"] = mask;
  return d;
}

// Keywords that are not numbers of SimulationParams::table().
constexpr const char* kSpecialKeywords =
    "size, width, height, scenario, motion, scene, fpn_template";

py::tuple simulate(const py::kwargs& kw) {
  SimulationParams base;
  ParamMap given;
  py::handle size = py::none(), width = py::none(), height = py::none(), frames = py::none();
  py::handle scene = py::none(), fpn_template = py::none();
  bool want_trajectory = false;
  const auto& specs = SimulationParams::table().specs();
  for (auto [k, v] : kw) {
    const std::string key = k.cast<std::string>();
    if (key == "size")
      size = v;
    else if (key == "width")
      width = v;
    else if (key == "height")
      height = v;
    else if (key == "scene")
      scene = v;
    else if (key == "fpn_template")
      fpn_template = v;
    else if (key == "trajectory")
      want_trajectory = v.cast<bool>();
    else if (key == "scenario")
      base.scenario = parse_scenario(v.cast<std::string>());
    else if (key == "motion")
      base.motion = parse_motion(v.cast<std::string>());
    else {
      const std::string kebab = to_kebab(key);
      if (!find_spec(specs, kebab))
        throw py::value_error("simulate: unknown keyword '" + key + "' (keywords: " +
                              known_keywords(specs) + ", " + kSpecialKeywords + ")");
      if (v.is_none()) continue;  // None asks for the default
      if (key == "frames") frames = v;
      given[kebab] = param_number("simulate", key, v);
    }
  }
  SimulationParams p;
  try {
    p = SimulationParams::table().read("simulate", given, base);
  } catch (const InvalidArgument& e) {
    throw py::value_error(with_keywords(e.what(), given));
  }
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

  // Scene: synthetic, a still image (panned), or a clean sequence used as the truth, chosen as
  // `irnuc simulate --scene` chooses it.
  SimulationScene chosen;
  const bool is_str = py::isinstance<py::str>(scene);
  if (!scene.is_none() && !(is_str && scene.cast<std::string>() == "synthetic")) {
    if (is_path(scene))
      chosen = open_simulation_scene(path_str(scene), RawHints{});
    else if (py::isinstance<py::array>(scene) &&
             py::reinterpret_borrow<py::array>(scene).ndim() == 2) {
      chosen.source = SceneSource::image;
      chosen.image = still_image(scene, "scene");
    } else {
      chosen = scene_from_sequence(std::make_unique<StackReader>(scene));
    }
  }
  const SceneSource source = chosen.source;
  const Frame<float>& image = chosen.image;
  std::unique_ptr<SequenceReader>& clean = chosen.clean;
  if (source == SceneSource::external) {
    const std::int64_t n = clean->info().frames;
    if (n < 0 && frames.is_none())
      throw py::value_error("simulate: the scene's length is unknown; give frames=");
    if (n == 0) throw py::value_error("simulate: the scene holds no frames");
    p.width = clean->info().width;
    p.height = clean->info().height;
    if (frames.is_none() || (n > 0 && n < p.frames)) p.frames = n;
  }
  Frame<float> tmpl;
  if (!fpn_template.is_none()) {
    tmpl = still_image(fpn_template, "fpn_template");
    if (tmpl.width() != p.width || tmpl.height() != p.height)
      throw py::value_error("simulate: fpn_template is " + std::to_string(tmpl.width()) + "x" +
                            std::to_string(tmpl.height()) + ", the frames are " +
                            std::to_string(p.width) + "x" + std::to_string(p.height));
  }
  std::optional<Simulator> made;
  try {
    made.emplace(p, source, image.pixels() ? ConstView<float>(image.view()) : ConstView<float>{},
                 tmpl.pixels() ? ConstView<float>(tmpl.view()) : ConstView<float>{});
  } catch (const InvalidArgument& e) {
    throw py::value_error(with_keywords(e.what(), given));
  }
  Simulator& sim = *made;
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
  std::vector<double> cam_x, cam_y, cam_s;
  if (want_trajectory) {
    cam_x.reserve(static_cast<std::size_t>(n));
    cam_y.reserve(static_cast<std::size_t>(n));
    cam_s.reserve(static_cast<std::size_t>(n));
  }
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
      if (want_trajectory) {
        cam_x.push_back(sim.camera_x());
        cam_y.push_back(sim.camera_y());
        cam_s.push_back(sim.camera_scale());
      }
    }
  }
  py::object raw_o = raw, truth_o = truth;
  if (produced < n) {  // a clean sequence shorter than announced
    raw_o = raw[py::slice(0, produced, 1)];
    truth_o = truth[py::slice(0, produced, 1)];
  }
  py::list out;
  out.append(raw_o);
  out.append(truth_o);
  if (const GhostInfo* g = sim.ghost()) out.append(ghost_dict(*g));
  if (want_trajectory) {
    py::dict t;
    t["x"] = py::array_t<double>(static_cast<py::ssize_t>(cam_x.size()), cam_x.data());
    t["y"] = py::array_t<double>(static_cast<py::ssize_t>(cam_y.size()), cam_y.data());
    t["scale"] = py::array_t<double>(static_cast<py::ssize_t>(cam_s.size()), cam_s.data());
    out.append(t);
  }
  return py::tuple(out);
}

}  // namespace

void bind_simulate(py::module_& m) {
  // The keyword list of the docstring is the table's, so Python and the CLI agree.
  std::string doc = R"doc(
Simulates a raw sequence with a known truth, as `irnuc simulate` (same seed and parameters
give the same frames). Keyword arguments only. Returns (raw uint16 (n, h, w), truth float32
(n, h, w)); with scenario="ghost" a third value, a dict {stare_start, leave, resume, x, y,
width, height, value, mask (uint8 (h, w))} describing the hot object. trajectory=True appends
a dict {x, y, scale} of float64 arrays (n,): each frame's camera window corner in scene pixels
and its magnification (the true motion, to measure a registration against).

size=(width, height) or width=/height=, default 128x128. scenario: one of )doc";
  for (const auto& n : scenario_names()) doc += "\"" + n + "\" ";
  doc += "(default \"pan\"). motion (synthetic or image scenes): one of ";
  for (const auto& n : motion_names()) doc += "\"" + n + "\" ";
  doc += R"doc((default "pan"). scene: None (synthetic world), a 2-D image array or PNG/PGM path
(panned), or a clean (n, h, w) array or sequence path used as the truth. fpn_template: an
(h, w) array or image added to the bias. frames defaults to 1500, or the scene's length.

Numeric keywords (None keeps the default; the same names as the CLI flags, in snake_case):
)doc";
  for (const auto& s : SimulationParams::table().specs())
    doc += "  " + to_snake(s.name) + ": " + s.help + " [" +
           (s.default_value
                ? "default " + py::repr(param_value(&s, *s.default_value)).cast<std::string>()
                : "auto: " + s.auto_rule) +
           "]\n";
  m.def("simulate", &simulate, doc.c_str());
}

}  // namespace irnuc::python
