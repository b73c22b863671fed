# Output plumbing for the run modes: atomic output files and directories, CSV and JSON writers,
# decimal formatting, SHA-256 for the provenance.
add_library(pntfuse_runtime_output STATIC src/output.cpp src/decimal.cpp src/sha256.cpp)
target_include_directories(pntfuse_runtime_output PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(pntfuse_runtime_output PUBLIC Eigen3::Eigen PRIVATE pntfuse_warnings)
