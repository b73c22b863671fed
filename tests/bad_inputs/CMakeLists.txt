# The bad-input corpus (README.md here): one ctest per case folder, label e2e, each running the
# real pntfuse through run_case.sh (exit 2, one located error line, bounded memory, nothing
# written under a final name).
file(GLOB PNTFUSE_BAD_INPUT_CASES LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(dir IN LISTS PNTFUSE_BAD_INPUT_CASES)
  if(IS_DIRECTORY "${dir}" AND EXISTS "${dir}/expect")
    get_filename_component(name "${dir}" NAME)
    add_test(NAME bad_input.${name}
             COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/run_case.sh" "$<TARGET_FILE:pntfuse>" "${dir}")
    set_tests_properties(bad_input.${name} PROPERTIES LABELS e2e TIMEOUT 180)
  endif()
endforeach()
