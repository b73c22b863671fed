// The in-process renderer: its PNG encoder against an independent decoder (the fixtures': zlib's
// inflate and the five PNG filters), the raster primitives pixel by pixel, text metrics of the embedded font,
// and the layout (data mapped to pixels, tics at round values, log axes) through the figures.
#include "canvas.hpp"
#include "fixtures.hpp"
#include "internal.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <regex>

using namespace pntfuse::runtime;
using namespace pntfuse::runtime::report_detail;

namespace {

using Image = report_test::PngImage;

Image decode_png(const std::string& png) {
  Image image = report_test::decode_png(png);
  EXPECT_EQ(image.error, "");
  return image;
}

double channel(Rgb c, int shift) { return static_cast<double>((c >> shift) & 0xFFu); }

double darkness(Rgb c) {  // 0 white .. 1 black
  return 1.0 - (channel(c, 16) + channel(c, 8) + channel(c, 0)) / (3.0 * 255.0);
}

TEST(RenderPng, RandomImagesRoundTripThroughAnIndependentDecoder) {
  std::mt19937 rng(7);
  // Runs of every length class (short, 258, 259..261 that must be split, thousands) appear in
  // rows copied from the row above with random stretches changed, and in uniform rows.
  for (const std::uint32_t w : {1u, 2u, 86u, 87u, 200u, 1200u}) {
    const std::uint32_t h = 37;
    std::vector<std::uint8_t> rgb(3 * static_cast<std::size_t>(w) * h, 255);
    for (std::uint32_t r = 0; r < h; ++r) {
      std::uint8_t* row = &rgb[3 * static_cast<std::size_t>(w) * r];
      if (r > 0) std::copy(row - 3 * w, row, row);
      const int kind = static_cast<int>(rng() % 4);
      const std::size_t n = 3 * static_cast<std::size_t>(w);
      if (kind == 0) {
        for (std::size_t k = 0; k < n; ++k) row[k] = static_cast<std::uint8_t>(rng());
      } else if (kind == 1) {
        const std::size_t from = rng() % n, length = rng() % (n - from + 1);
        for (std::size_t k = from; k < from + length; ++k) row[k] = static_cast<std::uint8_t>(rng() % 3);
      } else if (kind == 2) {
        std::fill(row, row + n, static_cast<std::uint8_t>(rng()));
      }
    }
    const Image back = decode_png(encode_png(rgb.data(), static_cast<int>(w), static_cast<int>(h)));
    EXPECT_EQ(back.width, w);
    EXPECT_EQ(back.height, h);
    EXPECT_TRUE(back.rgb == rgb) << "width " << w;
  }
}

TEST(RenderPng, AWhiteFigureIsSmall) {
  std::vector<std::uint8_t> rgb(3 * 1200 * 900, 255);
  const std::string png = encode_png(rgb.data(), 1200, 900);
  EXPECT_LT(png.size(), 25000u);  // a row: its filter byte and 14 runs of 258 bytes in 13 bits each
  EXPECT_EQ(decode_png(png).rgb, rgb);
}

Image drawn(Canvas& canvas) { return decode_png(canvas.finish()); }


TEST(RasterCanvas, RectanglesCoverWholePixelsAndBlendPartialOnes) {
  auto canvas = make_raster_canvas(20, 10);
  canvas->fill_rect({2.0, 3.0, 5.5, 6.0}, 0x000000);
  const Image im = drawn(*canvas);
  for (std::uint32_t x = 2; x <= 4; ++x)
    for (std::uint32_t y = 3; y <= 5; ++y) EXPECT_EQ(im.at(x, y), 0x000000u) << x << "," << y;
  EXPECT_NEAR(darkness(im.at(5, 4)), 0.5, 0.01);  // half of the pixel
  for (const auto& [x, y] : {std::pair{1u, 4u}, {6u, 4u}, {3u, 2u}, {3u, 6u}}) EXPECT_EQ(im.at(x, y), 0xffffffu);
}

TEST(RasterCanvas, ALineIsAsWideAsAskedAndClipped) {
  auto canvas = make_raster_canvas(40, 20);
  canvas->polyline({5.0, 35.0}, {10.0, 10.0}, 0x000000, 2.0, 1);  // covers y in [9, 11]
  canvas->clip({0.0, 0.0, 40.0, 5.0});
  canvas->polyline({5.0, 35.0}, {15.0, 15.0}, 0x000000, 2.0, 1);  // outside the clip box
  canvas->unclip();
  const Image im = drawn(*canvas);
  EXPECT_EQ(im.at(20, 9), 0x000000u);
  EXPECT_EQ(im.at(20, 10), 0x000000u);
  EXPECT_EQ(im.at(20, 8), 0xffffffu);
  EXPECT_EQ(im.at(20, 11), 0xffffffu);
  EXPECT_EQ(im.at(20, 15), 0xffffffu);
  EXPECT_EQ(im.at(20, 14), 0xffffffu);
  // A NaN breaks the line: nothing between the pieces.
  auto broken = make_raster_canvas(40, 20);
  broken->polyline({2.0, 10.0, NAN, 30.0, 38.0}, {10.0, 10.0, 10.0, 10.0, 10.0}, 0x000000, 2.0, 1);
  const Image b = drawn(*broken);
  EXPECT_EQ(b.at(6, 10), 0x000000u);
  EXPECT_EQ(b.at(20, 10), 0xffffffu);
  EXPECT_EQ(b.at(34, 10), 0x000000u);
}

TEST(RasterCanvas, ADashedLineHasGaps) {
  auto canvas = make_raster_canvas(100, 10);
  canvas->polyline({0.0, 100.0}, {5.0, 5.0}, 0x000000, 1.0, 2);  // 5 px on, 3 px off
  const Image im = drawn(*canvas);
  int dark = 0;
  for (std::uint32_t x = 0; x < 100; ++x) dark += darkness(im.at(x, 4)) > 0.3 || darkness(im.at(x, 5)) > 0.3;
  EXPECT_GT(dark, 50);
  EXPECT_LT(dark, 80);
}

TEST(RasterCanvas, ABandFillsBetweenItsEdgesAndStackedBandsLeaveNoSeam) {
  auto canvas = make_raster_canvas(30, 20);
  canvas->band({0.0, 30.0}, {2.0, 2.0}, {6.3, 6.3}, 0xff0000);
  canvas->band({0.0, 30.0}, {6.3, 6.3}, {12.0, 12.0}, 0x0000ff);
  const Image im = drawn(*canvas);
  EXPECT_EQ(im.at(15, 1), 0xffffffu);
  for (std::uint32_t y = 2; y <= 5; ++y) EXPECT_EQ(im.at(15, y), 0xff0000u) << y;
  for (std::uint32_t y = 6; y <= 11; ++y) EXPECT_EQ(im.at(15, y), 0x0000ffu) << y;
  EXPECT_EQ(im.at(15, 12), 0xffffffu);
}

TEST(FontMetrics, AdvancesAreDejaVuSans) {
  const Font font;
  // DejaVu Sans advances: 'A' 1401/2048 em, 'g' 1300/2048 em (unhinted); hinting rounds each.
  EXPECT_NEAR(font.width("Ag", 20.0), 20.0 * (1401.0 + 1300.0) / 2048.0, 1.0);
  EXPECT_NEAR(font.width("Ag", 40.0), 2.0 * font.width("Ag", 20.0), 3.0);
  EXPECT_EQ(font.width("", 12.0), 0.0);
  EXPECT_GT(font.width("σ°µ±", 12.0), 4 * 4.0);  // glyphs of the unit symbols, not boxes of zero width
}

// The bounding box of the pixels darker than 30%.
Box inked_box(const Image& im) {
  Box box{1e9, 1e9, -1e9, -1e9};
  for (std::uint32_t y = 0; y < im.height; ++y)
    for (std::uint32_t x = 0; x < im.width; ++x)
      if (darkness(im.at(x, y)) > 0.3)
        box = {std::min<double>(box.left, x), std::min<double>(box.top, y), std::max<double>(box.right, x),
               std::max<double>(box.bottom, y)};
  return box;
}

TEST(RasterCanvas, TextInksWhereItIsAnchored) {
  auto canvas = make_raster_canvas(200, 60);
  const double w = canvas->font().width("pos_n [m]", 12.0);
  canvas->text(100.0, 30.0, "pos_n [m]", 12.0, 0x000000, Anchor::middle);
  const Box ink = inked_box(drawn(*canvas));
  EXPECT_NEAR(ink.left, 100.0 - 0.5 * w, 2.5);
  EXPECT_NEAR(ink.right, 100.0 + 0.5 * w, 2.5);
  EXPECT_GE(ink.top, 30.0 - 12.0);    // above the baseline by at most the size
  EXPECT_LE(ink.bottom, 30.0 + 4.0);  // descenders of p, _ and brackets
  EXPECT_LT(ink.top, 30.0 - 7.0);     // capitals and brackets rise above the x-height
}

TEST(RasterCanvas, TurnedTextRunsUpwards) {
  auto canvas = make_raster_canvas(60, 200);
  canvas->text(30.0, 100.0, "share of variance", 12.0, 0x000000, Anchor::middle, 90.0);
  const Box ink = inked_box(drawn(*canvas));
  EXPECT_GT(ink.height(), 80.0);     // long along y
  EXPECT_LT(ink.width(), 16.0);      // one line across
  EXPECT_LE(ink.right, 30.0 + 4.0);  // the glyphs stand left of the baseline (tops to the left)
}

// ---------------------------------------------------------------- layout

std::vector<double> tic_labels(const std::string& svg) {
  std::vector<double> out;
  static const std::regex re(R"(<text[^>]*>(-?[0-9.]+(?:e[-+]?[0-9]+)?)</text>)");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it)
    out.push_back(std::stod((*it)[1]));
  return out;
}

