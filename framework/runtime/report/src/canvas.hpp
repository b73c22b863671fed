#pragma once
// Drawing surfaces of the figures: a raster canvas (PNG) and a vector canvas (SVG) with the same
// primitives, in pixel coordinates (x right, y down, origin at the top left corner). Text is
// DejaVu Sans, embedded in the library, and measured the same way for both.
#include "internal.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pntfuse::runtime::report_detail {

struct Box {
  double left, top, right, bottom;
  double width() const { return right - left; }
  double height() const { return bottom - top; }
};

enum class Anchor { start, middle, end };  // where along the text its anchor point lies
enum class Marker { disc, cross };

// On/off lengths (px) of a line's dash pattern (1 solid: {0, 0}; 2 dashed; 3 short dashes),
// scaled with the line's width; both canvases draw it.
struct DashPattern {
  double on, off;
};
DashPattern dash_pattern(int dash, double width_px);

// The embedded font (FreeType); not thread-safe: one per canvas.
class Font {
 public:
  Font();
  ~Font();
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;
  double width(const std::string& utf8, double size_px) const;  // advance of the whole text
  static double cap_height(double size_px) { return 0.73 * size_px; }  // DejaVu Sans
  struct Impl;
  Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

class Canvas {
 public:
  virtual ~Canvas() = default;
  // Through (x[i], y[i]); a NaN coordinate ends one piece and the next finite point starts
  // another. dash: 1 solid, 2 dashed, 3 short dashes.
  virtual void polyline(const std::vector<double>& x, const std::vector<double>& y, Rgb colour,
                        double width_px, int dash) = 0;
  // The area between y_top[i] and y_bottom[i] over increasing x[i], opaque; NaN points are
  // skipped.
  virtual void band(const std::vector<double>& x, const std::vector<double>& y_top,
                    const std::vector<double>& y_bottom, Rgb colour) = 0;
  virtual void fill_rect(const Box& box, Rgb colour) = 0;  // opaque
  virtual void stroke_rect(const Box& box, Rgb colour, double width_px) = 0;
  // Translucent upright hatching over what is drawn already.
  virtual void hatch_rect(const Box& box, Rgb colour) = 0;
  virtual void marker(double x, double y, Marker kind, double size_px, Rgb colour) = 0;
  // The baseline passes through (x, y) at `anchor`; angle_deg turns the text counter-clockwise.
  virtual void text(double x, double y, const std::string& utf8, double size_px, Rgb colour,
                    Anchor anchor, double angle_deg = 0.0) = 0;
  virtual void clip(const Box& box) = 0;  // primitives are cut to `box` until unclip()
  virtual void unclip() = 0;
  virtual std::string finish() = 0;  // the file's bytes
  const Font& font() const { return font_; }

 protected:
  Font font_;
};

std::unique_ptr<Canvas> make_raster_canvas(int width_px, int height_px);  // PNG
std::unique_ptr<Canvas> make_svg_canvas(int width_px, int height_px);

// A PNG of 8-bit RGB pixels (row-major, 3 bytes per pixel).
std::string encode_png(const std::uint8_t* rgb, int width_px, int height_px);

}  // namespace pntfuse::runtime::report_detail
