#include "canvas.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pntfuse::runtime::report_detail {

namespace {

constexpr double kHugePx = 1e5;  // coordinates are clamped to ±this

std::string colour_attr(Rgb c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%06x", static_cast<unsigned>(c & 0xFFFFFFu));
  return buf;
}

void put_number(std::string& out, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", std::clamp(v, -kHugePx, kHugePx));
  out += buf;
}

std::string number(double v) {
  std::string s;
  put_number(s, v);
  return s;
}

std::string escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

std::string dash_array(int dash, double width_px) {
  const DashPattern p = dash_pattern(dash, width_px);
  return p.on > 0.0 ? " stroke-dasharray=\"" + number(p.on) + " " + number(p.off) + "\"" : "";
}

class SvgCanvas final : public Canvas {
 public:
  SvgCanvas(int width_px, int height_px) {
    out_ = "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" +
           std::to_string(width_px) + "\" height=\"" + std::to_string(height_px) +
           "\" viewBox=\"0 0 " + std::to_string(width_px) + " " + std::to_string(height_px) +
           "\" font-family=\"DejaVu Sans, sans-serif\">\n"
           "<defs><pattern id=\"hatch\" width=\"8\" height=\"8\" patternUnits=\"userSpaceOnUse\" "
           "><rect width=\"2\" height=\"8\" fill=\"#000000\"/>"
           "</pattern></defs>\n<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  }

  void polyline(const std::vector<double>& x, const std::vector<double>& y, Rgb colour,
                double width_px, int dash) override {
    const std::string head = "<polyline fill=\"none\" stroke=\"" + colour_attr(colour) +
                             "\" stroke-width=\"" + number(width_px) + "\" stroke-linejoin=\"round\"" +
                             dash_array(dash, width_px) + " points=\"";
    bool open = false;
    for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
      if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
        if (open) out_ += "\"/>\n";
        open = false;
        continue;
      }
      out_ += open ? " " : head;
      put_number(out_, x[i]);
      out_ += ',';
      put_number(out_, y[i]);
      open = true;
    }
    if (open) out_ += "\"/>\n";
  }

  void band(const std::vector<double>& x, const std::vector<double>& y_top,
            const std::vector<double>& y_bottom, Rgb colour) override {
    std::vector<std::size_t> kept;
    for (std::size_t i = 0; i < std::min({x.size(), y_top.size(), y_bottom.size()}); ++i)
      if (std::isfinite(x[i]) && std::isfinite(y_top[i]) && std::isfinite(y_bottom[i]))
        kept.push_back(i);
    if (kept.size() < 2) return;
    out_ += "<polygon stroke=\"none\" fill=\"" + colour_attr(colour) + "\" points=\"";
    for (const std::size_t i : kept) {
      put_number(out_, x[i]);
      out_ += ',';
      put_number(out_, y_top[i]);
      out_ += ' ';
    }
    for (auto it = kept.rbegin(); it != kept.rend(); ++it) {
      put_number(out_, x[*it]);
      out_ += ',';
      put_number(out_, y_bottom[*it]);
      out_ += ' ';
    }
    out_ += "\"/>\n";
  }

  void fill_rect(const Box& box, Rgb colour) override {
    out_ += "<rect" + geometry(box) + " fill=\"" + colour_attr(colour) + "\"/>\n";
  }

  void stroke_rect(const Box& box, Rgb colour, double width_px) override {
    out_ += "<rect" + geometry(box) + " fill=\"none\" stroke=\"" + colour_attr(colour) +
            "\" stroke-width=\"" + number(width_px) + "\"/>\n";
  }

  void hatch_rect(const Box& box, Rgb colour) override {
    (void)colour;  // the pattern's own colour, at the opacity of the raster canvas' hatching
    out_ += "<rect" + geometry(box) + " fill=\"url(#hatch)\" fill-opacity=\"0.43\"/>\n";
  }

  void marker(double x, double y, Marker kind, double size_px, Rgb colour) override {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    const double r = 0.5 * size_px;
    if (kind == Marker::disc) {
      out_ += "<circle cx=\"" + number(x) + "\" cy=\"" + number(y) + "\" r=\"" + number(r) +
              "\" fill=\"" + colour_attr(colour) + "\"/>\n";
    } else {
      out_ += "<path stroke=\"" + colour_attr(colour) + "\" stroke-width=\"2\" d=\"M" +
              number(x - r) + "," + number(y - r) + "L" + number(x + r) + "," + number(y + r) +
              "M" + number(x - r) + "," + number(y + r) + "L" + number(x + r) + "," +
              number(y - r) + "\"/>\n";
    }
  }

  void text(double x, double y, const std::string& utf8, double size_px, Rgb colour,
            Anchor anchor, double angle_deg) override {
    const char* anchors[] = {"start", "middle", "end"};
    out_ += "<text x=\"" + number(x) + "\" y=\"" + number(y) + "\" font-size=\"" + number(size_px) +
            "\" fill=\"" + colour_attr(colour) + "\" text-anchor=\"" +
            anchors[static_cast<int>(anchor)] + "\"";
    if (angle_deg != 0.0)
      out_ += " transform=\"rotate(" + number(-angle_deg) + " " + number(x) + " " + number(y) + ")\"";
    out_ += ">" + escaped(utf8) + "</text>\n";
  }

  void clip(const Box& box) override {
    unclip();
    const std::string id = "clip" + std::to_string(clips_++);
    out_ += "<clipPath id=\"" + id + "\"><rect" + geometry(box) + "/></clipPath>\n<g clip-path=\"url(#" +
            id + ")\">\n";
    clipped_ = true;
  }

  void unclip() override {
    if (clipped_) out_ += "</g>\n";
    clipped_ = false;
  }

  std::string finish() override {
    unclip();
    return out_ + "</svg>\n";
  }

 private:
  static std::string geometry(const Box& box) {
    return " x=\"" + number(box.left) + "\" y=\"" + number(box.top) + "\" width=\"" +
           number(std::max(0.0, box.width())) + "\" height=\"" + number(std::max(0.0, box.height())) + "\"";
  }

  std::string out_;
  int clips_ = 0;
  bool clipped_ = false;
};

}  // namespace

std::unique_ptr<Canvas> make_svg_canvas(int width_px, int height_px) {
  return std::make_unique<SvgCanvas>(width_px, height_px);
}

}  // namespace pntfuse::runtime::report_detail
