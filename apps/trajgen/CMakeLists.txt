add_executable(trajgen main.cpp)
target_link_libraries(trajgen PRIVATE pntfuse_runtime_truth pntfuse_sdk_internal pntfuse_warnings)
set_target_properties(trajgen PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS trajgen RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")

# The 3 h Ottawa survey truth (≈1.3 MB) is generated, not committed: <build>/data/generated/ottawa_truth.csv.
set(PNTFUSE_OTTAWA_PROFILE "${PROJECT_SOURCE_DIR}/data/profiles/ottawa_survey.yaml")
set(PNTFUSE_OTTAWA_TRUTH "${PNTFUSE_GENERATED_DATA_DIR}/ottawa_truth.csv")
add_custom_command(
  OUTPUT "${PNTFUSE_OTTAWA_TRUTH}"
  COMMAND "${CMAKE_COMMAND}" -E make_directory "${PNTFUSE_GENERATED_DATA_DIR}"
  COMMAND trajgen "${PNTFUSE_OTTAWA_PROFILE}" -o "${PNTFUSE_OTTAWA_TRUTH}"
  DEPENDS trajgen "${PNTFUSE_OTTAWA_PROFILE}"
  COMMENT "Generating <build>/data/generated/ottawa_truth.csv"
  VERBATIM)
add_custom_target(truth_data ALL DEPENDS "${PNTFUSE_OTTAWA_TRUTH}")
