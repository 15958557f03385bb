# SPDX-License-Identifier: Apache-2.0
# irnuc::core — the NUC methods, metrics and simulation; no file I/O.
#
# Its rooms, each an object library that may use only the rooms it links (tests/core/layering.cmake
# checks the #includes against these lists), all made into the one library libirnuc:
#   framework  the corrector base, state files and their bounds, input guard, threads, names
#   engine     the kernels: window sums, the Kalman kernels and their stages, registration
#   badpix     bad-pixel maps and their replacement
#   methods    one file per method, the method declaration and the registry
#   sim        the simulator (scenes, motion, fixed pattern, temporal noise)
#   metrics    the quality metrics and their table
set(IRNUC_CORE_ROOMS "" CACHE INTERNAL "")
function(irnuc_core_room room)
  cmake_parse_arguments(R "" "" "USES;SOURCES" ${ARGN})
  add_library(irnuc_core_${room} OBJECT ${R_SOURCES})
  target_include_directories(irnuc_core_${room} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_features(irnuc_core_${room} PUBLIC cxx_std_20)
  target_link_libraries(irnuc_core_${room} PRIVATE irnuc_warnings)
  foreach(dep IN LISTS R_USES)
    target_link_libraries(irnuc_core_${room} PUBLIC irnuc_core_${dep})
  endforeach()
  if(BUILD_SHARED_LIBS)
    set_target_properties(irnuc_core_${room} PROPERTIES VISIBILITY_INLINES_HIDDEN ON)
  endif()
  string(REPLACE ";" "," uses "${R_USES}")
  set(IRNUC_CORE_ROOMS ${IRNUC_CORE_ROOMS} "${room}:${uses}" CACHE INTERNAL "")
endfunction()

irnuc_core_room(framework SOURCES
  framework/common.cpp framework/number_text.cpp framework/nearest_name.cpp
  framework/input_guard.cpp framework/state.cpp framework/thread_pool.cpp
  framework/behind_worker.cpp framework/large_plane.cpp)
irnuc_core_room(engine USES framework SOURCES
  engine/boxmean.cpp engine/kalman_rules.cpp engine/kalman_kernel.cpp engine/kalman_kernel_simd.cpp
  engine/kalman_staged.cpp engine/rival_filters.cpp engine/mr_register.cpp engine/mr_update.cpp
  engine/line_profile.cpp engine/line_solve.cpp engine/shading_solve.cpp engine/gaussian_simd.cpp
  engine/mr_register_simd.cpp engine/widen_simd.cpp engine/similarity_register.cpp
  engine/pair_rows_simd.cpp)
irnuc_core_room(badpix USES framework SOURCES badpix/bad_pixels.cpp badpix/bad_pixel_map.cpp)
irnuc_core_room(methods USES framework engine badpix SOURCES
  methods/registry.cpp methods/kalman.cpp methods/kalman_dg.cpp methods/kalman_robust.cpp
  methods/kalman_mr.cpp methods/structured.cpp methods/two_point.cpp methods/rival_cs.cpp
  methods/rival_lms.cpp methods/rival_highpass.cpp)
irnuc_core_room(sim SOURCES
  sim/simulate.cpp sim/sim_lowfreq.cpp sim/sim_random.cpp sim/sim_motion.cpp sim/sim_scene.cpp)
irnuc_core_room(metrics SOURCES metrics/metrics.cpp metrics/ghost_metrics.cpp)

# The Highway kernels dispatch at run time over the x86 targets; foreach_target.h re-includes the
# SIMD source by its path from src/core, which is on the include path above.
find_package(hwy REQUIRED)
target_link_libraries(irnuc_core_engine PRIVATE hwy::hwy hwy::hwy_contrib)
# SIMD and scalar kernels agree bit for bit only if the compiler fuses no multiply-adds.
set_source_files_properties(engine/kalman_kernel.cpp engine/kalman_kernel_simd.cpp
  engine/gaussian_simd.cpp engine/rival_filters.cpp engine/mr_register_simd.cpp
  engine/pair_rows_simd.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

set(objects)
foreach(entry IN LISTS IRNUC_CORE_ROOMS)
  string(REGEX REPLACE ":.*" "" room "${entry}")
  list(APPEND objects $<TARGET_OBJECTS:irnuc_core_${room}>)
endforeach()
irnuc_add_library(irnuc_core core irnuc ${objects})
target_compile_features(irnuc_core PUBLIC cxx_std_20)
target_link_libraries(irnuc_core PUBLIC Threads::Threads)
target_link_libraries(irnuc_core PRIVATE hwy::hwy hwy::hwy_contrib)
