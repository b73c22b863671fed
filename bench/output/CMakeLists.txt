# Output-writing benchmark: format_general per number and CsvWriter throughput on an
# error-budget-like table (10,801 rows x 17 columns, 9 significant digits).
add_executable(bench_output main.cpp)
target_link_libraries(bench_output PRIVATE pntfuse_runtime_output pntfuse_warnings)
