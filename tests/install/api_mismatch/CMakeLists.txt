# A plugin that claims another plugin API version than the installed SDK's, built against the
# installed pntfuse like any third-party plugin: the host must refuse it by name.
cmake_minimum_required(VERSION 3.20)
project(api_mismatch LANGUAGES CXX)
find_package(pntfuse REQUIRED)
set(PNTFUSE_TEST_API_VERSION_OVERRIDE "" CACHE STRING "plugin API version the handshake claims")
pntfuse_add_plugin(SOURCES future_fogm.cpp NO_INSTALL)
target_compile_definitions(pntfuse_plugin_future_fogm PRIVATE
  PNTFUSE_TEST_API_VERSION_OVERRIDE=${PNTFUSE_TEST_API_VERSION_OVERRIDE})
