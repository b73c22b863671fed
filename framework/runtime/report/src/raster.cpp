#include "glyphs.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

namespace pntfuse::runtime::report_detail {

namespace {

constexpr double kHugePx = 1e6;  // coordinates are clamped to ±this before rasterizing

double clamp_px(double v) { return std::clamp(v, -kHugePx, kHugePx); }

std::uint8_t red(Rgb c) { return static_cast<std::uint8_t>(c >> 16); }
std::uint8_t green(Rgb c) { return static_cast<std::uint8_t>(c >> 8); }
std::uint8_t blue(Rgb c) { return static_cast<std::uint8_t>(c); }

// The pixel and coverage buffers of the last canvas of this thread: the next figure reuses their
// memory instead of faulting in fresh pages.
struct RasterBuffers {
  std::vector<std::uint8_t> rgb, mask;
};
thread_local RasterBuffers spare_buffers;

class RasterCanvas final : public Canvas {
 public:
  RasterCanvas(int width_px, int height_px)
      : w_(width_px), h_(height_px), rgb_(std::move(spare_buffers.rgb)), mask_(std::move(spare_buffers.mask)) {
    const auto pixels = static_cast<std::size_t>(width_px) * static_cast<std::size_t>(height_px);
    rgb_.assign(3 * pixels, 255);
    mask_.assign(pixels, 0);
    unclip();
  }
  ~RasterCanvas() override {
    spare_buffers.rgb = std::move(rgb_);
    spare_buffers.mask = std::move(mask_);
  }
  RasterCanvas(const RasterCanvas&) = delete;
  RasterCanvas& operator=(const RasterCanvas&) = delete;

  void polyline(const std::vector<double>& x, const std::vector<double>& y, Rgb colour,
                double width_px, int dash) override {
    const DashPattern pattern = dash_pattern(dash, width_px);
    const double half = 0.5 * width_px;
    double phase = 0.0;  // arc length into the pattern
    bool have = false;
    double x0 = 0.0, y0 = 0.0;
    for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
      if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
        have = false;
        continue;
      }
      const double x1 = clamp_px(x[i]), y1 = clamp_px(y[i]);
      if (have) {
        if (pattern.on <= 0.0) {
          segment(x0, y0, x1, y1, half);
        } else {
          const double length = std::hypot(x1 - x0, y1 - y0);
          const double period = pattern.on + pattern.off;
          double s = 0.0;
          while (s < length) {
            const double in = std::fmod(phase + s, period);
            const double step = in < pattern.on ? pattern.on - in : period - in;
            const double e = std::min(length, s + step);
            if (in < pattern.on && length > 0.0) {
              const double a = s / length, b = e / length;
              segment(x0 + a * (x1 - x0), y0 + a * (y1 - y0), x0 + b * (x1 - x0),
                      y0 + b * (y1 - y0), half);
            }
            s = e;
          }
          phase = std::fmod(phase + length, period);
        }
      } else {
        segment(x1, y1, x1, y1, half);  // a lone point is a dot
      }
      x0 = x1, y0 = y1, have = true;
    }
    composite(colour);
  }

