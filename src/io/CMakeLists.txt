# SPDX-License-Identifier: Apache-2.0
# irnuc::io — sequence readers and writers (npy, TIFF, raw, PNG/PGM folders, stdin/stdout).
find_package(PkgConfig REQUIRED)
# The prefixes must match cmake/irnucConfig.cmake.in: the exported link interface names them.
pkg_check_modules(IRNUC_TIFF REQUIRED IMPORTED_TARGET libtiff-4)
pkg_check_modules(IRNUC_PNG REQUIRED IMPORTED_TARGET libpng)
# Header-only, for the state file's JSON header.
find_package(nlohmann_json REQUIRED)

irnuc_add_library(irnuc_io io irnuc_io
  errors.cpp
  natural_sort.cpp
  pixels.cpp
  mapped_file.cpp
  temporaries.cpp
  writer.cpp
  raw.cpp
  npy.cpp
  tiff.cpp
  png.cpp
  pgm.cpp
  image_folder.cpp
  display.cpp
  io.cpp
  formats.cpp
  frame_range.cpp
  state_file.cpp
  output_guard.cpp
  first_frame.cpp
  memory_budget.cpp
)
target_link_libraries(irnuc_io PUBLIC irnuc_core
  PRIVATE PkgConfig::IRNUC_TIFF PkgConfig::IRNUC_PNG $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
# Only a flag for the error text ("built without video support" or "not enabled"): the io
# library never links FFmpeg.
if(IRNUC_WITH_VIDEO)
  target_compile_definitions(irnuc_io PRIVATE IRNUC_VIDEO_BUILT=1)
endif()
