add_library(pntfuse_ukf_model STATIC ukf.cpp)
target_include_directories(pntfuse_ukf_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pntfuse_ukf_model PUBLIC pntfuse::sdk PRIVATE pntfuse_warnings)
pntfuse_add_plugin(SOURCES register.cpp LINK pntfuse_ukf_model)
