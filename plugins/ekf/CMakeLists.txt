add_library(pntfuse_ekf_model STATIC ekf.cpp)
target_include_directories(pntfuse_ekf_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pntfuse_ekf_model PUBLIC pntfuse::sdk PRIVATE pntfuse_warnings)
pntfuse_add_plugin(SOURCES register.cpp LINK pntfuse_ekf_model)
