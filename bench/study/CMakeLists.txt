# Study benchmark: cases per second and the study's overhead over the sum of its cases' own run
# times (issue 11: at most 5%); by default the 64 Ottawa cases of ottawa_grid64.yaml.
add_executable(bench_study main.cpp)
target_link_libraries(bench_study PRIVATE pntfuse_runtime_study pntfuse_runtime_cli yaml-cpp pntfuse_warnings)
target_compile_definitions(bench_study PRIVATE PNTFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
