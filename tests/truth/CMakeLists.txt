set(PNTFUSE_TRUTH_TEST_DEFINITIONS
  PNTFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PNTFUSE_GENERATED_DATA_DIR="${PNTFUSE_GENERATED_DATA_DIR}"
  # Public-domain MagNav.jl flight, committed (tests/data/magnavjl-test/README.md); the
  # LGPL NaveGo drive is not, it is used from beside the checkout when present.
  PNTFUSE_MAGNAVJL_DATA="${PROJECT_SOURCE_DIR}/tests/data/magnavjl-test"
  PNTFUSE_NAVEGO_DATA="${PROJECT_SOURCE_DIR}/../shared/reference-data/navego-turin")

add_executable(truth_tests
  trajectory_test.cpp
  truth_csv_test.cpp
  trajgen_test.cpp)
target_link_libraries(truth_tests PRIVATE pntfuse_runtime_truth pntfuse_sdk_internal GTest::gtest_main
  pntfuse_warnings)
target_compile_definitions(truth_tests PRIVATE ${PNTFUSE_TRUTH_TEST_DEFINITIONS}
  PNTFUSE_TRAJGEN="$<TARGET_FILE:trajgen>")
add_dependencies(truth_tests trajgen)
gtest_discover_tests(truth_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS unit)

# Long integrations (seconds in Release, minutes under sanitizers).
add_executable(truth_e2e_tests truth_e2e_test.cpp)
target_link_libraries(truth_e2e_tests PRIVATE pntfuse_runtime_truth GTest::gtest_main pntfuse_warnings)
target_compile_definitions(truth_e2e_tests PRIVATE ${PNTFUSE_TRUTH_TEST_DEFINITIONS})
gtest_discover_tests(truth_e2e_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS e2e)
