// SPDX-License-Identifier: Apache-2.0
// The irnuc._irnuc extension module: exception mapping and the pieces bound in the other files.
#include "irnuc/io.hpp"
#ifdef IRNUC_HAVE_VIDEO
#include "irnuc/video.hpp"
#endif
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "irnuc/error.hpp"

PYBIND11_MODULE(_irnuc, m) {
  namespace py = pybind11;
  m.doc() = "irnuc C++ core bindings (use the irnuc package, not this module directly)";
  m.attr("__version__") = IRNUC_VERSION;
#ifdef IRNUC_HAVE_VIDEO
  irnuc::enable_video();
#endif
  m.attr("has_video") = irnuc::video_enabled();
  // DataError (corrupt or truncated data) is a ValueError, IoError (the OS refused) an OSError;
  // IoError derives from DataError in C++, so it is registered last to be tried first.
  py::register_exception<irnuc::DataError>(m, "DataError", PyExc_ValueError);
  py::register_exception<irnuc::IoError>(m, "IoError", PyExc_OSError);
  irnuc::python::bind_corrector(m);
  irnuc::python::bind_io(m);
  irnuc::python::bind_simulate(m);
  irnuc::python::bind_metrics(m);
  irnuc::python::bind_correct_file(m);
}
