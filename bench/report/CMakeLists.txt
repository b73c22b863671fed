# Plots and report benchmark: the shipped Ottawa MagNav + Doppler LiDAR covariance run (error
# budget on, plots off) in-process, then plot_run on its output; median times and their ratio.
add_executable(bench_report main.cpp)
target_link_libraries(bench_report PRIVATE pntfuse_runtime_modes pntfuse_runtime_scenario
  pntfuse_runtime_loader pntfuse_runtime_report pntfuse_warnings)
target_compile_definitions(bench_report PRIVATE PNTFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PNTFUSE_CONFIG_DIR="${PNTFUSE_CONFIG_DIR}")
