# SPDX-License-Identifier: Apache-2.0
# irnuc tests: one GoogleTest executable per area; test files are picked up by directory.
find_package(GTest REQUIRED)
include(GoogleTest)

set(IRNUC_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Real camera data (optional)")

function(irnuc_test_exe name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(${name} ${srcs})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main irnuc_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src/core)
  target_compile_definitions(${name} PRIVATE IRNUC_SHARED_DATA="${IRNUC_SHARED_DATA}"
                                             IRNUC_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

irnuc_test_exe(irnuc_core_tests core irnuc::core)
# src/core's rooms keep to the layering their CMake targets declare.
add_test(NAME core_layering COMMAND ${CMAKE_COMMAND} -DCORE=${PROJECT_SOURCE_DIR}/src/core
         "-DROOMS=${IRNUC_CORE_ROOMS}" -P ${CMAKE_CURRENT_SOURCE_DIR}/layering.cmake)
irnuc_test_exe(irnuc_io_tests io irnuc::io irnuc::core)
# The soak test (issue 11): every method over 10^5 frames; `ctest -L soak` runs only it.
file(GLOB IRNUC_SOAK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/soak/*.cpp)
add_executable(irnuc_soak_tests ${IRNUC_SOAK_SOURCES})
target_link_libraries(irnuc_soak_tests PRIVATE irnuc::core GTest::gtest GTest::gtest_main irnuc_warnings)
gtest_discover_tests(irnuc_soak_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS soak)
# Every method's declared working bytes against what it allocates, counted by the executable's own
# operator new (so in an executable of its own).
add_executable(irnuc_memory_tests ${CMAKE_CURRENT_SOURCE_DIR}/memory/method_memory_test.cpp)
target_link_libraries(irnuc_memory_tests PRIVATE irnuc::core GTest::gtest GTest::gtest_main irnuc_warnings)
target_include_directories(irnuc_memory_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
gtest_discover_tests(irnuc_memory_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
if(TARGET irnuc_video AND TARGET irnuc_io_tests)
  # libav itself too: tests write videos with timestamps irnuc's writer never makes.
  target_link_libraries(irnuc_io_tests PRIVATE irnuc::video PkgConfig::IRNUC_AV)
endif()
if(IRNUC_BUILD_TOOLS)
  irnuc_test_exe(irnuc_cli_tests cli irnuc::io irnuc::core)
  if(TARGET irnuc_cli_tests)
    if(TARGET irnuc_video)
      target_link_libraries(irnuc_cli_tests PRIVATE irnuc::video PkgConfig::IRNUC_AV)
    endif()
    target_compile_definitions(irnuc_cli_tests PRIVATE IRNUC_CLI="$<TARGET_FILE:irnuc_cli>")
    add_dependencies(irnuc_cli_tests irnuc_cli)
  endif()
endif()

# The GStreamer element against the CLI (GST_PLUGIN_PATH = the build's gst folder); skipped
# (exit 77) when gst-launch-1.0 is not installed.
if(TARGET gstirnuc AND TARGET irnuc_cli)
  add_test(NAME gstreamer_element
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gst/gst_test.sh $<TARGET_FILE:irnuc_cli>
                   ${PROJECT_BINARY_DIR}/gst ${CMAKE_CURRENT_BINARY_DIR}/gst-work)
  set_tests_properties(gstreamer_element PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
endif()

# Install + find_package, checked by a tiny downstream project.
add_test(NAME install_and_find_package
         COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DBUILD=${PROJECT_BINARY_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(install_and_find_package PROPERTIES TIMEOUT 300)
