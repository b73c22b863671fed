// Lays out a Figure (panels in rows × columns, axes, tics, keys) and draws it on a canvas.
#include "canvas.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pntfuse::runtime::report_detail {

namespace {

constexpr double kTitlePx = 11.0 * 4.0 / 3.0;  // figure title, 11 pt
constexpr double kKeyPx = 8.0 * 4.0 / 3.0;     // key entries, 8 pt
constexpr double kTicPx = 5.0;                 // tic mark length
constexpr double kSamplePx = 30.0;             // line sample of a key entry
constexpr double kBandDensity = 0.85;          // fill of bands and boxes (gnuplot's "fs solid 0.85")
constexpr Rgb kInk = 0x000000;
constexpr Rgb kGrid = 0xe4e4e4;

// Outages of up to six sensors: pastel fills behind lines, dark hatching over filled areas.
Rgb shade_colour(std::size_t i, bool in_front) {
  static const Rgb pastel[] = {0xf6c6c6, 0xc6dcf6, 0xd9f0c6, 0xf6e6c6, 0xe3c6f6, 0xc6f0ec};
  static const Rgb dark[] = {0x202020, 0x404080, 0x206020, 0x806020, 0x602080, 0x208080};
  return in_front ? dark[i % 6] : pastel[i % 6];
}
constexpr double kShadeDensity = 0.6;

// `colour` at `density` over white: an opaque fill, so that overlapping bars do not mix.
Rgb density(Rgb colour, double d) {
  Rgb out = 0;
  for (int shift = 16; shift >= 0; shift -= 8) {
    const double c = static_cast<double>((colour >> shift) & 0xFFu);
    out |= static_cast<Rgb>(std::lround(255.0 + d * (c - 255.0))) << shift;
  }
  return out;
}

// gnuplot's default palette (rgbformulae 7,5,15: black, blue, red, yellow) at t in [0, 1].
Rgb heat(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const double r = std::sqrt(t), g = t * t * t, b = std::max(0.0, std::sin(2.0 * M_PI * t));
  auto byte = [](double v) { return static_cast<Rgb>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); };
  return byte(r) << 16 | byte(g) << 8 | byte(b);
}

std::string tic_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

struct Tic {
  double value;
  std::string label;
};

// Multiples of 1, 2 or 5 × 10^k over [lo, hi], at least min_spacing_px apart.
std::vector<Tic> linear_tics(double lo, double hi, double length_px, double min_spacing_px) {
  std::vector<Tic> tics;
  if (!(hi > lo) || !std::isfinite(hi - lo)) return tics;
  const double most = std::max(1.0, std::floor(length_px / min_spacing_px));
  const double raw = (hi - lo) / most;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10.0 * magnitude;
  for (const double m : {1.0, 2.0, 5.0})
    if (m * magnitude >= raw) {
      step = m * magnitude;
      break;
    }
  const double eps = 1e-9;
  for (double k = std::ceil(lo / step - eps); k <= std::floor(hi / step + eps); k += 1.0) {
    double v = k * step;
    if (std::abs(v) < step * eps) v = 0.0;
    tics.push_back({v, tic_text(v)});
  }
  return tics;
}

// Decades over [lo, hi] (lo > 0), every n-th when they would crowd; with 2 and 5 between them
// when fewer than two decades show, and linear tics when that is still too few.
std::vector<Tic> log_tics(double lo, double hi, double length_px, double min_spacing_px) {
  std::vector<Tic> tics;
  if (!(lo > 0.0) || !(hi > lo)) return tics;
  const int k0 = static_cast<int>(std::floor(std::log10(lo))), k1 = static_cast<int>(std::ceil(std::log10(hi)));
  const int every = std::max(1, static_cast<int>(std::ceil((k1 - k0) * min_spacing_px / std::max(length_px, 1.0))));
  auto inside = [&](double v) { return v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9); };
  for (int k = k0; k <= k1; k += every)
    if (inside(std::pow(10.0, k))) tics.push_back({std::pow(10.0, k), tic_text(std::pow(10.0, k))});
  if (tics.size() >= 2) return tics;
  tics.clear();
  for (int k = k0; k <= k1; ++k)
    for (const double m : {1.0, 2.0, 5.0})
      if (inside(m * std::pow(10.0, k))) tics.push_back({m * std::pow(10.0, k), tic_text(m * std::pow(10.0, k))});
  return tics.size() >= 2 ? tics : linear_tics(lo, hi, length_px, min_spacing_px);
}

