# SPDX-License-Identifier: Apache-2.0
# irnuc::pipeline — the streaming pipeline and the correct, compare and simulate jobs as plain
# structs (correct_job.hpp, compare_job.hpp, simulate_job.hpp...), shared by the CLI and the
# Python module so both run the same code. No flag parsing: the front ends build the structs.
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
add_library(irnuc_pipeline STATIC
  bad_pixel_io.cpp
  compare_job.cpp
  correct_job.cpp
  evaluate.cpp
  job_output.cpp
  pipeline.cpp
  progress.cpp
  simulate_job.cpp)
add_library(irnuc::pipeline ALIAS irnuc_pipeline)
set_target_properties(irnuc_pipeline PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(irnuc_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(irnuc_pipeline PUBLIC irnuc::io irnuc::core Threads::Threads
                      PRIVATE fmt::fmt nlohmann_json::nlohmann_json irnuc_warnings)
