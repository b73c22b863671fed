# Truth trajectory ingestion (CSV → smooth reference) and the motion-profile generator behind
# apps/trajgen.
add_library(pntfuse_runtime_truth STATIC
  src/motion_profile.cpp
  src/trajectory.cpp
  src/truth_csv.cpp)
target_include_directories(pntfuse_runtime_truth PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(pntfuse_runtime_truth PUBLIC pntfuse::sdk PRIVATE pntfuse_runtime_output pntfuse_warnings)
