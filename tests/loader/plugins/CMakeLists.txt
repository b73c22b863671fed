# Test-only plugins, good and deliberately broken, built into their own directory (never installed).
set(PNTFUSE_TEST_PLUGIN_DIR "${PROJECT_BINARY_DIR}/tests/loader/plugins" PARENT_SCOPE)
set(dir "${PROJECT_BINARY_DIR}/tests/loader/plugins")
add_library(pntfuse_test_plugin_models STATIC test_models.cpp)
target_link_libraries(pntfuse_test_plugin_models PUBLIC pntfuse::sdk PRIVATE pntfuse_warnings)
target_include_directories(pntfuse_test_plugin_models PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# One plugin per <name>.cpp, registered there as <name>.
set(PNTFUSE_TEST_PLUGINS test_block test_sensor test_filter bad_kind bad_no_factory bad_no_destroy
  bad_api_version bad_layout bad_configure_throws bad_ctor_throws bad_missing_symbol)
set(targets "")
foreach(name IN LISTS PNTFUSE_TEST_PLUGINS)
  pntfuse_add_plugin(SOURCES ${name}.cpp LINK pntfuse_test_plugin_models OUTPUT_DIRECTORY "${dir}" NO_INSTALL)
  list(APPEND targets pntfuse_plugin_${name})
endforeach()
# Undefined symbols must survive linking so that they fail at dlopen(RTLD_NOW).
target_link_options(pntfuse_plugin_bad_missing_symbol PRIVATE -Wl,-z,undefs -Wl,--allow-shlib-undefined)
set(PNTFUSE_TEST_PLUGIN_TARGETS ${targets} PARENT_SCOPE)
