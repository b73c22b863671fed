# Covariance-mode benchmark: the Ottawa MagNav + Doppler LiDAR run with and without the error
# budget, its scaling with duration and state count, each as a ratio to a floor probe (fixed-size
# 16-state dense algebra of the same run) timed in the same process.
add_executable(bench_covariance main.cpp)
target_link_libraries(bench_covariance PRIVATE pntfuse_runtime_modes pntfuse_runtime_scenario
  pntfuse_runtime_loader yaml-cpp pntfuse_warnings)
target_compile_definitions(bench_covariance PRIVATE PNTFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PNTFUSE_CONFIG_DIR="${PNTFUSE_CONFIG_DIR}")