// A data axis onto [px_from, px_to] (px_to < px_from for y).
struct Scale {
  double lo, hi, px_from, px_to;
  bool log;
  double operator()(double v) const {
    if (log) {
      if (!(v > 0.0)) return NAN;
      v = std::log10(v);
      return px_from + (v - std::log10(lo)) / (std::log10(hi) - std::log10(lo)) * (px_to - px_from);
    }
    return px_from + (v - lo) / (hi - lo) * (px_to - px_from);
  }
};

std::pair<double, double> sane(std::pair<double, double> r, bool log) {
  if (log) {
    if (!(r.first > 0.0)) r.first = r.second > 0.0 ? r.second / 10.0 : 1.0;
    if (!(r.second > r.first)) r.second = r.first * 10.0;
    return r;
  }
  if (!std::isfinite(r.first) || !std::isfinite(r.second)) return {-1.0, 1.0};
  if (!(r.second > r.first)) {
    const double half = r.first == 0.0 ? 1.0 : std::abs(r.first) * 0.1;
    return {r.first - half, r.first + half};
  }
  return r;
}

// Extent of the values (y and the third column where it holds values), over positive ones on a
// log axis.
std::pair<double, double> data_extent(const Panel& panel, bool of_x, bool log) {
  double lo = INFINITY, hi = -INFINITY;
  auto take = [&](double v) {
    if (std::isfinite(v) && (!log || v > 0.0)) lo = std::min(lo, v), hi = std::max(hi, v);
  };
  for (const auto& line : panel.lines) {
    const auto kind = line.style.kind;
    if (of_x) {
      for (std::size_t i = 0; i < line.x.size(); ++i) {
        const double half = kind == Style::Kind::image ? 0.5
                            : kind == Style::Kind::boxes
                                ? 0.5 * (line.y_low.empty() ? 0.7 : line.y_low[i])
                                : 0.0;
        take(line.x[i] - half);
        take(line.x[i] + half);
      }
      continue;
    }
    if (kind == Style::Kind::image) {
      for (double v : line.y) take(v - 0.5), take(v + 0.5);
      continue;
    }
    for (double v : line.y) take(v);
    if (kind == Style::Kind::band)
      for (double v : line.y_low) take(v);
    if (kind == Style::Kind::boxes && !log) take(0.0);
  }
  return {lo, hi};
}

std::pair<double, double> y_range(const Panel& panel, bool log) {
  if (panel.yrange) return sane(*panel.yrange, log);
  auto [lo, hi] = data_extent(panel, false, log);
  if (!std::isfinite(lo)) return sane({NAN, NAN}, log);
  if (log) return sane({lo / 1.25, hi * 1.25}, true);
  if (hi - lo <= 1e-300 * std::max(1.0, std::abs(hi))) return sane({hi, hi}, false);
  const double margin = 0.05 * (hi - lo);
  return {lo - margin, hi + margin};
}

std::pair<double, double> x_range(const Figure& figure, const Panel& panel, double length_px) {
  if (figure.xrange) return sane(*figure.xrange, figure.log_x);
  auto [lo, hi] = data_extent(panel, true, figure.log_x);
  if (!std::isfinite(lo)) return sane({NAN, NAN}, figure.log_x);
  if (figure.log_x) return sane({lo / 1.1, hi * 1.1}, true);
  const auto r = sane({lo, hi}, false);
  // To the tics around the data, as gnuplot's autoscale does.
  const auto tics = linear_tics(r.first, r.second, length_px, 70.0);
  if (tics.size() < 2) return r;
  const double step = tics[1].value - tics[0].value;
  return {std::floor(r.first / step + 1e-9) * step, std::ceil(r.second / step - 1e-9) * step};
}

