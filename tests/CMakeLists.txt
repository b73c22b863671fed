include(GoogleTest)

# An e2e test executable that runs the real pntfuse binary on the build tree's shipped configs
# (which need these plugins and the generated Ottawa truth and map).
function(pntfuse_add_binary_test target)
  add_executable(${target} ${ARGN})
  target_link_libraries(${target} PRIVATE pntfuse::sdk GTest::gtest_main pntfuse_warnings)
  target_compile_definitions(${target} PRIVATE
    PNTFUSE_BINARY="$<TARGET_FILE:pntfuse>"
    PNTFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PNTFUSE_CONFIG_DIR="${PNTFUSE_CONFIG_DIR}"
    PNTFUSE_GENERATED_DATA_DIR="${PNTFUSE_GENERATED_DATA_DIR}")
  add_dependencies(${target} pntfuse)
  foreach(dep pntfuse_plugin_pinson15_ned pntfuse_plugin_fogm pntfuse_plugin_ekf pntfuse_plugin_position
              pntfuse_plugin_altitude pntfuse_plugin_body_velocity pntfuse_plugin_magnetic_anomaly
              truth_data ottawa_anomaly_map)
    if(TARGET ${dep})
      add_dependencies(${target} ${dep})
    endif()
  endforeach()
  gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST PROPERTIES LABELS e2e)
endfunction()
# Each test area is a folder with its own CMakeLists.txt.
file(GLOB PNTFUSE_TEST_DIRS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt")
foreach(list_file IN LISTS PNTFUSE_TEST_DIRS)
  get_filename_component(dir "${list_file}" DIRECTORY)
  add_subdirectory("${dir}")
endforeach()

# pntfuse_tests: every test executable and plugin module (built-in and test-only) plus the host;
# their other dependencies follow. The sanitizer build in cmake/run-tests.sh builds only this.
function(pntfuse_collect_targets dir out)
  get_property(targets DIRECTORY "${dir}" PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
  foreach(sub IN LISTS subdirs)
    pntfuse_collect_targets("${sub}" sub_targets)
    list(APPEND targets ${sub_targets})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()
pntfuse_collect_targets("${CMAKE_CURRENT_SOURCE_DIR}" pntfuse_test_targets)
pntfuse_collect_targets("${PROJECT_SOURCE_DIR}" pntfuse_all_targets)
set(pntfuse_test_deps pntfuse)
foreach(t IN LISTS pntfuse_all_targets)
  get_target_property(type ${t} TYPE)
  list(FIND pntfuse_test_targets ${t} in_tests)
  if(type STREQUAL "MODULE_LIBRARY" OR (type STREQUAL "EXECUTABLE" AND in_tests GREATER -1))
    list(APPEND pntfuse_test_deps ${t})
  endif()
endforeach()
add_custom_target(pntfuse_tests DEPENDS ${pntfuse_test_deps})
