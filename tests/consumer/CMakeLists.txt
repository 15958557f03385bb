# SPDX-License-Identifier: Apache-2.0
# A tiny downstream project: checks that an installed irnuc works through find_package.
cmake_minimum_required(VERSION 3.25)
project(irnuc_consumer LANGUAGES CXX)
find_package(irnuc 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE irnuc::core irnuc::io)
if(TARGET irnuc::pipeline)
  target_link_libraries(consumer PRIVATE irnuc::pipeline)
  target_compile_definitions(consumer PRIVATE IRNUC_CONSUMER_PIPELINE=1)
endif()
if(irnuc_WITH_VIDEO)
  target_link_libraries(consumer PRIVATE irnuc::video)  # FFmpeg's libraries must resolve here
endif()