  void band(const std::vector<double>& x, const std::vector<double>& y_top,
            const std::vector<double>& y_bottom, Rgb colour) override {
    // Per pixel column the union of the band over the column, ends rounded to whole pixels so
    // that stacked bands sharing an edge neither overlap nor leave a seam.
    const int c0 = clip_.l, c1 = clip_.r;
    if (c1 <= c0) return;
    top_.assign(static_cast<std::size_t>(c1 - c0), INFINITY);
    bottom_.assign(static_cast<std::size_t>(c1 - c0), -INFINITY);
    const std::size_t n = std::min({x.size(), y_top.size(), y_bottom.size()});
    auto finite = [&](std::size_t i) {
      return std::isfinite(x[i]) && std::isfinite(y_top[i]) && std::isfinite(y_bottom[i]);
    };
    std::size_t prev = n;
    for (std::size_t i = 0; i < n; ++i) {
      if (!finite(i)) continue;
      if (prev == n) {
        prev = i;
        continue;
      }
      const double xa = clamp_px(x[prev]), xb = clamp_px(x[i]);
      const double ta = clamp_px(y_top[prev]), tb = clamp_px(y_top[i]);
      const double ba = clamp_px(y_bottom[prev]), bb = clamp_px(y_bottom[i]);
      const double lo = std::min(xa, xb), hi = std::max(xa, xb);
      const int first = std::max(c0, static_cast<int>(std::floor(lo)));
      const int last = std::min(c1 - 1, static_cast<int>(std::ceil(hi)) - 1);
      for (int c = first; c <= last; ++c) {
        const double u0 = std::clamp(static_cast<double>(c), lo, hi);
        const double u1 = std::clamp(static_cast<double>(c + 1), lo, hi);
        for (const double u : {u0, u1}) {
          const double f = hi > lo ? (u - xa) / (xb - xa) : 0.0;
          const double t = ta + f * (tb - ta), b = ba + f * (bb - ba);
          auto k = static_cast<std::size_t>(c - c0);
          top_[k] = std::min({top_[k], t, b});
          bottom_[k] = std::max({bottom_[k], t, b});
        }
      }
      prev = i;
    }
    for (int c = c0; c < c1; ++c) {
      const auto k = static_cast<std::size_t>(c - c0);
      if (!(bottom_[k] >= top_[k])) continue;
      const int r0 = std::max(clip_.t, static_cast<int>(std::lround(top_[k])));
      const int r1 = std::min(clip_.b, static_cast<int>(std::lround(bottom_[k])));
      for (int r = r0; r < r1; ++r) put(c, r, colour);
    }
  }

  void fill_rect(const Box& box, Rgb colour) override {
    const double l = std::max(box.left, static_cast<double>(clip_.l));
    const double r = std::min(box.right, static_cast<double>(clip_.r));
    const double t = std::max(box.top, static_cast<double>(clip_.t));
    const double b = std::min(box.bottom, static_cast<double>(clip_.b));
    if (!(r > l && b > t)) return;
    // Whole pixels inside are painted; the edge pixels blended by the share they cover.
    const int il = static_cast<int>(std::floor(l)), ir = static_cast<int>(std::ceil(r));
    const int it = static_cast<int>(std::floor(t)), ib = static_cast<int>(std::ceil(b));
    for (int py = it; py < ib; ++py) {
      const double cy = std::min(b, py + 1.0) - std::max(t, static_cast<double>(py));
      for (int px = il; px < ir; ++px) {
        const bool inner = px > il && px + 1 < ir;
        const double cx = inner ? 1.0 : std::min(r, px + 1.0) - std::max(l, static_cast<double>(px));
        const double coverage = cx * cy;
        if (coverage >= 0.998) put(px, py, colour);
        else blend(px, py, colour, static_cast<unsigned>(coverage * 255.0 + 0.5));
      }
    }
  }

  void stroke_rect(const Box& box, Rgb colour, double width_px) override {
    const double h = 0.5 * width_px;
    fill_rect({box.left - h, box.top - h, box.right + h, box.top + h}, colour);
    fill_rect({box.left - h, box.bottom - h, box.right + h, box.bottom + h}, colour);
    fill_rect({box.left - h, box.top + h, box.left + h, box.bottom - h}, colour);
    fill_rect({box.right - h, box.top + h, box.right + h, box.bottom - h}, colour);
  }

  void hatch_rect(const Box& box, Rgb colour) override {
    const int l = std::max(clip_.l, static_cast<int>(std::floor(box.left)));
    const int r = std::min(clip_.r, static_cast<int>(std::ceil(box.right)));
    const int t = std::max(clip_.t, static_cast<int>(std::floor(box.top)));
    const int b = std::min(clip_.b, static_cast<int>(std::ceil(box.bottom)));
    for (int py = t; py < b; ++py)
      for (int px = l; px < r; ++px)
        if (px % 8 < 2) blend(px, py, colour, 110);  // upright lines every 8 px: rows repeat
  }

  void marker(double x, double y, Marker kind, double size_px, Rgb colour) override {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    const double r = 0.5 * size_px;
    if (kind == Marker::disc) {
      segment(x, y, x, y, r);
    } else {
      segment(x - r, y - r, x + r, y + r, 1.0);
      segment(x - r, y + r, x + r, y - r, 1.0);
    }
    composite(colour);
  }

