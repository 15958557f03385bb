// SPDX-License-Identifier: Apache-2.0
// irnuc._correct_file (the `irnuc correct` run: keywords into the pipeline library's CorrectJob,
// then its job) and the methods' spatial reach for tiling (irnuc._method_halo).
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "irnuc/error.hpp"
#include "irnuc/memory_budget.hpp"
#include "irnuc/pipeline.hpp"
#include "numpy_frames.hpp"

namespace irnuc::python {

namespace {

py::dict summary_dict(const CorrectSummary& s) {
  py::dict d;
  d["frames"] = s.frames;
  d["method"] = s.method;
  d["width"] = s.width;
  d["height"] = s.height;
  d["seconds"] = s.seconds;
  d["setup_seconds"] = s.setup_seconds;
  d["correct_seconds"] = s.correct_seconds;
  d["mpix_per_s"] = s.mpix_per_s;
  py::dict p;
  for (const auto& [k, v] : s.effective_params) p[py::str(k)] = v;
  d["params"] = p;
  return d;
}

[[noreturn]] void usage(const std::string& what) {
  throw py::value_error("irnuc correct: " + what);
}

double number(const std::string& key, py::handle v) {
  return param_number("irnuc correct", key, v);
}

template <class T>
T whole(const std::string& key, py::handle v) {
  const double d = number(key, v);
  if (d != static_cast<double>(static_cast<long long>(d)) || d < 0)
    usage(key + ": " + py::repr(v).cast<std::string>() + " is not a non-negative integer");
  return static_cast<T>(d);
}

std::string text(py::handle v) { return py::str(v).cast<std::string>(); }

// probe: an (x, y) pair or its text "X,Y".
void set_probe(CorrectJob& job, py::handle v) {
  if (py::isinstance<py::str>(v)) {
    const std::string t = text(v);
    char comma = 0;
    std::istringstream ps(t);
    if (!(ps >> job.probe_x >> comma >> job.probe_y) || comma != ',' || !ps.eof())
      usage("probe expects X,Y (pixel column,row), got '" + t + "'");
    return;
  }
  if (!py::isinstance<py::sequence>(v) || py::len(v) != 2)
    usage("probe must be an (x, y) pixel pair, got " + py::repr(v).cast<std::string>());
  auto s = py::reinterpret_borrow<py::sequence>(v);
  job.probe_x = whole<int>("probe", s[0]);
  job.probe_y = whole<int>("probe", s[1]);
}

// correct's options as keywords (snake_case; None = not given) into the job; a keyword that is
// none of them is a method parameter, which resolve_run checks against the run's method.
CorrectJob job_from_keywords(const std::string& input, const std::string& output,
                             const py::kwargs& kw) {
  CorrectJob job;
  job.input = input;
  job.output = output;
  job.wording.param = [](const std::string& n) { return "'" + to_snake(n) + "'"; };
  job.wording.method = "the method keyword asks for";
  std::string dtype = "u16", endian = "little", display;
  for (auto [k, v] : kw) {
    const std::string key = k.cast<std::string>();
    const bool none = v.is_none();
    if (key == "method") {
      if (none) continue;
      job.method = text(v);
      job.method_given = true;
    } else if (key == "stats" || key == "meta" || key == "calibration" || key == "bad_pixels" ||
               key == "state_in" || key == "state_out" || key == "codec" || key == "display" ||
               key == "frames" || key == "out_dtype" || key == "dtype" || key == "endian") {
      if (none) continue;
      const std::string t = is_path(v) ? path_str(v) : text(v);
      if (key == "stats") job.stats_path = t;
      if (key == "meta") job.meta_path = t;
      if (key == "calibration") job.calibration_path = t;
      if (key == "bad_pixels") job.bad_pixels_path = t;
      if (key == "state_in") job.state_in = t;
      if (key == "state_out") job.state_out = t;
      if (key == "codec") job.hints.codec = t;
      if (key == "display") display = t;
      if (key == "frames") job.frames = parse_frame_range(t);
      if (key == "out_dtype") {
        if (t != "u8" && t != "u16" && t != "f32")
          usage("out_dtype: '" + t + "' is not one of u8, u16, f32");
        job.out_dtype = t;
      }
      if (key == "dtype") dtype = t;
      if (key == "endian") {
        if (t != "little" && t != "big") usage("endian: 'little' or 'big', got '" + t + "'");
        endian = t;
      }
    } else if (key == "probe") {
      if (!none) set_probe(job, v);
    } else if (key == "start_at_range" || key == "allow_gaps") {
      const bool on = !none && number(key, v) != 0;
      (key == "allow_gaps" ? job.hints.allow_gaps : job.start_at_range) = on;
    } else if (key == "width" || key == "height") {
      if (!none) (key == "width" ? job.hints.width : job.hints.height) = whole<int>(key, v);
    } else if (key == "file_header" || key == "frame_header") {
      if (!none)
        (key == "file_header" ? job.hints.file_header : job.hints.frame_header) =
            whole<std::uint64_t>(key, v);
    } else if (key == "max_pixels") {
      if (!none) job.hints.max_pixels = whole<std::int64_t>(key, v);
    } else if (key == "max_memory") {
      if (!none) job.hints.max_memory = parse_byte_size(is_path(v) ? path_str(v) : text(v));
    } else if (none) {
      job.defaulted.push_back(to_kebab(key));  // asks for the default / the data-derived value
    } else {
      job.params[to_kebab(key)] = number(key, v);
    }
  }
  job.hints.type = parse_pixel_type(dtype);
  job.hints.big_endian = endian == "big";
  if (!display.empty()) job.hints.display = parse_display(display);
  return job;
}

py::object correct_file(py::handle input, py::handle output, bool dry_run, const py::kwargs& kw) {
  CorrectJob job;
  try {
    job = job_from_keywords(is_path(input) ? path_str(input) : text(input),
                            is_path(output) ? path_str(output) : text(output), kw);
    // Only checked: the method, its parameters and a state are resolved by the run itself.
    if (dry_run) {
      resolve_run(job);
      return py::none();
    }
  } catch (const InvalidArgument& e) {
    throw py::value_error(std::string("irnuc correct: ") + e.what());
  }
  // The readers' warnings (gaps read past with allow_gaps) come from the pipeline's threads
  // without the GIL: kept here, then given to Python's warnings and the summary.
  auto said = std::make_shared<std::vector<std::string>>();
  auto lock = std::make_shared<std::mutex>();
  job.hints.warn = [said, lock](const std::string& m) {
    const std::lock_guard<std::mutex> g(*lock);
    said->push_back(m);
  };
  CorrectSummary s;
  {
    py::gil_scoped_release nogil;
    s = run_correct_job(job, /*progress=*/false);
  }
  py::dict d = summary_dict(s);
  py::list w;
  for (const auto& m : *said) {
    if (PyErr_WarnEx(PyExc_RuntimeWarning, m.c_str(), 1) != 0) throw py::error_already_set();
    w.append(m);
  }
  d["warnings"] = w;
  return d;
}

int method_halo(const std::string& name, const py::dict& params) {
  const MethodInfo& m = method(name);
  if (!m.halo)
    throw py::value_error(m.name +
                          " cannot be split into spatial tiles: it needs the whole frame (" +
                          m.whole_frame_stage + ")");
  ParamMap given;
  for (auto [k, v] : params) {
    if (v.is_none()) continue;
    const std::string kebab = to_kebab(k.cast<std::string>());
    given[kebab] = param_number(m.name, k.cast<std::string>(), v);
  }
  return m.halo(m.resolve(given));
}

}  // namespace

void bind_correct_file(py::module_& m) {
  m.def("_correct_file", &correct_file, py::arg("input"), py::arg("output"),
        py::arg("dry_run") = false, R"doc(
Runs `irnuc correct INPUT -o OUTPUT` in this process (the CLI's job and streaming pipeline from
the pipeline library, GIL released), correct's options given as keywords in snake_case (method,
stats, meta, calibration, bad_pixels, probe=(x, y), out_dtype, frames="A:B", start_at_range,
state_in, state_out, width, height, dtype, endian, file_header, frame_header, max_pixels,
allow_gaps, codec, display) and the method's parameters (mask=21); None = not given. Returns
a dict frames, width, height, seconds (the whole run, the method's set-up included),
setup_seconds, correct_seconds, mpix_per_s, method, params (effective, kebab-case) and warnings
(what allow_gaps read past, each also issued as a RuntimeWarning).
Raises ValueError for bad options (exit status 1 of the CLI), irnuc.DataError / IoError for bad
data. Every output appears only when the whole run succeeded. dry_run: only check the options,
method and parameters (reading a state_in), write nothing, return None.)doc");
  m.def("_method_halo", &method_halo, py::arg("method"), py::arg("params"), R"doc(
The halo in pixels a spatial tile needs for `method` with `params` (snake_case, None = default):
ValueError naming the whole-frame stage for methods that cannot be tiled.)doc");
}

}  // namespace irnuc::python
