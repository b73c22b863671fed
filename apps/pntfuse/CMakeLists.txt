# The pntfuse command-line host. Subcommands are cmd_*.cpp files that register themselves
# (PNTFUSE_COMMAND in command.hpp), so a new one is just a new file here.
file(GLOB PNTFUSE_CLI_COMMANDS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp")
add_executable(pntfuse main.cpp command.cpp sigint.cpp ${PNTFUSE_CLI_COMMANDS})
target_link_libraries(pntfuse PRIVATE
  pntfuse_runtime_scenario pntfuse_runtime_loader pntfuse_runtime_cli pntfuse_warnings
  pntfuse_runtime_modes pntfuse_runtime_truth pntfuse_runtime_study
  $<TARGET_NAME_IF_EXISTS:pntfuse_runtime_report>)
set_target_properties(pntfuse PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS pntfuse RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