Figure one_line_figure(double y_value, std::pair<double, double> yrange, bool log_y) {
  Figure fig;
  fig.name = "test";
  fig.title = "test figure";
  fig.xlabel = "time [min]";
  fig.xrange = std::make_pair(0.0, 180.0);
  fig.log_y = log_y;
  Panel p;
  p.title = "panel";
  p.ylabel = "y";
  p.yrange = yrange;
  Line line;
  line.x = {0.0, 180.0};
  line.y = {y_value, y_value};
  line.style = {Style::Kind::lines, 0xff0000, 2.0, 1};
  p.lines.push_back(line);
  fig.panels.push_back(p);
  return fig;
}

TEST(FigureLayout, TicsAreRoundValuesOverTheRange) {
  PlotOptions opt;
  opt.format = PlotFormat::svg;
  const auto linear = tic_labels(draw_figure(one_line_figure(75.0, {0.0, 100.0}, false), opt));
  for (const double v : {0.0, 20.0, 40.0, 60.0, 80.0, 100.0, 120.0, 160.0, 180.0})
    EXPECT_NE(std::count(linear.begin(), linear.end(), v), 0) << v;
  for (const double v : linear) EXPECT_EQ(std::fmod(v, 5.0), 0.0) << v;  // steps of 1, 2 or 5 × 10^k
  const auto log = tic_labels(draw_figure(one_line_figure(0.5, {1e-3, 10.0}, true), opt));
  for (const double v : {0.001, 0.01, 0.1, 1.0, 10.0}) EXPECT_NE(std::count(log.begin(), log.end(), v), 0) << v;
  EXPECT_EQ(std::count(log.begin(), log.end(), 5.0), 0);  // decades only when there are enough
}

