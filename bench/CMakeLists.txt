# SPDX-License-Identifier: Apache-2.0
# Google Benchmark microbenchmarks of the kalman kernel and the local mean (items/s = pixels/s).
find_package(benchmark REQUIRED)
add_executable(irnuc_bench kalman_bench.cpp)
target_link_libraries(irnuc_bench PRIVATE irnuc::core benchmark::benchmark irnuc_warnings)
# The kernel-level benchmarks call the core's internal kernel API directly.
target_include_directories(irnuc_bench PRIVATE ${PROJECT_SOURCE_DIR}/src/core)
