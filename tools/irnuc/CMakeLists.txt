# SPDX-License-Identifier: Apache-2.0
# The irnuc command-line tool: flag parsing (CLI11) over irnuc::pipeline.
find_package(CLI11 CONFIG REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
file(GLOB IRNUC_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(irnuc_cli ${IRNUC_CLI_SOURCES})
set_target_properties(irnuc_cli PROPERTIES OUTPUT_NAME irnuc)
target_link_libraries(irnuc_cli PRIVATE irnuc::pipeline irnuc::io irnuc::core CLI11::CLI11 fmt::fmt
                                        nlohmann_json::nlohmann_json Threads::Threads irnuc_warnings)
target_compile_definitions(irnuc_cli PRIVATE IRNUC_VERSION="${PROJECT_VERSION}")
if(TARGET irnuc_video)
  target_link_libraries(irnuc_cli PRIVATE irnuc::video)
endif()
install(TARGETS irnuc_cli)
