# Installed-SDK end-to-end test (label e2e): install to a temporary prefix, build the
# out-of-tree example against it, run its conformance test and its scenario through the
# installed host, and check that a plugin claiming another API version is refused.
set(script "${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh")
set(work "${CMAKE_CURRENT_BINARY_DIR}/work")
file(MAKE_DIRECTORY "${work}")
foreach(step install example covariance monte_carlo api_mismatch registration)
  add_test(NAME install.${step}
           COMMAND bash "${script}" ${step} "${PROJECT_BINARY_DIR}" "${PROJECT_SOURCE_DIR}" "${work}")
  set_tests_properties(install.${step} PROPERTIES LABELS e2e SKIP_RETURN_CODE 77 TIMEOUT 300
                       RESOURCE_LOCK pntfuse_install_work)
endforeach()
set_tests_properties(install.install PROPERTIES FIXTURES_SETUP pntfuse_prefix)
set_tests_properties(install.example PROPERTIES FIXTURES_REQUIRED pntfuse_prefix
                     FIXTURES_SETUP beacon_example)
set_tests_properties(install.covariance install.monte_carlo PROPERTIES
                     FIXTURES_REQUIRED "pntfuse_prefix;beacon_example")
set_tests_properties(install.api_mismatch install.registration PROPERTIES FIXTURES_REQUIRED pntfuse_prefix)