  void text(double x, double y, const std::string& utf8, double size_px, Rgb colour,
            Anchor anchor, double angle_deg) override {
    Font::Impl& f = font_.impl();
    const double width = anchor == Anchor::start ? 0.0 : font_.width(utf8, size_px);
    const double shift = anchor == Anchor::start ? 0.0 : anchor == Anchor::middle ? 0.5 * width : width;
    const double a = angle_deg * M_PI / 180.0;
    double pen_x = x - shift * std::cos(a), pen_y = y + shift * std::sin(a);
    const std::vector<std::uint32_t> codepoints = f.decode(utf8);
    for (const std::uint32_t c : codepoints) {
      const Glyph* g = nullptr;
      if (angle_deg == 0.0) {
        g = &f.glyph(c, size_px);
      } else {
        f.turned_glyph(c, size_px, angle_deg, turned_);
        g = &turned_;
      }
      const int gx = static_cast<int>(std::lround(pen_x)) + g->left;
      const int gy = static_cast<int>(std::lround(pen_y)) - g->top;
      for (int r = 0; r < g->rows; ++r)
        for (int k = 0; k < g->width; ++k) {
          const unsigned cov = g->coverage[static_cast<std::size_t>(r * g->width + k)];
          if (cov != 0) blend(gx + k, gy + r, colour, cov);
        }
      pen_x += g->advance_x;
      pen_y -= g->advance_y;
    }
  }

  void clip(const Box& box) override {
    clip_.l = std::clamp(static_cast<int>(std::floor(box.left)), 0, w_);
    clip_.r = std::clamp(static_cast<int>(std::ceil(box.right)), clip_.l, w_);
    clip_.t = std::clamp(static_cast<int>(std::floor(box.top)), 0, h_);
    clip_.b = std::clamp(static_cast<int>(std::ceil(box.bottom)), clip_.t, h_);
  }
  void unclip() override { clip_ = {0, 0, w_, h_}; }

  std::string finish() override { return encode_png(rgb_.data(), w_, h_); }

 private:
  struct IntBox {
    int l, t, r, b;  // [l, r) × [t, b)
  };

  void put(int px, int py, Rgb colour) {
    std::uint8_t* p = &rgb_[(static_cast<std::size_t>(py) * static_cast<std::size_t>(w_) +
                             static_cast<std::size_t>(px)) * 3];
    p[0] = red(colour), p[1] = green(colour), p[2] = blue(colour);
  }

  void blend(int px, int py, Rgb colour, unsigned alpha) {
    if (px < clip_.l || px >= clip_.r || py < clip_.t || py >= clip_.b || alpha == 0) return;
    std::uint8_t* p = &rgb_[(static_cast<std::size_t>(py) * static_cast<std::size_t>(w_) +
                             static_cast<std::size_t>(px)) * 3];
    const unsigned c[3] = {red(colour), green(colour), blue(colour)};
    for (int k = 0; k < 3; ++k)  // exact at alpha 0 and 255
      p[k] = static_cast<std::uint8_t>((p[k] * (255u - alpha) + c[k] * alpha + 127u) / 255u);
  }

  // Coverage of a segment `half` px around (x0, y0)-(x1, y1) with round ends, max-combined into
  // the mask (joints of a polyline are not blended twice).
  void segment(double x0, double y0, double x1, double y1, double half) {
    const double reach = half + 1.0;
    const int top = std::max(clip_.t, static_cast<int>(std::floor(std::min(y0, y1) - reach)));
    const int bottom = std::min(clip_.b - 1, static_cast<int>(std::ceil(std::max(y0, y1) + reach)));
    const int left = std::max(clip_.l, static_cast<int>(std::floor(std::min(x0, x1) - reach)));
    const int right = std::min(clip_.r - 1, static_cast<int>(std::ceil(std::max(x0, x1) + reach)));
    if (top > bottom || left > right) return;
    const double dx = x1 - x0, dy = y1 - y0, length2 = dx * dx + dy * dy;
    const double length = std::sqrt(length2);
    for (int py = top; py <= bottom; ++py) {
      const double cy = py + 0.5;
      int from = left, to = right;
      if (std::abs(dy) > 1e-9 * length && length > 0.0) {
        // Pixels of this row within reach of the infinite line through the segment.
        const double xc = x0 + (cy - y0) * dx / dy;
        const double span = reach * length / std::abs(dy);
        from = std::max(left, static_cast<int>(std::floor(xc - span)));
        to = std::min(right, static_cast<int>(std::ceil(xc + span)));
      }
      std::uint8_t* m = &mask_[static_cast<std::size_t>(py) * static_cast<std::size_t>(w_)];
      for (int px = from; px <= to; ++px) {
        const double cx = px + 0.5;
        double t = length2 > 0.0 ? ((cx - x0) * dx + (cy - y0) * dy) / length2 : 0.0;
        t = std::clamp(t, 0.0, 1.0);
        const double ex = cx - (x0 + t * dx), ey = cy - (y0 + t * dy);
        const double coverage = std::clamp(half + 0.5 - std::sqrt(ex * ex + ey * ey), 0.0, 1.0);
        const auto v = static_cast<std::uint8_t>(coverage * 255.0 + 0.5);
        if (v > m[px]) m[px] = v;
      }
      dirty_.l = std::min(dirty_.l, from);
      dirty_.r = std::max(dirty_.r, to + 1);
    }
    dirty_.t = std::min(dirty_.t, top);
    dirty_.b = std::max(dirty_.b, bottom + 1);
  }

