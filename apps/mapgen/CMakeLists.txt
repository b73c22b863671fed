add_executable(mapgen main.cpp)
target_link_libraries(mapgen PRIVATE pntfuse_anomaly_map pntfuse::sdk pntfuse_warnings)
set_target_properties(mapgen PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS mapgen RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")

# The Ottawa survey-area map used by the scenarios (configs/ refer to
# ../data/generated/ottawa_anomaly.asc, which exists beside <build>/configs/). Too big to commit:
# generated deterministically by the build into <build>/data/generated/. Regenerate: cmake --build <build dir> --target ottawa_anomaly_map
set(PNTFUSE_OTTAWA_MAP "${PNTFUSE_GENERATED_DATA_DIR}/ottawa_anomaly.asc")
add_custom_command(
  OUTPUT "${PNTFUSE_OTTAWA_MAP}"
  COMMAND mapgen --output "${PNTFUSE_OTTAWA_MAP}" --south 44.75 --north 45.85 --west -76.45 --east -74.95
          --cell 0.0025 --seed 1
  DEPENDS mapgen
  COMMENT "Generating the Ottawa magnetic anomaly map (<build>/data/generated/ottawa_anomaly.asc)"
  VERBATIM)
add_custom_target(ottawa_anomaly_map ALL DEPENDS "${PNTFUSE_OTTAWA_MAP}")
