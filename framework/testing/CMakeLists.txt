# pntfuse::conformance: GoogleTest checks for plugin authors (see conformance.hpp). It loads the
# reference inertial block (pinson15_ned) through the host's plugin loader.
add_library(pntfuse_conformance STATIC src/conformance.cpp)
add_library(pntfuse::conformance ALIAS pntfuse_conformance)
target_include_directories(pntfuse_conformance PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(pntfuse_conformance PUBLIC pntfuse_sdk GTest::gtest Threads::Threads
  PRIVATE pntfuse_runtime_loader $<BUILD_INTERFACE:pntfuse_warnings>)
set_target_properties(pntfuse_conformance PROPERTIES EXPORT_NAME conformance)
