# SPDX-License-Identifier: Apache-2.0
# irnuc::video — video sequences through FFmpeg's libavformat/libavcodec/libswscale (optional).
add_library(irnuc_video video_reader.cpp video_writer.cpp video.cpp)
add_library(irnuc::video ALIAS irnuc_video)
set_target_properties(irnuc_video PROPERTIES OUTPUT_NAME irnuc_video EXPORT_NAME video)
target_include_directories(irnuc_video PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(irnuc_video PRIVATE ${PROJECT_SOURCE_DIR}/src/io)
target_link_libraries(irnuc_video PUBLIC irnuc_io
  PRIVATE PkgConfig::IRNUC_AV $<BUILD_INTERFACE:irnuc_warnings>)
target_compile_definitions(irnuc_video INTERFACE IRNUC_HAVE_VIDEO=1)
install(TARGETS irnuc_video EXPORT irnucTargets)