bool keyed_line(const Line& l) { return !l.title.empty(); }

struct KeyEntry {
  std::string text;
  Style style;
  bool shade = false, shade_in_front = false;
};

class FigureDrawer {
 public:
  FigureDrawer(const Figure& figure, const PlotOptions& options, Canvas& canvas)
      : f_(figure), options_(options), c_(canvas) {}

  void draw() {
    const double w = options_.width_px, h = options_.height_px;
    const double title_h = f_.title.empty() ? 4.0 : 2.0 * kTitlePx;
    if (!f_.title.empty()) c_.text(0.5 * w, 1.35 * kTitlePx, f_.title, kTitlePx, kInk, Anchor::middle);
    // Keys sit in the right margin of the right-hand column only (the left column repeats the
    // same legend), as wide as the longest entry of the figure.
    double longest = 0.0;
    for (const auto& panel : f_.panels)
      for (const auto& line : panel.lines) longest = std::max(longest, c_.font().width(line.title, kKeyPx));
    for (const auto& shade : f_.shades)
      longest = std::max(longest, c_.font().width(shade.label + " outage", kKeyPx));
    key_width_ = 18.0 + kSamplePx + longest;
    const double cell_w = w / f_.cols, cell_h = (h - title_h) / f_.rows;
    for (std::size_t i = 0; i < f_.panels.size(); ++i) {
      const int row = static_cast<int>(i) / f_.cols, col = static_cast<int>(i) % f_.cols;
      draw_panel(f_.panels[i], Box{col * cell_w, title_h + row * cell_h, (col + 1) * cell_w,
                                   title_h + (row + 1) * cell_h},
                 col == f_.cols - 1);
    }
  }

