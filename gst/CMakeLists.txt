# SPDX-License-Identifier: Apache-2.0
# libgstirnuc.so: the GStreamer element `irnuc` (see gstirnuc.cpp).
add_library(gstirnuc MODULE gstirnuc.cpp method_properties.cpp)
target_link_libraries(gstirnuc PRIVATE irnuc::pipeline irnuc::io irnuc::core PkgConfig::IRNUC_GST irnuc_warnings)
target_compile_definitions(gstirnuc PRIVATE IRNUC_VERSION="${PROJECT_VERSION}")
# In the build tree every plugin of the project sits in build/gst (GST_PLUGIN_PATH for tests).
set_target_properties(gstirnuc PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/gst)
# GStreamer's own plugin folder relative to its prefix (Debian: lib/x86_64-linux-gnu/gstreamer-1.0),
# so `cmake --install --prefix /usr` puts the plugin where gst-inspect finds it; other prefixes
# need GST_PLUGIN_PATH=<prefix>/<that folder>.
pkg_get_variable(IRNUC_GST_PLUGINSDIR gstreamer-1.0 pluginsdir)
pkg_get_variable(IRNUC_GST_PREFIX gstreamer-1.0 prefix)
string(REGEX REPLACE "^${IRNUC_GST_PREFIX}/" "" IRNUC_GST_REL "${IRNUC_GST_PLUGINSDIR}")
if(IS_ABSOLUTE "${IRNUC_GST_REL}")
  set(IRNUC_GST_REL "${CMAKE_INSTALL_LIBDIR}/gstreamer-1.0")
endif()
set(IRNUC_GST_PLUGIN_DIR "${IRNUC_GST_REL}" CACHE STRING
    "Install folder of libgstirnuc.so (relative to the install prefix, or absolute)")
install(TARGETS gstirnuc LIBRARY DESTINATION ${IRNUC_GST_PLUGIN_DIR})
# GStreamer searches only its own folder (and ~/.local/share/gstreamer-1.0/plugins): say what to
# export when the plugin went elsewhere, e.g. under the default prefix /usr/local.
install(CODE "
  set(dir \"${IRNUC_GST_PLUGIN_DIR}\")
  if(NOT IS_ABSOLUTE \"\${dir}\")
    set(dir \"\${CMAKE_INSTALL_PREFIX}/\${dir}\")
  endif()
  if(NOT dir STREQUAL \"${IRNUC_GST_PLUGINSDIR}\")
    message(STATUS \"irnuc: GStreamer does not search \${dir}; for gst-inspect-1.0 irnuc: export GST_PLUGIN_PATH=\${dir}\")
  endif()")
