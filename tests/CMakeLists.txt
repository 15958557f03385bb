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
    if(TARGET irnuc_man)
      target_compile_definitions(irnuc_cli_tests PRIVATE IRNUC_MAN_PAGE="${IRNUC_MAN_PAGE}")
      add_dependencies(irnuc_cli_tests irnuc_man)
    endif()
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

# A run opens its --state-in file once (CLI, Python module, GStreamer element), counted by an
# LD_PRELOAD shim; Linux/glibc only.
if(IRNUC_BUILD_TOOLS AND TARGET irnuc_cli AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_library(irnuc_count_opens MODULE open_count/count_opens.cpp)
  set_target_properties(irnuc_count_opens PROPERTIES PREFIX "" OUTPUT_NAME count_opens)
  target_link_libraries(irnuc_count_opens PRIVATE ${CMAKE_DL_LIBS})
  set(_py_dir "")
  if(IRNUC_BUILD_PYTHON)  # python/ is configured after tests/: no target to ask yet
    set(_py_dir "${PROJECT_BINARY_DIR}/python")
  endif()
  set(_gst_dir "")
  if(TARGET gstirnuc)
    set(_gst_dir "${PROJECT_BINARY_DIR}/gst")
  endif()
  add_test(NAME state_opened_once
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/open_count/state_opened_once.sh
                   $<TARGET_FILE:irnuc_cli> $<TARGET_FILE:irnuc_count_opens>
                   ${CMAKE_CURRENT_BINARY_DIR}/open-count-work "${_py_dir}" "${_gst_dir}")
  set_tests_properties(state_opened_once PROPERTIES TIMEOUT 300)
endif()
# The same consumer against a BUILD_SHARED_LIBS=ON build of the libraries alone (built from this
# source with this build's compiler and launcher, e.g. ccache), installed to a scratch prefix.
add_test(NAME install_shared_and_find_package
         COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DSHARED_FROM=${PROJECT_SOURCE_DIR} -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
                 -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer-shared-work
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(install_shared_and_find_package PROPERTIES TIMEOUT 1200)
