# SPDX-License-Identifier: Apache-2.0
# The irnuc Python package: the pybind11 extension irnuc._irnuc plus the pure-Python modules,
# assembled in ${PROJECT_BINARY_DIR}/python/irnuc so the build tree is importable as is
# (PYTHONPATH=build/python) and the CLI's report runner finds it there.

# The interpreter the extension is built for: -DPython3_EXECUTABLE=... (pip passes the one it
# runs under, see setup.py); without one, Debian's /usr/bin/python3 rather than whatever python3
# comes first on PATH (a bare pyenv build may shadow it and lack NumPy).
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter for the irnuc module")
endif()
find_package(Python3 COMPONENTS Interpreter Development)
if(NOT Python3_FOUND)
  message(WARNING "irnuc: Python 3 development files not found; the Python module is not built")
  return()
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(WARNING "irnuc: pybind11 (pybind11-dev) not found; the Python module is not built")
  return()
endif()

set(IRNUC_PY_OUT ${PROJECT_BINARY_DIR}/python/irnuc)

pybind11_add_module(_irnuc MODULE NO_EXTRAS  # no LTO: the core is linked as plain static libraries
  src/module.cpp
  src/numpy_frames.cpp
  src/bind_corrector.cpp
  src/bind_io.cpp
  src/bind_simulate.cpp
  src/kwargs_params.cpp
  src/bind_metrics.cpp
  src/bind_correct_file.cpp)
# irnuc._correct_file runs the same correct job as `irnuc correct` (irnuc::pipeline).
target_link_libraries(_irnuc PRIVATE irnuc::pipeline irnuc::io irnuc::core irnuc_warnings)
if(TARGET irnuc_video)
  target_link_libraries(_irnuc PRIVATE irnuc::video)
endif()
target_compile_definitions(_irnuc PRIVATE IRNUC_VERSION="${PROJECT_VERSION}")
set_target_properties(_irnuc PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${IRNUC_PY_OUT})

# The pure-Python modules are copied (not symlinked) so the build tree matches what is
# installed; CONFIGURE_DEPENDS + configure_file re-copy them when they change.
file(GLOB IRNUC_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/irnuc/*.py)
foreach(f ${IRNUC_PY_SOURCES})
  get_filename_component(n ${f} NAME)
  configure_file(${f} ${IRNUC_PY_OUT}/${n} COPYONLY)
endforeach()

# Install into the site directory Debian's /usr/bin/python3 searches for the prefix:
# /usr/lib/python3/dist-packages for /usr, else PREFIX/lib/python3.X/dist-packages (on sys.path
# for /usr/local; any other prefix needs PYTHONPATH).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(_irnuc_site lib/python3/dist-packages)
else()
  set(_irnuc_site lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
endif()
set(IRNUC_PYTHON_INSTALL_DIR ${_irnuc_site} CACHE STRING
    "Where the irnuc Python package is installed, relative to the install prefix")
install(TARGETS _irnuc LIBRARY DESTINATION ${IRNUC_PYTHON_INSTALL_DIR}/irnuc COMPONENT python)
install(FILES ${IRNUC_PY_SOURCES} DESTINATION ${IRNUC_PYTHON_INSTALL_DIR}/irnuc COMPONENT python)

# `irnuc report` and `irnuc demo` run the package: from the install next to the executable
# (IRNUC_PYTHON_INSTALL_DIR, relative to bin/ when it is relative) or else from this build tree.
# Building the CLI builds the extension too, so the report never finds the .py files without it.
if(TARGET irnuc_cli)
  add_dependencies(irnuc_cli _irnuc)
  if(IS_ABSOLUTE "${IRNUC_PYTHON_INSTALL_DIR}")
    set(_irnuc_py_installed "${IRNUC_PYTHON_INSTALL_DIR}")
  else()
    file(RELATIVE_PATH _irnuc_py_installed ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
         ${CMAKE_INSTALL_PREFIX}/${IRNUC_PYTHON_INSTALL_DIR})
  endif()
  target_compile_definitions(irnuc_cli PRIVATE IRNUC_PYTHON_BUILD_DIR="${PROJECT_BINARY_DIR}/python"
                             IRNUC_PYTHON_INSTALLED="${_irnuc_py_installed}")
endif()
