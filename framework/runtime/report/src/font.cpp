#include "glyphs.hpp"

#include <cmath>
#include <stdexcept>

#ifndef PNTFUSE_FONT_FILE
#error "PNTFUSE_FONT_FILE: the TrueType file embedded in the library (CMake finds DejaVuSans.ttf)"
#endif

// The font file's bytes, assembled into the library: figures need no font installed at run time.
__asm__(".section .rodata\n"
        ".balign 16\n"
        ".hidden pntfuse_report_font_begin\n"
        "pntfuse_report_font_begin:\n"
        ".incbin \"" PNTFUSE_FONT_FILE "\"\n"
        ".hidden pntfuse_report_font_end\n"
        "pntfuse_report_font_end:\n"
        ".previous\n");
extern "C" const unsigned char pntfuse_report_font_begin[];
extern "C" const unsigned char pntfuse_report_font_end[];

namespace pntfuse::runtime::report_detail {

Font::Font() : impl_(std::make_unique<Impl>()) {
  if (FT_Init_FreeType(&impl_->library) != 0) throw PlotError("FreeType failed to start");
  if (FT_New_Memory_Face(impl_->library, pntfuse_report_font_begin,
                         static_cast<FT_Long>(pntfuse_report_font_end - pntfuse_report_font_begin),
                         0, &impl_->face) != 0) {
    FT_Done_FreeType(impl_->library);
    throw PlotError("FreeType cannot read the embedded font");
  }
}

Font::~Font() {
  FT_Done_Face(impl_->face);
  FT_Done_FreeType(impl_->library);
}

double Font::width(const std::string& utf8, double size_px) const {
  double w = 0.0;
  for (const std::uint32_t c : impl_->decode(utf8)) w += impl_->advance(c, size_px);
  return w;
}

void Font::Impl::set_size(double px) {
  if (px == size_px) return;
  FT_Set_Char_Size(face, 0, static_cast<FT_F26Dot6>(std::lround(px * 64.0)), 72, 72);
  size_px = px;
}

namespace {

void copy_bitmap(const FT_GlyphSlot slot, Glyph& g) {
  const FT_Bitmap& b = slot->bitmap;
  g.left = slot->bitmap_left;
  g.top = slot->bitmap_top;
  g.width = static_cast<int>(b.width);
  g.rows = static_cast<int>(b.rows);
  g.advance_x = static_cast<double>(slot->advance.x) / 64.0;
  g.advance_y = static_cast<double>(slot->advance.y) / 64.0;
  g.coverage.resize(static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.rows));
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.width; ++c)
      g.coverage[static_cast<std::size_t>(r * g.width + c)] = b.buffer[r * b.pitch + c];
}

}  // namespace

const Glyph& Font::Impl::glyph(std::uint32_t codepoint, double px) {
  const FT_UInt index = FT_Get_Char_Index(face, codepoint);
  const std::uint64_t key = (static_cast<std::uint64_t>(std::lround(px * 64.0)) << 32) | index;
  auto it = upright.find(key);
  if (it != upright.end()) return it->second;
  set_size(px);
  FT_Set_Transform(face, nullptr, nullptr);
  Glyph& g = upright[key];
  if (FT_Load_Glyph(face, index, FT_LOAD_RENDER | FT_LOAD_TARGET_LIGHT) == 0)
    copy_bitmap(face->glyph, g);
  return g;
}

void Font::Impl::turned_glyph(std::uint32_t codepoint, double px, double angle_deg, Glyph& out) {
  set_size(px);
  const double a = angle_deg * M_PI / 180.0;
  FT_Matrix m;
  m.xx = static_cast<FT_Fixed>(std::lround(std::cos(a) * 65536.0));
  m.xy = static_cast<FT_Fixed>(std::lround(-std::sin(a) * 65536.0));
  m.yx = static_cast<FT_Fixed>(std::lround(std::sin(a) * 65536.0));
  m.yy = m.xx;
  FT_Set_Transform(face, &m, nullptr);
  out = Glyph{};
  if (FT_Load_Char(face, codepoint, FT_LOAD_RENDER | FT_LOAD_NO_HINTING) == 0)
    copy_bitmap(face->glyph, out);
  FT_Set_Transform(face, nullptr, nullptr);
}

double Font::Impl::advance(std::uint32_t codepoint, double px) { return glyph(codepoint, px).advance_x; }

const std::vector<std::uint32_t>& Font::Impl::decode(const std::string& utf8) {
  codepoints.clear();
  for (std::size_t i = 0; i < utf8.size();) {
    const auto b = static_cast<unsigned char>(utf8[i]);
    const int extra = b < 0x80 ? 0 : (b >> 5) == 6 ? 1 : (b >> 4) == 14 ? 2 : (b >> 3) == 30 ? 3 : -1;
    std::uint32_t c = extra == 0 ? b : extra == 1 ? b & 0x1Fu : extra == 2 ? b & 0x0Fu : b & 0x07u;
    bool ok = extra >= 0 && i + static_cast<std::size_t>(extra) < utf8.size() + (extra == 0 ? 1 : 0);
    for (int k = 1; ok && k <= extra; ++k) {
      const auto cont = static_cast<unsigned char>(utf8[i + static_cast<std::size_t>(k)]);
      ok = (cont & 0xC0) == 0x80;
      c = (c << 6) | (cont & 0x3Fu);
    }
    codepoints.push_back(ok ? c : 0xFFFDu);
    i += ok ? static_cast<std::size_t>(extra) + 1 : 1;
  }
  return codepoints;
}

}  // namespace pntfuse::runtime::report_detail
