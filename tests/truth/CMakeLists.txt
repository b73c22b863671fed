# The NaveGo Turin car drive (LGPL-3.0) is not in the repository: a test reads it from this
# directory when one is given (its truth.csv), and skips, saying so, otherwise.
set(PNTFUSE_NAVEGO_DATA_DIR "" CACHE PATH "Directory with NaveGo's Turin truth.csv (optional, LGPL-3.0)")
set(PNTFUSE_TRUTH_TEST_DEFINITIONS
  PNTFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PNTFUSE_GENERATED_DATA_DIR="${PNTFUSE_GENERATED_DATA_DIR}"
  # Public-domain MagNav.jl flight, committed (tests/data/magnavjl-test/README.md).
  PNTFUSE_MAGNAVJL_DATA="${PROJECT_SOURCE_DIR}/tests/data/magnavjl-test"
  PNTFUSE_NAVEGO_DATA="${PNTFUSE_NAVEGO_DATA_DIR}")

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