  void composite(Rgb colour) {
    for (int py = dirty_.t; py < dirty_.b; ++py) {
      std::uint8_t* m = &mask_[static_cast<std::size_t>(py) * static_cast<std::size_t>(w_)];
      for (int px = dirty_.l; px < dirty_.r; ++px)
        if (m[px] != 0) {
          blend(px, py, colour, m[px]);
          m[px] = 0;
        }
    }
    dirty_ = {w_, h_, 0, 0};
  }

  int w_, h_;
  std::vector<std::uint8_t> rgb_, mask_;
  IntBox clip_{}, dirty_{w_, h_, 0, 0};
  std::vector<double> top_, bottom_;  // band() scratch, per column of the clip box
  Glyph turned_;
};

void put_u32(std::string& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out += static_cast<char>((v >> s) & 0xFFu);
}

std::uint32_t crc32(const char* data, std::size_t n) {  // of PNG chunks (ISO 3309)
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ static_cast<std::uint8_t>(data[i])) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void put_chunk(std::string& out, const char* type, const std::string& data) {
  put_u32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = out.size();
  out.append(type, 4);
  out += data;
  put_u32(out, crc32(out.data() + start, out.size() - start));
}

// A zlib stream (RFC 1950/1951) of one block with the fixed Huffman codes, whose only matches
// repeat the previous byte (distance 1): run-length coding, which is what rows filtered "Up"
// need (a figure is mostly uniform, and its filtered rows mostly runs of zeros). Runs are found
// eight bytes at a time.
class RunLengthDeflate {
 public:
  explicit RunLengthDeflate(std::string& out) : out_(out) {
    out_ += '\x78';  // deflate, 32 KiB window
    out_ += '\x01';  // no dictionary, fastest; (0x7801 % 31 == 0)
    put(1, 1);        // BFINAL
    put(1, 2);        // BTYPE 01: fixed Huffman codes
  }

  void write(const std::uint8_t* data, std::size_t n) {
    std::size_t i = 0;
    while (i < n) {
      if (has_last_) {
        const std::size_t run = run_of(data + i, n - i, last_);
        if (run >= 3) {
          std::size_t left = run;
          while (left >= 3) {
            std::size_t m = std::min<std::size_t>(left, 258);
            if (left > 258 && left - 258 < 3) m = left - 3;  // the last match needs 3 or more
            match(m);
            left -= m;
          }
          for (; left > 0; --left) literal(last_);
          i += run;
          continue;
        }
      }
      literal(data[i]);
      last_ = data[i];
      has_last_ = true;
      ++i;
    }
    adler(data, n);
  }

  void finish() {
    code(256);  // end of block
    if (bits_ > 0) out_ += static_cast<char>(acc_ & 0xFFu);
    acc_ = 0, bits_ = 0;
    put_u32(out_, (b_ << 16) | a_);
  }

 private:
  static std::size_t run_of(const std::uint8_t* p, std::size_t n, std::uint8_t v) {
    const std::uint64_t pattern = 0x0101010101010101ull * v;
    std::size_t k = 0;
    for (; k + 8 <= n; k += 8) {
      std::uint64_t word;
      std::memcpy(&word, p + k, 8);
      if (const std::uint64_t diff = word ^ pattern; diff != 0)
        return k + static_cast<std::size_t>(__builtin_ctzll(diff) / 8);  // little-endian
    }
    while (k < n && p[k] == v) ++k;
    return k;
  }

  void put(std::uint32_t value, int count) {  // LSB first
    acc_ |= static_cast<std::uint64_t>(value) << bits_;
    bits_ += count;
    while (bits_ >= 8) {
      out_ += static_cast<char>(acc_ & 0xFFu);
      acc_ >>= 8;
      bits_ -= 8;
    }
  }