// y = 75 on [0, 100] lies a quarter of the plot area below its top (y grows upwards), at the
// pixel rows the layout constants give.
TEST(FigureLayout, DataMapsToItsPixelRowUpwards) {
  PlotOptions opt;
  opt.width_px = 600;
  opt.height_px = 400;
  const Image im = decode_png(draw_figure(one_line_figure(75.0, {0.0, 100.0}, false), opt));
  std::vector<std::uint32_t> red_rows;
  for (std::uint32_t y = 0; y < im.height; ++y) {
    const Rgb c = im.at(300, y);
    if (channel(c, 16) > 200 && channel(c, 8) < 80 && channel(c, 0) < 80) red_rows.push_back(y);
  }
  ASSERT_FALSE(red_rows.empty());
  // The layout of draw.cpp: title 2 × 11 pt, panel top margin 2.2 × kFontPx, bottom margin of
  // the tic labels and the x label.
  const double top = 2.0 * 11.0 * 4.0 / 3.0 + 2.2 * kFontPx;
  const double bottom = 400.0 - (5.0 + 1.4 * kFontPx) - 1.6 * kFontPx;
  const double expected = top + 0.25 * (bottom - top);
  const double mid = 0.5 * (red_rows.front() + red_rows.back());
  EXPECT_NEAR(mid + 0.5, expected, 1.0);
}

}  // namespace
