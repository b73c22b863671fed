# Unit: output plumbing and progress. End-to-end: the real pntfuse binary.
add_executable(cli_unit_tests output_test.cpp decimal_test.cpp)
target_link_libraries(cli_unit_tests PRIVATE pntfuse_runtime_output pntfuse_runtime_cli GTest::gtest_main
  Threads::Threads pntfuse_warnings)
gtest_discover_tests(cli_unit_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS unit)

add_executable(cli_tests cli_test.cpp)
target_link_libraries(cli_tests PRIVATE GTest::gtest_main pntfuse_warnings)
target_compile_definitions(cli_tests PRIVATE
  PNTFUSE_BINARY="$<TARGET_FILE:pntfuse>"
  PNTFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PNTFUSE_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/tests/loader/plugins"
  PNTFUSE_BUILTIN_PLUGIN_DIR="${PNTFUSE_PLUGIN_OUTPUT_DIR}")
add_dependencies(cli_tests pntfuse pntfuse_plugin_test_block pntfuse_plugin_test_sensor pntfuse_plugin_test_filter)
gtest_discover_tests(cli_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS e2e)
