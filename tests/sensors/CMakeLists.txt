add_executable(sensors_tests processors_test.cpp anomaly_map_test.cpp)
target_link_libraries(sensors_tests PRIVATE
  pntfuse_position_model pntfuse_altitude_model pntfuse_ned_velocity_model pntfuse_body_velocity_model
  pntfuse_magnetic_anomaly_model pntfuse_anomaly_map GTest::gtest_main pntfuse_warnings)
target_compile_definitions(sensors_tests PRIVATE
  PNTFUSE_MAGNAVJL_DATA="${PROJECT_SOURCE_DIR}/tests/data/magnavjl-test")
gtest_discover_tests(sensors_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS unit)

# Replaces malloc for the whole process: not under the sanitizers, which replace it themselves.
if(NOT PNTFUSE_SANITIZE)
  add_executable(hot_path_allocation_tests hot_path_allocation_test.cpp)
  target_link_libraries(hot_path_allocation_tests PRIVATE pntfuse_runtime_engine pntfuse_ekf_model
    pntfuse_ukf_model pntfuse_pinson15_ned_model pntfuse_fogm_model pntfuse_position_model pntfuse_altitude_model
    pntfuse_body_velocity_model pntfuse_magnetic_anomaly_model pntfuse_anomaly_map pntfuse_gnss_pseudorange_model
    pntfuse_gnss_pseudorange_rate_model pntfuse::conformance GTest::gtest_main pntfuse_warnings)
  target_sources(hot_path_allocation_tests PRIVATE ../conformance/common.cpp)
  target_include_directories(hot_path_allocation_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/conformance)
  add_dependencies(hot_path_allocation_tests pntfuse_plugin_pinson15_ned)
  gtest_discover_tests(hot_path_allocation_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS unit)
endif()
