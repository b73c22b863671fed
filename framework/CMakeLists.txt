# Plugin SDK: the only headers and library a plugin author includes and links.
add_library(pntfuse_sdk SHARED
  sdk/config.cpp
  sdk/discretize.cpp
  sdk/earth.cpp
  sdk/fusion_strategy.cpp
  sdk/plugin.cpp
  sdk/rotation.cpp
  sdk/sensor_helpers.cpp
  sdk/strapdown.cpp)
add_library(pntfuse::sdk ALIAS pntfuse_sdk)
target_include_directories(pntfuse_sdk PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(pntfuse_sdk PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/sdk/internal)
target_link_libraries(pntfuse_sdk PUBLIC Eigen3::Eigen PRIVATE yaml-cpp pntfuse_warnings)
target_link_options(pntfuse_sdk PRIVATE -Wl,--no-undefined)
target_compile_features(pntfuse_sdk PUBLIC cxx_std_17)
# The soname follows the package's SameMinorVersion compatibility (cmake/PntfuseInstall.cmake):
# libpntfuse_sdk.so.0.1 for every 0.1.z, so a plugin linked against 0.1 never loads a 0.2 SDK.
set_target_properties(pntfuse_sdk PROPERTIES OUTPUT_NAME pntfuse_sdk EXPORT_NAME sdk
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})

# The host's side of the SDK (sdk/internal/pntfuse/internal/*.hpp): implemented in pntfuse_sdk,
# never installed, so plugins cannot see it.
add_library(pntfuse_sdk_internal INTERFACE)
target_include_directories(pntfuse_sdk_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/sdk/internal)
target_link_libraries(pntfuse_sdk_internal INTERFACE pntfuse_sdk yaml-cpp)

# Host runtime (internal to pntfuse): one static library per area under runtime/<area>/,
# each with its own CMakeLists.txt, linked into the pntfuse binary.
file(GLOB PNTFUSE_RUNTIME_DIRS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/runtime/*/CMakeLists.txt")
foreach(list_file IN LISTS PNTFUSE_RUNTIME_DIRS)
  get_filename_component(dir "${list_file}" DIRECTORY)
  add_subdirectory("${dir}")
endforeach()

# Conformance kit for plugin authors (GoogleTest), installed with the SDK as pntfuse::conformance.
if(PNTFUSE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  add_subdirectory(testing)
endif()
