# SPDX-License-Identifier: Apache-2.0
# irnuc_correct_job: the flags of `irnuc correct` over irnuc::pipeline, a static library shared
# by the CLI and the Python module so both run the same code. Included from tools/irnuc and,
# when the CLI is not built, from python/.
find_package(CLI11 CONFIG REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
add_library(irnuc_correct_job STATIC ${CMAKE_CURRENT_LIST_DIR}/correct_args.cpp)
set_target_properties(irnuc_correct_job PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(irnuc_correct_job PUBLIC ${CMAKE_CURRENT_LIST_DIR})
target_link_libraries(irnuc_correct_job PUBLIC irnuc::pipeline CLI11::CLI11 PRIVATE irnuc_warnings)
