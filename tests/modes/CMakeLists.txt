add_executable(modes_tests schedule_test.cpp error_budget_test.cpp augmented_covariance_test.cpp rts_smoother_test.cpp
  budget_pipeline_test.cpp)
# budget_pipeline_test sees the library's internal pipeline through its src/ header.
target_include_directories(modes_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../framework/runtime/modes/src)
target_link_libraries(modes_tests PRIVATE pntfuse_runtime_modes pntfuse_ekf_model pntfuse_test_toy_models
  GTest::gtest_main pntfuse_warnings)
gtest_discover_tests(modes_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS unit)

# Long-run numerical health on the generated Ottawa flight (label e2e).
add_executable(modes_e2e_tests numerical_health_test.cpp)
target_link_libraries(modes_e2e_tests PRIVATE pntfuse_runtime_modes pntfuse_runtime_loader GTest::gtest_main
  pntfuse_warnings)
target_compile_definitions(modes_e2e_tests PRIVATE PNTFUSE_CONFIG_DIR="${PNTFUSE_CONFIG_DIR}")
add_dependencies(modes_e2e_tests truth_data ottawa_anomaly_map pntfuse_plugin_pinson15_ned pntfuse_plugin_fogm
  pntfuse_plugin_ekf pntfuse_plugin_position pntfuse_plugin_altitude pntfuse_plugin_magnetic_anomaly)
gtest_discover_tests(modes_e2e_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS e2e)