  // A literal/length symbol in its fixed code (RFC 1951 3.2.6), bit-reversed once: Huffman codes
  // go out MSB first, everything else LSB first.
  struct Code {
    std::uint16_t bits;
    std::uint8_t length;
  };
  static const std::array<Code, 288>& fixed_codes() {
    static const std::array<Code, 288> table = [] {
      std::array<Code, 288> t{};
      for (std::uint32_t symbol = 0; symbol < 288; ++symbol) {
        const auto [value, length] = symbol < 144   ? std::pair{0x30 + symbol, 8}
                                     : symbol < 256 ? std::pair{0x190 + symbol - 144, 9}
                                     : symbol < 280 ? std::pair{symbol - 256, 7}
                                                    : std::pair{0xC0 + symbol - 280, 8};
        std::uint32_t reversed = 0;
        for (int k = 0; k < length; ++k) reversed |= ((value >> k) & 1u) << (length - 1 - k);
        t[symbol] = {static_cast<std::uint16_t>(reversed), static_cast<std::uint8_t>(length)};
      }
      return t;
    }();
    return table;
  }

  void code(std::uint32_t symbol) {
    const Code& c = codes_[symbol];
    put(c.bits, c.length);
  }

  void literal(std::uint8_t byte) { code(byte); }

  void match(std::size_t length) {  // 3..258, distance 1
    static const std::uint16_t base[] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                         31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
    static const std::uint8_t extra[] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                         2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
    int k = 28;
    while (base[k] > length) --k;
    code(257 + static_cast<std::uint32_t>(k));
    if (extra[k] > 0) put(static_cast<std::uint32_t>(length - base[k]), extra[k]);
    put(0, 5);  // distance code 0 (five zero bits, the same reversed): distance 1
  }

  void adler(const std::uint8_t* data, std::size_t n) {
    while (n > 0) {
      const std::size_t block = std::min<std::size_t>(n, 5552);  // no overflow before the modulo
      for (std::size_t k = 0; k < block; ++k) a_ += data[k], b_ += a_;
      a_ %= 65521u, b_ %= 65521u;
      data += block, n -= block;
    }
  }

  std::string& out_;
  const std::array<Code, 288>& codes_ = fixed_codes();
  std::uint64_t acc_ = 0;
  int bits_ = 0;
  std::uint8_t last_ = 0;
  bool has_last_ = false;
  std::uint32_t a_ = 1, b_ = 0;
};

}  // namespace

DashPattern dash_pattern(int dash, double width_px) {
  const double w = std::max(1.0, width_px);
  if (dash == 2) return {5.0 * w, 3.0 * w};
  if (dash == 3) return {1.5 * w, 2.5 * w};
  return {0.0, 0.0};
}

std::string encode_png(const std::uint8_t* rgb, int width_px, int height_px) {
  const auto w = static_cast<std::size_t>(width_px), h = static_cast<std::size_t>(height_px);
  const std::size_t stride = 3 * w;
  std::string idat;
  RunLengthDeflate deflate(idat);
  std::vector<std::uint8_t> row(stride + 1);
  row[0] = 2;  // filter "Up"
  for (std::size_t r = 0; r < h; ++r) {
    const std::uint8_t* cur = rgb + r * stride;
    if (r == 0) {
      std::memcpy(row.data() + 1, cur, stride);
    } else {
      const std::uint8_t* up = cur - stride;
      for (std::size_t k = 0; k < stride; ++k) row[1 + k] = static_cast<std::uint8_t>(cur[k] - up[k]);
    }
    deflate.write(row.data(), row.size());
  }
  deflate.finish();

  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string header;
  put_u32(header, static_cast<std::uint32_t>(w));
  put_u32(header, static_cast<std::uint32_t>(h));
  header += std::string("\x08\x02\x00\x00\x00", 5);  // 8 bits, RGB, deflate, filters, no interlace
  put_chunk(png, "IHDR", header);
  put_chunk(png, "IDAT", idat);
  put_chunk(png, "IEND", "");
  return png;
}

std::unique_ptr<Canvas> make_raster_canvas(int width_px, int height_px) {
  return std::make_unique<RasterCanvas>(width_px, height_px);
}

}  // namespace pntfuse::runtime::report_detail