 private:
  void draw_panel(const Panel& panel, const Box& cell, bool right_column) {
    const bool keyed = right_column && std::any_of(panel.lines.begin(), panel.lines.end(), keyed_line);
    const Line* image = nullptr;
    for (const auto& l : panel.lines)
      if (l.style.kind == Style::Kind::image) image = &l;
    // The colour box of an image: its scale and the space for its tic labels.
    double z_lo = INFINITY, z_hi = -INFINITY;
    if (image)
      for (double v : image->y_low)
        if (std::isfinite(v)) z_lo = std::min(z_lo, v), z_hi = std::max(z_hi, v);
    const auto z_range = sane({z_lo, z_hi}, false);
    double colour_box_w = 0.0;
    std::vector<Tic> z_tics;
    if (image) {
      z_tics = linear_tics(z_range.first, z_range.second, 0.5 * cell.height(), 40.0);
      double widest = 0.0;
      for (const auto& t : z_tics) widest = std::max(widest, c_.font().width(t.label, kFontPx));
      colour_box_w = 10.0 + 14.0 + 6.0 + widest;
    }
    const double right_margin =
        (keyed ? key_width_ + 2.0 * kCharPx : kRightMarginMinChars * kCharPx) + colour_box_w;
    Box area{cell.left + kLeftMarginChars * kCharPx, cell.top + 2.2 * kFontPx,
             cell.right - right_margin, 0.0};
    if (area.right - area.left < 10.0) area.right = area.left + 10.0;
    const auto xr = x_range(f_, panel, area.width());
    // Custom x tic labels wider than their spacing (state names side by side) turn by 30°.
    double tic_band = kTicPx + 1.4 * kFontPx;
    bool turned_xtics = false;
    if (!panel.xtics.empty()) {
      double widest = 0.0, lo = INFINITY, hi = -INFINITY;
      for (const auto& t : panel.xtics) {
        widest = std::max(widest, c_.font().width(t.second, kFontPx));
        lo = std::min(lo, t.first), hi = std::max(hi, t.first);
      }
      const double spacing = panel.xtics.size() > 1 ? area.width() * (hi - lo) / (xr.second - xr.first) /
                                                          static_cast<double>(panel.xtics.size() - 1)
                                                    : area.width();
      turned_xtics = widest > 0.9 * spacing;
      if (turned_xtics) tic_band = kTicPx + 0.5 * widest + 1.2 * kFontPx;
    }
    area.bottom = cell.bottom - tic_band - 1.6 * kFontPx;
    if (area.bottom - area.top < 10.0) area.bottom = area.top + 10.0;

    const auto yr = y_range(panel, f_.log_y);
    const Scale sx{xr.first, xr.second, area.left, area.right, f_.log_x};
    const Scale sy{yr.first, yr.second, area.bottom, area.top, f_.log_y};
    const auto x_tics = !panel.xtics.empty() ? custom(panel.xtics)
                        : f_.log_x ? log_tics(xr.first, xr.second, area.width(), 70.0)
                                   : linear_tics(xr.first, xr.second, area.width(), 70.0);
    const auto y_tics = !panel.ytics.empty() ? custom(panel.ytics)
                        : f_.log_y ? log_tics(yr.first, yr.second, area.height(), 40.0)
                                   : linear_tics(yr.first, yr.second, area.height(), 40.0);

    // Shades (outages) in x: behind the lines, or hatched over filled areas.
    std::vector<std::string> shade_labels;
    std::vector<std::pair<Box, std::size_t>> shade_boxes;
    if (panel.shaded)
      for (const auto& shade : f_.shades) {
        auto it = std::find(shade_labels.begin(), shade_labels.end(), shade.label);
        const auto k = static_cast<std::size_t>(it - shade_labels.begin());
        if (it == shade_labels.end()) shade_labels.push_back(shade.label);
        const double a = sx(shade.from_s), b = sx(shade.to_s);
        if (std::isfinite(a) && std::isfinite(b))
          shade_boxes.push_back({Box{std::min(a, b), area.top, std::max(a, b), area.bottom}, k});
      }
    c_.clip(area);
    if (!panel.shades_in_front)
      for (const auto& [box, k] : shade_boxes) c_.fill_rect(box, density(shade_colour(k, false), kShadeDensity));
    for (const auto& t : x_tics) {
      const double x = sx(t.value);
      if (std::isfinite(x)) c_.polyline({x, x}, {area.top, area.bottom}, kGrid, 1.0, 1);
    }
    for (const auto& t : y_tics) {
      const double y = sy(t.value);
      if (std::isfinite(y)) c_.polyline({area.left, area.right}, {y, y}, kGrid, 1.0, 1);
    }
    for (const auto& line : panel.lines) draw_line(line, sx, sy, z_range);
    if (panel.shades_in_front)
      for (const auto& [box, k] : shade_boxes) c_.hatch_rect(box, shade_colour(k, true));
    c_.unclip();

    // Border, tic marks (mirrored) and their labels.
    c_.stroke_rect(area, kInk, 1.0);
    for (const auto& t : x_tics) {
      const double x = sx(t.value);
      if (!(x >= area.left - 0.5 && x <= area.right + 0.5)) continue;
      c_.polyline({x, x}, {area.bottom, area.bottom - kTicPx}, kInk, 1.0, 1);
      c_.polyline({x, x}, {area.top, area.top + kTicPx}, kInk, 1.0, 1);
      if (!turned_xtics)
        c_.text(x, area.bottom + kTicPx + 1.05 * kFontPx, t.label, kFontPx, kInk, Anchor::middle);
      else
        c_.text(x + 0.3 * kFontPx, area.bottom + kTicPx + Font::cap_height(kFontPx), t.label,
                kFontPx, kInk, Anchor::end, 30.0);
    }
    for (const auto& t : y_tics) {
      const double y = sy(t.value);
      if (!(y >= area.top - 0.5 && y <= area.bottom + 0.5)) continue;
      c_.polyline({area.left, area.left + kTicPx}, {y, y}, kInk, 1.0, 1);
      c_.polyline({area.right, area.right - kTicPx}, {y, y}, kInk, 1.0, 1);
      c_.text(area.left - kTicPx, y + 0.5 * Font::cap_height(kFontPx), t.label, kFontPx, kInk, Anchor::end);
    }
    if (!panel.title.empty())
      c_.text(0.5 * (area.left + area.right), area.top - 0.6 * kFontPx, panel.title, kFontPx, kInk, Anchor::middle);
    if (!f_.xlabel.empty())
      c_.text(0.5 * (area.left + area.right), area.bottom + tic_band + 1.2 * kFontPx, f_.xlabel, kFontPx, kInk,
              Anchor::middle);
    if (!panel.ylabel.empty())
      c_.text(cell.left + 0.4 * kFontPx + Font::cap_height(kFontPx), 0.5 * (area.top + area.bottom), panel.ylabel,
              kFontPx, kInk, Anchor::middle, 90.0);
    if (image) draw_colour_box(area, z_range, z_tics);
    if (keyed) {
      std::vector<KeyEntry> entries;
      for (std::size_t k = 0; k < shade_labels.size(); ++k)
        entries.push_back({shade_labels[k] + " outage", Style{Style::Kind::band, shade_colour(k, panel.shades_in_front)},
                           true, panel.shades_in_front});
      for (const auto& line : panel.lines)
        if (keyed_line(line)) entries.push_back({line.title, line.style});
      draw_key(entries, area.right + kCharPx + colour_box_w, area.top);
    }
  }

