# SPDX-License-Identifier: Apache-2.0
# irnuc::core — the NUC methods, metrics and simulation; no file I/O.
irnuc_add_library(irnuc_core core irnuc
  common.cpp
  number_text.cpp
  nearest_name.cpp
  boxmean.cpp
  registry.cpp
  input_guard.cpp
  state.cpp
  bad_pixels.cpp
  bad_pixel_map.cpp
  kalman.cpp
  kalman_rules.cpp
  kalman_kernel.cpp
  kalman_staged.cpp
  kalman_dg.cpp
  kalman_mr.cpp
  structured.cpp
  kalman_robust.cpp
  two_point.cpp
  rival_filters.cpp
  rival_cs.cpp
  rival_lms.cpp
  rival_highpass.cpp
  metrics.cpp
  simulate.cpp
  mr_register.cpp
  mr_update.cpp
  sim_lowfreq.cpp
  sim_random.cpp
  sim_motion.cpp
  sim_scene.cpp
  ghost_metrics.cpp
)
target_compile_features(irnuc_core PUBLIC cxx_std_20)
target_link_libraries(irnuc_core PUBLIC Threads::Threads)

# The `kalman` kernel: Highway SIMD with runtime dispatch over the x86 targets, and its workers.
find_package(hwy REQUIRED)
target_sources(irnuc_core PRIVATE kalman_kernel_simd.cpp thread_pool.cpp)
# foreach_target.h re-includes the SIMD source by name, so its directory must be on the path.
target_include_directories(irnuc_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(irnuc_core PRIVATE hwy::hwy)
# SIMD and scalar kernels agree bit for bit only if the compiler fuses no multiply-adds.
set_source_files_properties(kalman_kernel.cpp kalman_kernel_simd.cpp PROPERTIES
  COMPILE_OPTIONS -ffp-contract=off)
