# Map library (reader, writer, interpolation), shared with apps/mapgen.
add_library(pntfuse_anomaly_map STATIC anomaly_map.cpp)
target_include_directories(pntfuse_anomaly_map PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pntfuse_anomaly_map PUBLIC pntfuse::sdk PRIVATE pntfuse_warnings)

add_library(pntfuse_magnetic_anomaly_model STATIC magnetic_anomaly.cpp)
target_include_directories(pntfuse_magnetic_anomaly_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pntfuse_magnetic_anomaly_model PUBLIC pntfuse::sdk pntfuse_anomaly_map
                      PRIVATE pntfuse_warnings)
pntfuse_add_plugin(SOURCES register.cpp LINK pntfuse_magnetic_anomaly_model)
