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

# The man page irnuc(1), written from the built tool's own --help (cmake/irnuc_man.cmake), so it
# cannot fall behind the flags; `cmake --install` puts it where `man irnuc` finds it.
if(NOT CMAKE_CROSSCOMPILING)
  set(IRNUC_MAN_PAGE ${CMAKE_CURRENT_BINARY_DIR}/irnuc.1 CACHE INTERNAL "the generated irnuc(1)")
  add_custom_command(
    OUTPUT ${IRNUC_MAN_PAGE}
    COMMAND ${CMAKE_COMMAND} -DIRNUC=$<TARGET_FILE:irnuc_cli> -DOUT=${IRNUC_MAN_PAGE}
            -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/irnuc_man.cmake
    DEPENDS irnuc_cli ${PROJECT_SOURCE_DIR}/cmake/irnuc_man.cmake
    COMMENT "Writing the man page irnuc.1 from irnuc --help"
    VERBATIM)
  add_custom_target(irnuc_man ALL DEPENDS ${IRNUC_MAN_PAGE})
  install(FILES ${IRNUC_MAN_PAGE} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endif()
