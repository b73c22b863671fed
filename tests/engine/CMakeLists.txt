# Toy blocks and processors shared with tests/fusion.
add_library(pntfuse_test_toy_models STATIC toy_models.cpp)
target_include_directories(pntfuse_test_toy_models PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pntfuse_test_toy_models PUBLIC pntfuse::sdk PRIVATE pntfuse_warnings)

add_executable(engine_tests engine_test.cpp)
target_link_libraries(engine_tests PRIVATE pntfuse_runtime_engine pntfuse_ekf_model pntfuse_ukf_model
  pntfuse_test_toy_models GTest::gtest_main pntfuse_warnings)
gtest_discover_tests(engine_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS unit)
