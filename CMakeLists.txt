# SPDX-License-Identifier: Apache-2.0
# irnuc: scene-based nonuniformity correction for infrared image sequences.
cmake_minimum_required(VERSION 3.25)
project(irnuc VERSION 0.1.0 DESCRIPTION "Scene-based nonuniformity correction for infrared sequences"
        LANGUAGES CXX)

set(IRNUC_TOP ${PROJECT_IS_TOP_LEVEL})
option(IRNUC_BUILD_TESTS "Build the irnuc tests" ${IRNUC_TOP})
option(IRNUC_BUILD_TOOLS "Build the irnuc command-line tool" ${IRNUC_TOP})
option(IRNUC_BUILD_PYTHON "Build the irnuc Python module" ${IRNUC_TOP})
option(IRNUC_BUILD_BENCH "Build the irnuc benchmarks" ${IRNUC_TOP})
option(IRNUC_FUZZ "Build the libFuzzer targets in fuzz/ (clang; ASan+UBSan on all code)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

include(GNUInstallDirs)

# Warnings for irnuc's own code only (consumers and third-party headers are left alone).
add_library(irnuc_warnings INTERFACE)
target_compile_options(irnuc_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>)

find_package(Threads REQUIRED)

if(IRNUC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "irnuc: IRNUC_FUZZ=ON needs clang (libFuzzer), e.g. -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  # Every library the fuzzers link is instrumented for coverage and checked by the sanitizers.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# Video through FFmpeg's libraries: optional, because Debian builds them with GPL parts
# (libx264...). ON by default when pkg-config finds them.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IRNUC_AV QUIET IMPORTED_TARGET libavformat libavcodec libswscale libavutil)
option(IRNUC_WITH_VIDEO "Build irnuc::video (FFmpeg libraries, GPL-bound in Debian)" ${IRNUC_AV_FOUND})
if(IRNUC_WITH_VIDEO AND NOT IRNUC_AV_FOUND)
  message(FATAL_ERROR "irnuc: IRNUC_WITH_VIDEO=ON but libavformat/libavcodec/libswscale/libavutil "
                      "were not found (Debian: libavformat-dev libavcodec-dev libswscale-dev libavutil-dev)")
endif()
if(IRNUC_WITH_VIDEO)
  message(STATUS "irnuc: video support ON (FFmpeg ${IRNUC_AV_libavformat_VERSION}; GPL-bound through Debian's FFmpeg)")
else()
  message(STATUS "irnuc: video support OFF (IRNUC_WITH_VIDEO; needs libavformat-dev libavcodec-dev libswscale-dev libavutil-dev)")
endif()

# The GStreamer element: ON by default when pkg-config finds GStreamer 1.x and its video library.
pkg_check_modules(IRNUC_GST QUIET IMPORTED_TARGET gstreamer-1.0 gstreamer-base-1.0 gstreamer-video-1.0)
option(IRNUC_WITH_GSTREAMER "Build the GStreamer element irnuc (libgstirnuc.so)" ${IRNUC_GST_FOUND})
if(IRNUC_WITH_GSTREAMER AND NOT IRNUC_GST_FOUND)
  message(FATAL_ERROR "irnuc: IRNUC_WITH_GSTREAMER=ON but gstreamer-1.0/gstreamer-base-1.0/gstreamer-video-1.0 "
                      "were not found (Debian: libgstreamer1.0-dev libgstreamer-plugins-base1.0-dev)")
endif()
message(STATUS "irnuc: GStreamer element ${IRNUC_WITH_GSTREAMER} (IRNUC_WITH_GSTREAMER)")

add_subdirectory(src/core)
add_subdirectory(src/io)
if(IRNUC_WITH_VIDEO)
  add_subdirectory(src/video)
endif()
if(IRNUC_BUILD_TOOLS OR IRNUC_BUILD_PYTHON)
  add_subdirectory(src/pipeline)
endif()

if(IRNUC_BUILD_TOOLS)
  add_subdirectory(tools/irnuc)
endif()
if(IRNUC_WITH_GSTREAMER)
  add_subdirectory(gst)
endif()
if(IRNUC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(IRNUC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(IRNUC_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(IRNUC_FUZZ)
  add_subdirectory(fuzz)
endif()

# Install the libraries, headers and a CMake package (find_package(irnuc)).
include(CMakePackageConfigHelpers)
install(DIRECTORY include/irnuc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT irnucTargets NAMESPACE irnuc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/irnuc)
set(IRNUC_CONFIG_WITH_VIDEO ${IRNUC_WITH_VIDEO})
configure_package_config_file(cmake/irnucConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/irnucConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/irnuc)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/irnucConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/irnucConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/irnucConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/irnuc)
