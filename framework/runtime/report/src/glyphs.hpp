#pragma once
// FreeType side of Font: glyph bitmaps for the raster canvas.
#include "canvas.hpp"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace pntfuse::runtime::report_detail {

// An 8-bit coverage bitmap placed relative to the pen: its top left pixel is at
// (pen_x + left, pen_y - top), y down.
struct Glyph {
  int left = 0, top = 0, width = 0, rows = 0;
  double advance_x = 0.0, advance_y = 0.0;  // pen motion, px (y up, as FreeType's)
  std::vector<std::uint8_t> coverage;       // rows × width
};

struct Font::Impl {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  double size_px = 0.0;
  std::unordered_map<std::uint64_t, Glyph> upright;  // (size in 1/64 px, glyph index)
  std::vector<std::uint32_t> codepoints;             // scratch of decode()

  void set_size(double px);
  // Horizontal glyphs are cached; turned ones (angle_deg != 0) are rendered into `out`.
  const Glyph& glyph(std::uint32_t codepoint, double size_px);
  void turned_glyph(std::uint32_t codepoint, double size_px, double angle_deg, Glyph& out);
  double advance(std::uint32_t codepoint, double size_px);
  const std::vector<std::uint32_t>& decode(const std::string& utf8);  // invalid bytes → U+FFFD
};

}  // namespace pntfuse::runtime::report_detail
