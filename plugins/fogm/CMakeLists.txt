add_library(pntfuse_fogm_model STATIC fogm.cpp)
target_include_directories(pntfuse_fogm_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pntfuse_fogm_model PUBLIC pntfuse::sdk PRIVATE pntfuse_warnings)

pntfuse_add_plugin(SOURCES register.cpp LINK pntfuse_fogm_model)
