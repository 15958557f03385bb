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
# The job layer is built whenever the CLI or the Python module is (they run on it).
option(IRNUC_BUILD_PIPELINE "Build and install irnuc::pipeline, the job layer, without the CLI and Python" OFF)
option(IRNUC_FUZZ "Build the libFuzzer targets in fuzz/ (clang; ASan+UBSan on all code)" OFF)
# Static by default (the CLI, the Python module and the GStreamer element are then
# self-contained); ON builds libirnuc.so, libirnuc_io.so, libirnuc_video.so and
# libirnuc_pipeline.so with a SONAME.
option(BUILD_SHARED_LIBS "Build irnuc's libraries as shared libraries" OFF)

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

# A shared library's ABI is fixed per minor version while the major version is 0 (as the CMake
# package's SameMinorVersion compatibility says): libirnuc.so.0.1 -> libirnuc.so.0.1.0.
# Only the namespace irnuc is exported (cmake/irnuc.map); Highway, fmt and the standard
# library's instantiations stay local, so they cannot clash with a consumer's own copies.
function(irnuc_library_properties target)
  set_target_properties(${target} PROPERTIES VERSION ${PROJECT_VERSION}
                        SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "SHARED_LIBRARY")
    set_target_properties(${target} PROPERTIES VISIBILITY_INLINES_HIDDEN ON)
    target_link_options(${target} PRIVATE
      "LINKER:--version-script=${PROJECT_SOURCE_DIR}/cmake/irnuc.map" "LINKER:--no-undefined")
    set_property(TARGET ${target} APPEND PROPERTY LINK_DEPENDS ${PROJECT_SOURCE_DIR}/cmake/irnuc.map)
  endif()
endfunction()

# An installed irnuc library: TARGET, used as irnuc::NAME (its export name) and built as
# libOUTPUT from the sources that follow, with the public headers of include/ and irnuc's own
# warnings, in the irnucTargets export, versioned as above.
function(irnuc_add_library target name output)
  add_library(${target} ${ARGN})
  add_library(irnuc::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${output} EXPORT_NAME ${name})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:irnuc_warnings>)
  irnuc_library_properties(${target})
  install(TARGETS ${target} EXPORT irnucTargets)
endfunction()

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
if(TARGET irnuc_video)
  irnuc_library_properties(irnuc_video)
endif()
if(IRNUC_BUILD_TOOLS OR IRNUC_BUILD_PYTHON OR IRNUC_BUILD_PIPELINE)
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
# irnuc::pipeline (and its headers) exists only with the tools or the Python module.
if(TARGET irnuc_pipeline)
  set(IRNUC_CONFIG_WITH_PIPELINE ON)
  install(DIRECTORY include/irnuc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
else()
  set(IRNUC_CONFIG_WITH_PIPELINE OFF)
  install(DIRECTORY include/irnuc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          PATTERN pipeline EXCLUDE PATTERN pipeline.hpp EXCLUDE)
endif()
install(EXPORT irnucTargets NAMESPACE irnuc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/irnuc)
set(IRNUC_CONFIG_WITH_VIDEO ${IRNUC_WITH_VIDEO})
configure_package_config_file(cmake/irnucConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/irnucConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/irnuc)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/irnucConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/irnucConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/irnucConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/irnuc)

# pkg-config files: irnuc (core + io), with video irnuc-video, with the job layer
# irnuc-pipeline. Static archives carry no dependencies of their own, so theirs are public
# (Requires/Libs); a shared build keeps them private (needed only for `pkg-config --static`).
set(IRNUC_PC_CORE_DEPS "libtiff-4 libpng libhwy libhwy-contrib")
set(IRNUC_PC_VIDEO_DEPS "libavformat libavcodec libswscale libavutil")
set(IRNUC_PC_PIPELINE_DEPS "fmt")  # nlohmann_json is header-only and used by no public header
if(BUILD_SHARED_LIBS)
  set(IRNUC_PC_CORE "Requires.private: ${IRNUC_PC_CORE_DEPS}\nLibs: -L\${libdir} -lirnuc_io -lirnuc\nLibs.private: -pthread")
  set(IRNUC_PC_VIDEO "Requires: irnuc = ${PROJECT_VERSION}\nRequires.private: ${IRNUC_PC_VIDEO_DEPS}")
  set(IRNUC_PC_PIPELINE "Requires: irnuc = ${PROJECT_VERSION}\nRequires.private: ${IRNUC_PC_PIPELINE_DEPS}")
else()
  set(IRNUC_PC_CORE "Requires: ${IRNUC_PC_CORE_DEPS}\nLibs: -L\${libdir} -lirnuc_io -lirnuc -pthread")
  set(IRNUC_PC_VIDEO "Requires: irnuc = ${PROJECT_VERSION} ${IRNUC_PC_VIDEO_DEPS}")
  set(IRNUC_PC_PIPELINE "Requires: irnuc = ${PROJECT_VERSION} ${IRNUC_PC_PIPELINE_DEPS}")
endif()
# Relocatable: the prefix is found from the .pc file's own folder (cmake --install --prefix).
file(RELATIVE_PATH IRNUC_PC_TO_PREFIX "${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig" "${CMAKE_INSTALL_PREFIX}")
string(REGEX REPLACE "/$" "" IRNUC_PC_TO_PREFIX "${IRNUC_PC_TO_PREFIX}")
foreach(pc irnuc irnuc-video irnuc-pipeline)
  if((pc STREQUAL "irnuc-video" AND NOT IRNUC_WITH_VIDEO) OR
     (pc STREQUAL "irnuc-pipeline" AND NOT TARGET irnuc_pipeline))
    continue()
  endif()
  configure_file(cmake/${pc}.pc.in ${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endforeach()