  static std::vector<Tic> custom(const std::vector<std::pair<double, std::string>>& tics) {
    std::vector<Tic> out;
    for (const auto& [v, label] : tics) out.push_back({v, label});
    return out;
  }

  void draw_line(const Line& line, const Scale& sx, const Scale& sy, std::pair<double, double> z_range) {
    const Style& s = line.style;
    const std::size_t n = std::min(line.x.size(), line.y.size());
    switch (s.kind) {
      case Style::Kind::lines:
      case Style::Kind::linespoints: {
        px_.clear();
        py_.clear();
        for (std::size_t i = 0; i < n; ++i) {
          const double x = sx(line.x[i]), y = sy(line.y[i]);
          if (std::isfinite(x) && std::isfinite(y)) px_.push_back(x), py_.push_back(y);  // NaN: joined over
        }
        c_.polyline(px_, py_, s.colour, s.width_px, s.dash);
        if (s.kind == Style::Kind::linespoints)
          for (std::size_t i = 0; i < px_.size(); ++i) c_.marker(px_[i], py_[i], Marker::disc, 6.0, s.colour);
        break;
      }
      case Style::Kind::crosses:
        for (std::size_t i = 0; i < n; ++i) c_.marker(sx(line.x[i]), sy(line.y[i]), Marker::cross, 14.0, s.colour);
        break;
      case Style::Kind::band: {
        px_.resize(n);
        py_.resize(n);
        py_low_.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
          px_[i] = sx(line.x[i]);
          py_[i] = sy(line.y[i]);
          py_low_[i] = i < line.y_low.size() ? sy(line.y_low[i]) : NAN;
        }
        c_.band(px_, py_, py_low_, density(s.colour, kBandDensity));
        break;
      }
      case Style::Kind::boxes: {
        const double base = sy.log ? sy.px_from : sy(std::clamp(0.0, sy.lo, sy.hi));
        for (std::size_t i = 0; i < n; ++i) {
          const double half = 0.5 * (line.y_low.empty() ? 0.7 : line.y_low[i]);
          const double a = sx(line.x[i] - half), b = sx(line.x[i] + half), y = sy(line.y[i]);
          if (!std::isfinite(a) || !std::isfinite(b) || !std::isfinite(y)) continue;
          const Box box{std::min(a, b), std::min(base, y), std::max(a, b), std::max(base, y)};
          c_.fill_rect(box, density(s.colour, kBandDensity));
          c_.stroke_rect(box, s.colour, 1.0);
        }
        break;
      }
      case Style::Kind::image: {
        const double span = z_range.second - z_range.first;
        for (std::size_t i = 0; i < n && i < line.y_low.size(); ++i) {
          const double z = line.y_low[i];
          if (!std::isfinite(z)) continue;  // a hole
          // Edges on whole pixels: neighbouring cells meet without a seam.
          const double a = std::round(sx(line.x[i] - 0.5)), b = std::round(sx(line.x[i] + 0.5));
          const double t = std::round(sy(line.y[i] + 0.5)), u = std::round(sy(line.y[i] - 0.5));
          c_.fill_rect(Box{std::min(a, b), std::min(t, u), std::max(a, b), std::max(t, u)},
                       heat((z - z_range.first) / span));
        }
        break;
      }
    }
  }

  void draw_colour_box(const Box& area, std::pair<double, double> z_range, const std::vector<Tic>& tics) {
    const Box box{area.right + 10.0, area.top, area.right + 24.0, area.bottom};
    constexpr int kSteps = 64;
    for (int k = 0; k < kSteps; ++k) {
      const double y0 = std::round(box.bottom - box.height() * (k + 1) / kSteps);
      const double y1 = std::round(box.bottom - box.height() * k / kSteps);
      c_.fill_rect(Box{box.left, y0, box.right, y1}, heat((k + 0.5) / kSteps));
    }
    c_.stroke_rect(box, kInk, 1.0);
    const Scale sz{z_range.first, z_range.second, box.bottom, box.top, false};
    for (const auto& t : tics) {
      const double y = sz(t.value);
      c_.polyline({box.right - 4.0, box.right}, {y, y}, kInk, 1.0, 1);
      c_.text(box.right + 6.0, y + 0.5 * Font::cap_height(kFontPx), t.label, kFontPx, kInk, Anchor::start);
    }
  }

  void draw_key(const std::vector<KeyEntry>& entries, double left, double top) {
    const double row_h = 1.45 * kKeyPx;
    const Box frame{left, top, left + key_width_, top + 6.0 + row_h * static_cast<double>(entries.size())};
    c_.fill_rect(frame, 0xffffff);
    c_.stroke_rect(frame, kInk, 1.0);
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const KeyEntry& e = entries[i];
      const double mid = top + 3.0 + row_h * (static_cast<double>(i) + 0.5);
      const double x0 = left + 6.0, x1 = x0 + kSamplePx;
      const Box swatch{x0, mid - 0.35 * kKeyPx, x1, mid + 0.35 * kKeyPx};
      switch (e.style.kind) {
        case Style::Kind::band:
        case Style::Kind::boxes:
        case Style::Kind::image:
          if (e.shade && e.shade_in_front) {
            c_.hatch_rect(swatch, e.style.colour);
            c_.stroke_rect(swatch, e.style.colour, 1.0);
          } else {
            c_.fill_rect(swatch, density(e.style.colour, e.shade ? kShadeDensity : kBandDensity));
          }
          break;
        case Style::Kind::crosses:
          c_.marker(0.5 * (x0 + x1), mid, Marker::cross, 10.0, e.style.colour);
          break;
        case Style::Kind::lines:
        case Style::Kind::linespoints:
          c_.polyline({x0, x1}, {mid, mid}, e.style.colour, e.style.width_px, e.style.dash);
          if (e.style.kind == Style::Kind::linespoints) c_.marker(0.5 * (x0 + x1), mid, Marker::disc, 6.0, e.style.colour);
          break;
      }
      c_.text(x1 + 6.0, mid + 0.5 * Font::cap_height(kKeyPx), e.text, kKeyPx, kInk, Anchor::start);
    }
  }

  const Figure& f_;
  const PlotOptions& options_;
  Canvas& c_;
  double key_width_ = 0.0;
  std::vector<double> px_, py_, py_low_;  // a line in pixels
};

}  // namespace

std::string draw_figure(const Figure& figure, const PlotOptions& options) {
  auto canvas = options.format == PlotFormat::png ? make_raster_canvas(options.width_px, options.height_px)
                                                  : make_svg_canvas(options.width_px, options.height_px);
  FigureDrawer(figure, options, *canvas).draw();
  return canvas->finish();
}

}  // namespace pntfuse::runtime::report_detail
