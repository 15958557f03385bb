# SPDX-License-Identifier: Apache-2.0
# irnuc::pipeline — the streaming pipeline and the correct, compare, simulate and evaluate jobs as
# plain structs (public: include/irnuc/pipeline.hpp), shared by the CLI and the Python module so
# both run the same code. No flag parsing: the front ends build the structs. The headers here
# (progress line, atomic text files) are the in-tree front ends' only and are not installed.
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
irnuc_add_library(irnuc_pipeline pipeline irnuc_pipeline
  bad_pixel_io.cpp
  compare_job.cpp
  compare_verdict.cpp
  correct_job.cpp
  evaluate.cpp
  job_output.cpp
  pipeline.cpp
  progress.cpp
  run_request.cpp
  simulate_job.cpp)
target_include_directories(irnuc_pipeline PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(irnuc_pipeline PUBLIC irnuc::io irnuc::core Threads::Threads
                      PRIVATE fmt::fmt $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
