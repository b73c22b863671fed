# Engine + EKF/UKF overhead per epoch on a 16-state toy problem (the toy models come from the
# tests, so this benchmark needs -DPNTFUSE_BUILD_TESTS=ON as well).
if(TARGET pntfuse_test_toy_models)
  add_executable(bench_engine main.cpp)
  target_link_libraries(bench_engine PRIVATE pntfuse_runtime_engine pntfuse_ekf_model pntfuse_ukf_model
    pntfuse_test_toy_models pntfuse_warnings)
endif()
