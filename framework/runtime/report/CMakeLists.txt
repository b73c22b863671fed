# Figures (drawn in-process: FreeType text, PNG or SVG) and the self-contained HTML report
# of a run; `pntfuse plot` / `compare`.
find_package(Freetype REQUIRED)
# The figures' font, assembled into the library (Debian fonts-dejavu-core; Bitstream Vera licence).
find_file(PNTFUSE_FONT_FILE DejaVuSans.ttf PATHS /usr/share/fonts/truetype/dejavu NO_DEFAULT_PATH
          DOC "TrueType font of the figures")
if(NOT PNTFUSE_FONT_FILE)
  message(FATAL_ERROR "DejaVuSans.ttf not found: apt-get install fonts-dejavu-core (or set PNTFUSE_FONT_FILE)")
endif()
add_library(pntfuse_runtime_report STATIC
  src/draw.cpp
  src/figures.cpp
  src/font.cpp
  src/html.cpp
  src/raster.cpp
  src/svg.cpp
  src/report.cpp
  src/run_data.cpp
  src/util.cpp)
target_include_directories(pntfuse_runtime_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pntfuse_runtime_report PUBLIC pntfuse::sdk PRIVATE pntfuse_runtime_output yaml-cpp Threads::Threads Freetype::Freetype pntfuse_warnings)
set_source_files_properties(src/font.cpp PROPERTIES
  COMPILE_DEFINITIONS "PNTFUSE_FONT_FILE=\"${PNTFUSE_FONT_FILE}\""
  OBJECT_DEPENDS "${PNTFUSE_FONT_FILE}")
