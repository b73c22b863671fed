# Install tree and CMake package, included at the end of the top-level CMakeLists.txt:
#   <prefix>/bin/pntfuse                      host (installed by apps/pntfuse, RPATH $ORIGIN/../lib)
#   <prefix>/lib/libpntfuse_sdk.so*           plugin SDK
#   <prefix>/lib/pntfuse/plugins/<name>.so    built-in plugins (pntfuse_add_plugin; RPATH $ORIGIN/../..)
#   <prefix>/include/pntfuse/                 SDK headers (+ testing/conformance.hpp)
#   <prefix>/lib/cmake/pntfuse/               pntfuseConfig.cmake, version, targets, PntfusePlugin.cmake
#   <prefix>/lib/pkgconfig/pntfuse.pc         the SDK for pkg-config
#   <prefix>/bin/mapgen, trajgen              data generators (apps/)
#   <prefix>/share/pntfuse/configs/, data/    the shipped scenarios and the data they name
#   <prefix>/share/doc/pntfuse/               README.md, LICENSE, docs/
#   <prefix>/share/man/man1/pntfuse.1         when help2man is installed (apps/pntfuse)
#   <prefix>/share/bash-completion/completions/pntfuse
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

file(RELATIVE_PATH PNTFUSE_PC_TO_PREFIX "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
string(REGEX REPLACE "/$" "" PNTFUSE_PC_TO_PREFIX "${PNTFUSE_PC_TO_PREFIX}")
configure_file("${PROJECT_SOURCE_DIR}/cmake/pntfuse.pc.in" "${PROJECT_BINARY_DIR}/pntfuse.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/pntfuse.pc" DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig")

# The scenarios keep their relative paths (configs/x.yaml names ../data/...).
set(PNTFUSE_SHARE_DIR "${CMAKE_INSTALL_DATADIR}/pntfuse")
install(DIRECTORY "${PROJECT_SOURCE_DIR}/configs/" DESTINATION "${PNTFUSE_SHARE_DIR}/configs")
install(DIRECTORY "${PROJECT_SOURCE_DIR}/data/" DESTINATION "${PNTFUSE_SHARE_DIR}/data"
  PATTERN generated EXCLUDE)
install(DIRECTORY "${PNTFUSE_GENERATED_DATA_DIR}/" DESTINATION "${PNTFUSE_SHARE_DIR}/data/generated")
install(DIRECTORY "${PROJECT_SOURCE_DIR}/docs/" DESTINATION "${CMAKE_INSTALL_DOCDIR}/docs")
install(FILES "${PROJECT_SOURCE_DIR}/README.md" "${PROJECT_SOURCE_DIR}/LICENSE" DESTINATION "${CMAKE_INSTALL_DOCDIR}")
