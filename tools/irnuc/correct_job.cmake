# SPDX-License-Identifier: Apache-2.0
# irnuc_correct_job: the file-to-file correction run of `irnuc correct` (its flags, the job and
# the streaming pipeline), a static library shared by the CLI and the Python module so both run
# the same code. Included from tools/irnuc and, when the CLI is not built, from python/.
find_package(CLI11 CONFIG REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
set(_irnuc_job_dir ${CMAKE_CURRENT_LIST_DIR})
add_library(irnuc_correct_job STATIC
  ${_irnuc_job_dir}/bad_pixel_io.cpp
  ${_irnuc_job_dir}/cli_common.cpp
  ${_irnuc_job_dir}/correct_args.cpp
  ${_irnuc_job_dir}/correct_job.cpp
  ${_irnuc_job_dir}/pipeline.cpp)
set_target_properties(irnuc_correct_job PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(irnuc_correct_job PUBLIC ${_irnuc_job_dir})
target_link_libraries(irnuc_correct_job PUBLIC irnuc::io irnuc::core CLI11::CLI11 fmt::fmt
                      nlohmann_json::nlohmann_json Threads::Threads PRIVATE irnuc_warnings)
