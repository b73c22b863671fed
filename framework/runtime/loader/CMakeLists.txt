# Plugin loader (Boost.DLL): search path, handshake checks, instances that keep their .so loaded.
# Also linked into the conformance kit (installed with it) to load the reference inertial block.
add_library(pntfuse_runtime_loader STATIC src/plugin_loader.cpp)
target_include_directories(pntfuse_runtime_loader PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_definitions(pntfuse_runtime_loader PRIVATE BOOST_DLL_USE_STD_FS
  PNTFUSE_PLUGIN_LIBDIR_SUBDIR="${PNTFUSE_PLUGIN_LIBDIR_SUBDIR}")
target_link_libraries(pntfuse_runtime_loader PUBLIC pntfuse::sdk
  PRIVATE ${CMAKE_DL_LIBS} $<BUILD_INTERFACE:pntfuse_warnings>)
set_target_properties(pntfuse_runtime_loader PROPERTIES EXPORT_NAME plugin_loader)
