add_library(pntfuse_runtime_engine STATIC src/engine.cpp src/state_layout.cpp)
target_include_directories(pntfuse_runtime_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(pntfuse_runtime_engine PUBLIC pntfuse::sdk PRIVATE pntfuse_runtime_output pntfuse_warnings)
