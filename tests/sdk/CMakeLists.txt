add_executable(sdk_tests config_test.cpp earth_rotation_test.cpp sensor_helpers_test.cpp)
target_link_libraries(sdk_tests PRIVATE pntfuse::sdk GTest::gtest_main pntfuse_warnings)
gtest_discover_tests(sdk_tests DISCOVERY_MODE PRE_TEST)
