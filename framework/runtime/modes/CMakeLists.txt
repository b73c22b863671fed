# Run modes: covariance analysis (with error budget) and Monte Carlo, and their outputs.
add_library(pntfuse_runtime_modes STATIC
  src/covariance_mode.cpp
  src/covariance_outputs.cpp
  src/derived_quantities.cpp
  src/augmented_covariance.cpp
  src/budget_pipeline.cpp
  src/error_budget.cpp
  src/monte_carlo_ensemble.cpp
  src/measurement_faults.cpp
  src/monte_carlo_outputs.cpp
  src/monte_carlo_reduce.cpp
  src/monte_carlo_run.cpp
  src/monte_carlo_statistics.cpp
  src/numerical_health.cpp
  src/run_outputs.cpp
  src/rts_smoother.cpp
  src/run_plan.cpp
  src/run_scenario.cpp
  src/schedule.cpp
  "${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp")
# The git commit of the build (summary.json "provenance"), refreshed at every build.
add_custom_target(pntfuse_build_info
  COMMAND "${CMAKE_COMMAND}" -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp
          -P "${PROJECT_SOURCE_DIR}/cmake/PntfuseBuildInfo.cmake"
  BYPRODUCTS "${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp"
  COMMENT "git describe for the provenance" VERBATIM)
add_dependencies(pntfuse_runtime_modes pntfuse_build_info)
target_include_directories(pntfuse_runtime_modes
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(pntfuse_runtime_modes
  PUBLIC pntfuse::sdk pntfuse_runtime_engine pntfuse_runtime_truth pntfuse_runtime_output
         pntfuse_runtime_scenario pntfuse_runtime_report pntfuse_runtime_ins pntfuse_runtime_cli
         Threads::Threads
  PRIVATE pntfuse_sdk_internal pntfuse_warnings)
