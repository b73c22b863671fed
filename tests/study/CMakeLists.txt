# Trade studies: the derived quantities on a hand-made covariance (unit), and the real pntfuse
# binary running studies on the figure-eight (and, for SIGINT, the Ottawa) scenario against single runs of the same cases (e2e).
add_executable(study_unit_tests derived_quantities_test.cpp)
target_link_libraries(study_unit_tests PRIVATE pntfuse_runtime_modes GTest::gtest_main pntfuse_warnings)
gtest_discover_tests(study_unit_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS unit)

add_executable(study_e2e_tests study_test.cpp ../e2e_covariance/support.cpp)
target_link_libraries(study_e2e_tests PRIVATE pntfuse::sdk pntfuse_report_test_fixtures GTest::gtest_main pntfuse_warnings)
target_compile_definitions(study_e2e_tests PRIVATE
  PNTFUSE_BINARY="$<TARGET_FILE:pntfuse>"
  PNTFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PNTFUSE_CONFIG_DIR="${PNTFUSE_CONFIG_DIR}"
  PNTFUSE_GENERATED_DATA_DIR="${PNTFUSE_GENERATED_DATA_DIR}")
add_dependencies(study_e2e_tests pntfuse)
foreach(dep pntfuse_plugin_pinson15_ned pntfuse_plugin_fogm pntfuse_plugin_ekf pntfuse_plugin_position
            pntfuse_plugin_altitude pntfuse_plugin_body_velocity pntfuse_plugin_magnetic_anomaly
            truth_data ottawa_anomaly_map)
  if(TARGET ${dep})
    add_dependencies(study_e2e_tests ${dep})
  endif()
endforeach()
gtest_discover_tests(study_e2e_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS e2e)
