# SPDX-License-Identifier: Apache-2.0
# The irnuc command-line tool.
include(${CMAKE_CURRENT_SOURCE_DIR}/correct_job.cmake)
file(GLOB IRNUC_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(f cli_common.cpp correct_args.cpp)
  list(REMOVE_ITEM IRNUC_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${f})
endforeach()
add_executable(irnuc_cli ${IRNUC_CLI_SOURCES})
set_target_properties(irnuc_cli PROPERTIES OUTPUT_NAME irnuc)
target_link_libraries(irnuc_cli PRIVATE irnuc_correct_job irnuc::io irnuc::core CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json Threads::Threads
                                        irnuc_warnings)
target_compile_definitions(irnuc_cli PRIVATE IRNUC_VERSION="${PROJECT_VERSION}"
                           IRNUC_PYTHON_DIR="${PROJECT_BINARY_DIR}/python")
if(TARGET irnuc_video)
  target_link_libraries(irnuc_cli PRIVATE irnuc::video)
endif()
install(TARGETS irnuc_cli)
