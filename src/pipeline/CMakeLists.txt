# SPDX-License-Identifier: Apache-2.0
# irnuc::pipeline — the streaming pipeline and the correct, compare and simulate jobs, shared by
# the CLI and the Python module so both run the same code.
find_package(CLI11 CONFIG REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
add_library(irnuc_pipeline STATIC
  bad_pixel_io.cpp
  compare_job.cpp
  correct_job.cpp
  evaluate.cpp
  pipeline.cpp
  simulate_job.cpp
  ${PROJECT_SOURCE_DIR}/tools/irnuc/cli_common.cpp)
add_library(irnuc::pipeline ALIAS irnuc_pipeline)
set_target_properties(irnuc_pipeline PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(irnuc_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           ${PROJECT_SOURCE_DIR}/tools/irnuc)
target_link_libraries(irnuc_pipeline PUBLIC irnuc::io irnuc::core CLI11::CLI11 fmt::fmt
                      nlohmann_json::nlohmann_json Threads::Threads PRIVATE irnuc_warnings)
