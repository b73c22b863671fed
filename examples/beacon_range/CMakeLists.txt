# Out-of-tree pntfuse plugin: build against an installed pntfuse with
#   cmake -S examples/beacon_range -B build-example -DCMAKE_PREFIX_PATH=<pntfuse prefix>
cmake_minimum_required(VERSION 3.20)
project(beacon_range VERSION 1.0.0 LANGUAGES CXX)

find_package(pntfuse 0.1 REQUIRED)

# beacon_range.so: flags, visibility and install destination come from the SDK, the name from
# PNTFUSE_REGISTER_MEASUREMENT_PROCESSOR in register.cpp.
pntfuse_add_plugin(SOURCES beacon_range.cpp register.cpp)

# The conformance kit (pntfuse::conformance exists when pntfuse was built with GoogleTest).
if(TARGET pntfuse::conformance)
  enable_testing()
  add_executable(beacon_range_test beacon_range_test.cpp beacon_range.cpp)
  target_link_libraries(beacon_range_test PRIVATE pntfuse::conformance GTest::gtest_main)
  target_compile_options(beacon_range_test PRIVATE -Wall -Wextra -Wpedantic)
  add_test(NAME beacon_range_conformance COMMAND beacon_range_test)
endif()
