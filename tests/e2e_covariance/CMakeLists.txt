# End-to-end tests of the covariance mode: the real pntfuse binary on the shipped configs,
# checked against independently derived bounds (Schuler closed forms, Kalman-filter bounds,
# schedule arithmetic). Label e2e.
add_executable(e2e_covariance_tests
  support.cpp schuler_model.cpp
  imu_only_test.cpp doppler_lidar_test.cpp ottawa_test.cpp error_budget_test.cpp inputs_test.cpp)
target_link_libraries(e2e_covariance_tests PRIVATE pntfuse::sdk GTest::gtest_main pntfuse_warnings)
target_compile_definitions(e2e_covariance_tests PRIVATE
  PNTFUSE_BINARY="$<TARGET_FILE:pntfuse>"
  PNTFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PNTFUSE_CONFIG_DIR="${PNTFUSE_CONFIG_DIR}"
  PNTFUSE_GENERATED_DATA_DIR="${PNTFUSE_GENERATED_DATA_DIR}")
add_dependencies(e2e_covariance_tests pntfuse)
# The shipped configs need these plugins and the generated Ottawa truth and map.
foreach(dep pntfuse_plugin_pinson15_ned pntfuse_plugin_fogm pntfuse_plugin_ekf pntfuse_plugin_position
            pntfuse_plugin_altitude pntfuse_plugin_body_velocity pntfuse_plugin_magnetic_anomaly
            truth_data ottawa_anomaly_map)
  if(TARGET ${dep})
    add_dependencies(e2e_covariance_tests ${dep})
  endif()
endforeach()
gtest_discover_tests(e2e_covariance_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS e2e)
