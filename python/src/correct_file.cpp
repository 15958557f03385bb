// SPDX-License-Identifier: Apache-2.0
// irnuc._correct_file (the `irnuc correct` run, same flags and code) and the methods' spatial
// reach for tiling (irnuc._method_halo).
#include <string>
#include <vector>

#include <pybind11/stl.h>
#include <CLI/CLI.hpp>

#include "bindings.hpp"
#include "correct_args.hpp"
#include "correct_job.hpp"
#include "irnuc/error.hpp"

namespace irnuc::python {

namespace {

py::dict summary_dict(const cli::CorrectSummary& s) {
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

py::object correct_file(const std::vector<std::string>& args, bool dry_run) {
  CLI::App app{"irnuc correct"};
  cli::CorrectArgs a;
  cli::add_correct_options(&app, a);
  std::vector<std::string> rev(args.rbegin(), args.rend());  // CLI11 pops from the back
  try {
    app.parse(rev);
  } catch (const CLI::ParseError& e) {
    throw py::value_error(std::string("irnuc correct: ") + e.what());
  }
  cli::CorrectJob job;
  try {
    job = cli::make_correct_job(a);
  } catch (const InvalidArgument& e) {
    throw py::value_error(std::string("irnuc correct: ") + e.what());
  }
  if (dry_run) return py::none();
  cli::CorrectSummary s;
  {
    py::gil_scoped_release nogil;
    s = cli::run_correct_job(job, /*progress=*/false);
  }
  return summary_dict(s);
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
Runs `irnuc correct ARGS...` in this process (the CLI's own flag parser, job and streaming
pipeline, GIL released): ARGS are correct's command-line arguments without the command name,
e.g. ["in.npy", "-o", "out.npy", "--method", "kalman", "--mask", "21"]. Returns a dict
frames, width, height, seconds, correct_seconds, mpix_per_s and params (effective, kebab-case).
Raises ValueError for bad flags (exit status 1 of the CLI), irnuc.DataError / IoError for bad
data. Every output appears only when the whole run succeeded. dry_run: only parse and check
the flags (no file is touched), return None.)doc");
  m.def("_method_halo", &method_halo, py::arg("method"), py::arg("params"), R"doc(
The halo in pixels a spatial tile needs for `method` with `params` (snake_case, None = default):
ValueError naming the whole-frame stage for methods that cannot be tiled.)doc");
}

}  // namespace irnuc::python
