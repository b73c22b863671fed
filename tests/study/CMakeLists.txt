# Trade studies: the derived quantities on a hand-made covariance (unit), and the real pntfuse
# binary running studies on the figure-eight (and, for SIGINT, the Ottawa) scenario against single runs of the same cases (e2e).
add_executable(study_unit_tests derived_quantities_test.cpp)
target_link_libraries(study_unit_tests PRIVATE pntfuse_runtime_modes GTest::gtest_main pntfuse_warnings)
gtest_discover_tests(study_unit_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS unit)

pntfuse_add_binary_test(study_e2e_tests study_test.cpp ../e2e_covariance/support.cpp)
target_link_libraries(study_e2e_tests PRIVATE pntfuse_report_test_fixtures)
