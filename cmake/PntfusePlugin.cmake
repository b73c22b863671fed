# pntfuse_add_plugin(SOURCES <src...> [LINK <targets...>] [OUTPUT_DIRECTORY <dir>] [NO_INSTALL])
# Builds <name>.so as a MODULE library against pntfuse::sdk with hidden visibility, C++17 and
# warnings, and installs it to <prefix>/${PNTFUSE_PLUGIN_SUBDIR} (lib/pntfuse/plugins), where
# the host looks beside its own bin/. Name and kind are declared once, by the plugin's
# PNTFUSE_REGISTER_<KIND>(Class, "<name>", version, summary) in one of SOURCES: the name is read
# from there (re-read whenever that file changes), the target is pntfuse_plugin_<name>.
# Used unchanged inside the pntfuse tree and, through find_package(pntfuse), out of tree.
function(pntfuse_add_plugin)
  cmake_parse_arguments(ARG "NO_INSTALL" "OUTPUT_DIRECTORY" "SOURCES;LINK" ${ARGN})
  if(NOT ARG_SOURCES OR ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "pntfuse_add_plugin: expected SOURCES <src...> [LINK <targets...>] "
                        "[OUTPUT_DIRECTORY <dir>] [NO_INSTALL], got: ${ARGN}")
  endif()
  # The registration: PNTFUSE_REGISTER_*(Class, "name", ...), or a hand-written handshake
  # PNTFUSE_DETAIL_HANDSHAKE(kind, "name", ...) as in the loader's tests.
  set(names "")
  foreach(src IN LISTS ARG_SOURCES)
    get_filename_component(file "${src}" ABSOLUTE)
    if(NOT EXISTS "${file}")
      continue()
    endif()
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${file}")
    file(READ "${file}" text)
    string(REGEX MATCHALL "PNTFUSE_(REGISTER_[A-Z_]+|DETAIL_HANDSHAKE)[ \t\r\n]*\\([^,\"]*,[ \t\r\n]*\"[^\"]*\""
           found "${text}")
    foreach(match IN LISTS found)
      string(REGEX REPLACE ".*\"([^\"]*)\"$" "\\1" name "${match}")
      list(APPEND names "${name}")
    endforeach()
  endforeach()
  list(LENGTH names count)
  if(NOT count EQUAL 1)
    message(FATAL_ERROR "pntfuse_add_plugin: expected exactly one PNTFUSE_REGISTER_<KIND>(Class, \"name\", "
                        "version, summary) in SOURCES (${ARG_SOURCES}), found ${count}: ${names}")
  endif()
  if(NOT names MATCHES "^[A-Za-z0-9_-]+$")
    message(FATAL_ERROR "pntfuse_add_plugin: plugin name '${names}' (from PNTFUSE_REGISTER_*) must be "
                        "letters, digits, '_' or '-': it is the file name <name>.so")
  endif()
  set(name "${names}")
  set(target "pntfuse_plugin_${name}")
  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE pntfuse::sdk ${ARG_LINK})
  target_compile_features(${target} PRIVATE cxx_std_17)
  if(TARGET pntfuse_warnings)
    target_link_libraries(${target} PRIVATE pntfuse_warnings)
  else()
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  endif()
  if(NOT ARG_OUTPUT_DIRECTORY)
    if(PNTFUSE_PLUGIN_OUTPUT_DIR)
      set(ARG_OUTPUT_DIRECTORY "${PNTFUSE_PLUGIN_OUTPUT_DIR}")
    else()
      # Out of tree: every plugin of the project in one directory, ready for PNTFUSE_PLUGIN_PATH.
      set(ARG_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/plugins")
    endif()
  endif()
  # Installed plugins live in <prefix>/lib/pntfuse/plugins and find libpntfuse_sdk.so two levels
  # up; out of tree also where the SDK itself is installed (the plugin's prefix may differ).
  set(rpath "$ORIGIN/../..")
  if(PNTFUSE_SDK_LIBRARY_DIR)
    list(APPEND rpath "${PNTFUSE_SDK_LIBRARY_DIR}")
  endif()
  set_target_properties(${target} PROPERTIES
    PREFIX "" OUTPUT_NAME "${name}"
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
    LIBRARY_OUTPUT_DIRECTORY "${ARG_OUTPUT_DIRECTORY}"
    INSTALL_RPATH "${rpath}")
  if(NOT ARG_NO_INSTALL AND PNTFUSE_PLUGIN_SUBDIR)
    install(TARGETS ${target} LIBRARY DESTINATION "${PNTFUSE_PLUGIN_SUBDIR}")
  endif()
endfunction()
