# Install tree and CMake package, included at the end of the top-level CMakeLists.txt:
#   <prefix>/bin/pntfuse                      host (installed by apps/pntfuse, RPATH $ORIGIN/../lib)
#   <prefix>/lib/libpntfuse_sdk.so*           plugin SDK
#   <prefix>/lib/pntfuse/plugins/<name>.so    built-in plugins (pntfuse_add_plugin; RPATH $ORIGIN/../..)
#   <prefix>/include/pntfuse/                 SDK headers (+ testing/conformance.hpp)
#   <prefix>/lib/cmake/pntfuse/               pntfuseConfig.cmake, version, targets, PntfusePlugin.cmake
include(CMakePackageConfigHelpers)
set(PNTFUSE_CMAKE_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/pntfuse")

install(TARGETS pntfuse_sdk EXPORT pntfuseTargets
  LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  INCLUDES DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(DIRECTORY "${PROJECT_SOURCE_DIR}/framework/include/pntfuse"
  DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(EXPORT pntfuseTargets NAMESPACE pntfuse:: DESTINATION "${PNTFUSE_CMAKE_INSTALL_DIR}")

if(TARGET pntfuse_conformance)
  # The kit loads the reference inertial block with the host's loader, installed beside it.
  install(TARGETS pntfuse_conformance pntfuse_runtime_loader EXPORT pntfuseConformanceTargets
    ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}")
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/framework/testing/include/pntfuse"
    DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
  install(EXPORT pntfuseConformanceTargets NAMESPACE pntfuse::
    DESTINATION "${PNTFUSE_CMAKE_INSTALL_DIR}")
endif()

# The plugin API version, from the header that defines it, for find_package users.
file(STRINGS "${PROJECT_SOURCE_DIR}/framework/include/pntfuse/version.hpp" api_line
  REGEX "kPluginApiVersion = [0-9]+")
string(REGEX REPLACE ".*kPluginApiVersion = ([0-9]+).*" "\\1" PNTFUSE_PLUGIN_API_VERSION "${api_line}")

configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/pntfuseConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/pntfuseConfig.cmake"
  INSTALL_DESTINATION "${PNTFUSE_CMAKE_INSTALL_DIR}"
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_LIBDIR)
# While pntfuse is 0.x the plugin API may change with any minor release, so a plugin project
# asking for 0.1 accepts 0.1.z only; the host's handshake refuses mismatches at run time anyway.
write_basic_package_version_file("${PROJECT_BINARY_DIR}/pntfuseConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}" COMPATIBILITY SameMinorVersion)
install(FILES
  "${PROJECT_BINARY_DIR}/pntfuseConfig.cmake"
  "${PROJECT_BINARY_DIR}/pntfuseConfigVersion.cmake"
  "${PROJECT_SOURCE_DIR}/cmake/PntfusePlugin.cmake"
  DESTINATION "${PNTFUSE_CMAKE_INSTALL_DIR}")
