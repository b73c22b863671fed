# libFuzzer targets for the parsers of untrusted input (docs/fuzzing.md): the scenario loader
# with --set overrides, the truth CSV reader, the ESRI ASCII map reader. Configured only with
# -DPNTFUSE_BUILD_FUZZ=ON and clang (the top-level CMakeLists.txt then instruments everything
# with -fsanitize=fuzzer-no-link,address,undefined). Each target gets a seed corpus gathered
# from configs/, data/ and tests/bad_inputs/ and a short smoke run in ctest (label fuzz,
# PNTFUSE_FUZZ_SECONDS, default 30 s).
# clang links no sanitizer runtime into shared libraries: the SDK's --no-undefined would fail.
get_target_property(sdk_link_options pntfuse_sdk LINK_OPTIONS)
if(sdk_link_options)
  list(REMOVE_ITEM sdk_link_options -Wl,--no-undefined)
  set_property(TARGET pntfuse_sdk PROPERTY LINK_OPTIONS ${sdk_link_options})
endif()

set(PNTFUSE_FUZZ_SECONDS 30 CACHE STRING "Seconds per fuzz target in the ctest smoke run")

# seeds: one flat folder per target, rebuilt at configure time.
function(pntfuse_fuzz_seeds target)
  set(dir "${CMAKE_CURRENT_BINARY_DIR}/seeds/${target}")
  file(REMOVE_RECURSE "${dir}")
  file(MAKE_DIRECTORY "${dir}")
  set(files)
  foreach(pattern IN LISTS ARGN)
    file(GLOB_RECURSE matched "${PROJECT_SOURCE_DIR}/${pattern}")
    list(APPEND files ${matched})
  endforeach()
  set(i 0)
  foreach(f IN LISTS files)
    file(SIZE "${f}" size)
    if(size LESS 200000)
      get_filename_component(ext "${f}" EXT)
      configure_file("${f}" "${dir}/seed_${i}${ext}" COPYONLY)
      math(EXPR i "${i} + 1")
    endif()
  endforeach()
endfunction()

function(pntfuse_add_fuzzer name source)
  add_executable(${name} ${source})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARGN})
  set(corpus "${CMAKE_CURRENT_BINARY_DIR}/corpus/${name}")
  file(MAKE_DIRECTORY "${corpus}")
  # -rss_limit_mb bounds memory; -max_len keeps inputs scenario-sized; the new corpus goes to
  # the build tree, the seeds are read only.
  set(dict)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${name}.dict")
    set(dict "-dict=${CMAKE_CURRENT_SOURCE_DIR}/${name}.dict")
  endif()
  add_test(NAME ${name}_smoke
           COMMAND ${name} -max_total_time=${PNTFUSE_FUZZ_SECONDS} -rss_limit_mb=2048 -max_len=16384
                   -timeout=10 -print_final_stats=1 ${dict} "${corpus}" "${CMAKE_CURRENT_BINARY_DIR}/seeds/${name}")
  set_tests_properties(${name}_smoke PROPERTIES LABELS fuzz TIMEOUT 600)
endfunction()

pntfuse_fuzz_seeds(fuzz_scenario "configs/*.yaml" "tests/bad_inputs/*.yaml")
pntfuse_fuzz_seeds(fuzz_truth_csv "data/*.csv" "tests/bad_inputs/*.csv")
pntfuse_fuzz_seeds(fuzz_anomaly_map "data/*.asc" "tests/bad_inputs/*.asc")

pntfuse_add_fuzzer(fuzz_scenario fuzz_scenario.cpp pntfuse_runtime_scenario)
target_include_directories(fuzz_scenario PRIVATE ${PROJECT_SOURCE_DIR}/framework/runtime/scenario/src)
pntfuse_add_fuzzer(fuzz_truth_csv fuzz_truth_csv.cpp pntfuse_runtime_truth)
pntfuse_add_fuzzer(fuzz_anomaly_map fuzz_anomaly_map.cpp pntfuse_anomaly_map)
add_custom_target(pntfuse_fuzzers DEPENDS fuzz_scenario fuzz_truth_csv fuzz_anomaly_map)
