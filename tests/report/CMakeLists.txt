# fixtures.cpp decodes PNGs with zlib's inflate, independent of the renderer's encoder.
find_package(ZLIB REQUIRED)
add_library(pntfuse_report_test_fixtures STATIC fixtures.cpp)
target_link_libraries(pntfuse_report_test_fixtures PUBLIC ZLIB::ZLIB PRIVATE pntfuse_warnings)

# Unit tests see the library's internals (figure model, CSV reader) through its src/ headers.
add_executable(report_tests report_test.cpp)
target_include_directories(report_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../framework/runtime/report/src)
target_link_libraries(report_tests PRIVATE pntfuse_runtime_report pntfuse_report_test_fixtures
  yaml-cpp GTest::gtest_main pntfuse_warnings)
gtest_discover_tests(report_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS unit)

# The renderer: primitives and layout read back through the fixtures' independent PNG decoder.
add_executable(render_tests render_test.cpp)
target_include_directories(render_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../framework/runtime/report/src)
target_link_libraries(render_tests PRIVATE pntfuse_runtime_report pntfuse_report_test_fixtures yaml-cpp GTest::gtest_main pntfuse_warnings)
gtest_discover_tests(render_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS unit)

# End-to-end: a 3-hour output, the pntfuse plot/compare commands, headless Chromium if present.
add_executable(report_e2e_tests report_e2e_test.cpp)
target_link_libraries(report_e2e_tests PRIVATE pntfuse_runtime_report pntfuse_report_test_fixtures
  GTest::gtest_main pntfuse_warnings)
if(TARGET pntfuse)
  target_compile_definitions(report_e2e_tests PRIVATE PNTFUSE_BINARY="$<TARGET_FILE:pntfuse>"
    PNTFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(report_e2e_tests pntfuse)
  foreach(dep pntfuse_plugin_pinson15_ned pntfuse_plugin_ekf)
    if(TARGET ${dep})
      add_dependencies(report_e2e_tests ${dep})
    endif()
  endforeach()
endif()
gtest_discover_tests(report_e2e_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS e2e)
