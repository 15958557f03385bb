// SPDX-License-Identifier: Apache-2.0
// irnuc._correct_file (the `irnuc correct` run: correct's arguments into the pipeline library's
// CorrectJob, then its job) and the methods' spatial reach for tiling (irnuc._method_halo).
#include <cstdlib>
#include <map>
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
#include "irnuc/state.hpp"

namespace irnuc::python {

namespace {

py::dict summary_dict(const CorrectSummary& s) {
  py::dict d;
  d["frames"] = s.frames;
  d["width"] = s.width;
  d["height"] = s.height;
  d["seconds"] = s.seconds;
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

double number(const std::string& flag, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0') usage("--" + flag + ": '" + text + "' is not a number");
  return v;
}

template <class T>
T whole(const std::string& flag, const std::string& text) {
  const double v = number(flag, text);
  if (v != static_cast<double>(static_cast<long long>(v)) || v < 0)
    usage("--" + flag + ": '" + text + "' is not a non-negative integer");
  return static_cast<T>(v);
}

// The given method flags that `name` takes, checked and resolved as `irnuc correct` does.
ParamMap method_params(const std::string& name, const std::map<std::string, double>& flags) {
  const MethodInfo& m = method(name);
  ParamMap out;
  for (const auto& [k, v] : flags) {
    if (!find_spec(m.params, k)) usage("--" + k + " does not apply to method " + m.name);
    out[k] = v;
  }
  m.resolve(out);
  return out;
}

bool any_method_takes(const std::string& flag) {
  for (const auto& m : methods())
    if (find_spec(m.params, flag)) return true;
  return false;
}

// correct's arguments (IN -o OUT --flag value ..., or --flag=value) as the job they describe.
CorrectJob job_from_args(const std::vector<std::string>& args) {
  CorrectJob job;
  std::map<std::string, double> flags;
  std::string probe, dtype = "u16", endian = "little", display;
  bool have_in = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string a = args[i], value;
    if (a.size() < 2 || a[0] != '-' || a == "-") {
      if (have_in) usage("more than one input: '" + job.input + "' and '" + a + "'");
      job.input = a;
      have_in = true;
      continue;
    }
    a = a == "-o" ? "output" : a.substr(a.rfind("--", 0) == 0 ? 2 : 1);
    if (const auto eq = a.find('='); eq != std::string::npos) {
      value = a.substr(eq + 1);
      a = a.substr(0, eq);
    } else if (a == "start-at-range" || a == "allow-gaps") {
      value = "1";  // a flag without a value
    } else {
      if (i + 1 >= args.size()) usage("--" + a + " needs a value");
      value = args[++i];
    }
    if (a == "output")
      job.output = value;
    else if (a == "method") {
      job.method = value;
      job.method_given = true;
    } else if (a == "calibration")
      job.calibration_path = value;
    else if (a == "bad-pixels")
      job.bad_pixels_path = value;
    else if (a == "stats")
      job.stats_path = value;
    else if (a == "meta")
      job.meta_path = value;
    else if (a == "probe")
      probe = value;
    else if (a == "out-dtype") {
      if (value != "u8" && value != "u16" && value != "f32")
        usage("--out-dtype: '" + value + "' is not one of u8, u16, f32");
      job.out_dtype = value;
    } else if (a == "frames")
      job.frames = parse_frame_range(value);
    else if (a == "start-at-range")
      job.start_at_range = number(a, value) != 0;
    else if (a == "state-in")
      job.state_in = value;
    else if (a == "state-out")
      job.state_out = value;
    else if (a == "width")
      job.hints.width = whole<int>(a, value);
    else if (a == "height")
      job.hints.height = whole<int>(a, value);
    else if (a == "dtype")
      dtype = value;
    else if (a == "endian") {
      if (value != "little" && value != "big")
        usage("--endian: 'little' or 'big', got '" + value + "'");
      endian = value;
    } else if (a == "file-header")
      job.hints.file_header = whole<std::uint64_t>(a, value);
    else if (a == "frame-header")
      job.hints.frame_header = whole<std::uint64_t>(a, value);
    else if (a == "max-pixels")
      job.hints.max_pixels = whole<std::int64_t>(a, value);
    else if (a == "max-memory")
      job.hints.max_memory = parse_byte_size(value);
    else if (a == "allow-gaps")
      job.hints.allow_gaps = number(a, value) != 0;
    else if (a == "codec")
      job.hints.codec = value;
    else if (a == "display")
      display = value;
    else if (any_method_takes(a))
      flags[a] = number(a, value);
    else
      usage("unknown option --" + a);
  }
  if (!have_in) usage("IN is required");
  if (job.output.empty()) usage("--output is required");
  job.hints.type = parse_pixel_type(dtype);
  job.hints.big_endian = endian == "big";
  if (!display.empty()) job.hints.display = parse_display(display);
  // With a saved state and no --method, the state's method runs.
  if (!job.state_in.empty() && !job.method_given && is_state_file(job.state_in))
    job.method = load_state_file(job.state_in).method;
  job.params = method_params(job.method, flags);
  if (!probe.empty()) {
    char comma = 0;
    std::istringstream ps(probe);
    if (!(ps >> job.probe_x >> comma >> job.probe_y) || comma != ',')
      usage("--probe expects X,Y (pixel column,row), got '" + probe + "'");
  }
  return job;
}

py::object correct_file(const std::vector<std::string>& args, bool dry_run) {
  CorrectJob job;
  try {
    job = job_from_args(args);
  } catch (const InvalidArgument& e) {
    throw py::value_error(std::string("irnuc correct: ") + e.what());
  }
  if (dry_run) return py::none();
  // The readers' warnings (gaps read past with --allow-gaps) come from the pipeline's threads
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
  m.def("_correct_file", &correct_file, py::arg("args"), py::arg("dry_run") = false, R"doc(
Runs `irnuc correct ARGS...` in this process (the CLI's job and streaming pipeline from the
pipeline library, GIL released): ARGS are correct's command-line arguments without the command name,
e.g. ["in.npy", "-o", "out.npy", "--method", "kalman", "--mask", "21"]. Returns a dict
frames, width, height, seconds, correct_seconds, mpix_per_s, params (effective, kebab-case) and
warnings (what --allow-gaps read past, each also issued as a RuntimeWarning).
Raises ValueError for bad flags (exit status 1 of the CLI), irnuc.DataError / IoError for bad
data. Every output appears only when the whole run succeeded. dry_run: only parse and check
the flags (no file is touched), return None.)doc");
  m.def("_method_halo", &method_halo, py::arg("method"), py::arg("params"), R"doc(
The halo in pixels a spatial tile needs for `method` with `params` (snake_case, None = default):
ValueError naming the whole-frame stage for methods that cannot be tiled.)doc");
}

}  // namespace irnuc::python
