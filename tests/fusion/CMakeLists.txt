set(fusion_test_libs pntfuse_runtime_engine pntfuse_ekf_model pntfuse_ukf_model pntfuse_test_toy_models
  GTest::gtest_main pntfuse_warnings)

add_executable(fusion_tests linear_test.cpp ukf_vs_ekf_test.cpp breakdown_test.cpp gating_test.cpp
  kalman_algebra_test.cpp)
target_link_libraries(fusion_tests PRIVATE ${fusion_test_libs})
gtest_discover_tests(fusion_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS unit)

# 3 x 200 Monte Carlo runs: ~0.5 s in Release but tens of seconds under ASan + Debug Eigen, and
# the code paths are the ones fusion_tests already covers there; labelled e2e so the sanitizer
# pass (-L unit) skips it while the normal test run keeps it.
add_executable(fusion_consistency_tests nees_test.cpp)
target_link_libraries(fusion_consistency_tests PRIVATE ${fusion_test_libs})
gtest_discover_tests(fusion_consistency_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS e2e)
