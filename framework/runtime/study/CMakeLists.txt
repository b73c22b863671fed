# Trade studies: one study file -> every case of a base scenario, metrics, requirement search,
# sensitivity (docs/studies.md).
add_library(pntfuse_runtime_study STATIC
  src/study_file.cpp
  src/study_metrics.cpp
  src/study_run.cpp)
target_include_directories(pntfuse_runtime_study
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(pntfuse_runtime_study
  PUBLIC pntfuse::sdk pntfuse_runtime_modes pntfuse_runtime_scenario pntfuse_runtime_loader
         pntfuse_runtime_output pntfuse_runtime_cli Threads::Threads
  PRIVATE pntfuse_sdk_internal pntfuse_warnings)
