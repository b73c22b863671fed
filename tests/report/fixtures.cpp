#include "fixtures.hpp"

#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace report_test {

TempDir::TempDir() {
  std::string tmpl = (fs::temp_directory_path() / "pntfuse-report-test-XXXXXX").string();
  if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = tmpl;
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

const std::vector<std::string>& pinson15_states() {
  static const std::vector<std::string> names = {
      "pos_n",        "pos_e",        "pos_d",        "vel_n",       "vel_e",
      "vel_d",        "tilt_n",       "tilt_e",       "tilt_d",      "accel_bias_x",
      "accel_bias_y", "accel_bias_z", "gyro_bias_x",  "gyro_bias_y", "gyro_bias_z"};
  return names;
}

double fixture_sigma(const FixtureOptions& o, const std::string& state, double t_s) {
  // Position grows linearly once GPS stops; velocity with a Schuler-like ripple; the rest
  // decays towards a floor. Magnitudes are those of a navigation-grade INS (SI units).
  const double outage_s = std::max(0.0, t_s - o.gps_off_from_s);
  double s = 1.0;
  if (state.rfind("ins.pos_", 0) == 0) s = 3.0 + 0.05 * outage_s + (state == "ins.pos_d" ? 1.0 : 0.0);
  else if (state.rfind("ins.vel_", 0) == 0) s = 0.02 + 1e-4 * outage_s * (1.2 + std::sin(t_s / 200.0));
  else if (state.rfind("ins.tilt_", 0) == 0) s = 2e-4 * std::exp(-t_s / 900.0) + 2e-5;
  else if (state.rfind("ins.accel_bias_", 0) == 0) s = 2.45e-4 * (0.6 + 0.4 * std::exp(-t_s / 600.0));
  else if (state.rfind("ins.gyro_bias_", 0) == 0) s = 1.45e-8 * (0.7 + 0.3 * std::exp(-t_s / 600.0));
  else if (state == "map_bias.value") s = 10.0 * (0.5 + 0.5 * std::exp(-t_s / 300.0));
  return s * o.scale;
}

void write_text(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

namespace {

std::string g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// Deterministic pseudo-random error in [-1, 1].
double noise(std::size_t run, std::size_t row, std::size_t state) {
  std::uint64_t x = (run + 1) * 0x9E3779B97F4A7C15ull ^ (row + 7) * 0xBF58476D1CE4E5B9ull ^
                    (state + 3) * 0x94D049BB133111EBull;
  x ^= x >> 31;
  x *= 0xD6E8FEB86659FD93ull;
  x ^= x >> 32;
  return static_cast<double>(x % 2000001) / 1000000.0 - 1.0;
}

}  // namespace

void write_run(const fs::path& dir, const FixtureOptions& o) {
  std::vector<std::string> states;
  for (const auto& s : pinson15_states()) states.push_back("ins." + s);
  if (o.map_bias) states.push_back("map_bias.value");

  std::string cov = "t";
  for (const auto& s : states) cov += "," + s;
  cov += "\n";
  for (std::size_t r = 0; r < o.rows; ++r) {
    const double t = r * o.dt_s;
    cov += g(t);
    for (const auto& s : states) cov += "," + g(fixture_sigma(o, s, t));
    cov += "\n";
  }
  write_text(dir / "covariance.csv", cov);

  if (o.monte_carlo) {
    std::string mc = "t";
    for (const auto& s : states) mc += "," + s + ".mean," + s + ".std," + s + ".sigma";
    mc += "\n";
    for (std::size_t r = 0; r < o.rows; ++r) {
      const double t = r * o.dt_s;
      mc += g(t);
      for (std::size_t k = 0; k < states.size(); ++k) {
        const double sigma = fixture_sigma(o, states[k], t);
        mc += "," + g(0.05 * sigma * noise(999, r, k)) + "," + g(sigma * 1.03) + "," + g(sigma);
      }
      mc += "\n";
    }
    write_text(dir / "monte_carlo.csv", mc);
    for (std::size_t run = 0; run < o.saved_runs; ++run) {
      std::string csv = "t";
      for (const auto& s : states) csv += "," + s;
      csv += "\n";
      for (std::size_t r = 0; r < o.rows; ++r) {
        const double t = r * o.dt_s;
        csv += g(t);
        for (std::size_t k = 0; k < states.size(); ++k)
          csv += "," + g(2.0 * fixture_sigma(o, states[k], t) * noise(run, r / 20, k));
        csv += "\n";
      }
      char name[32];
      std::snprintf(name, sizeof name, "run_%04zu.csv", run);
      write_text(dir / "runs" / name, csv);
    }
  }

  if (o.error_budget) {
    // Three sources splitting each variance 60/30/10 % in the final state.
    const std::vector<std::pair<std::string, double>> sources = {
        {"ins.velocity_random_walk", 0.6}, {"ins.initial_tilt", 0.3}, {"gps.noise", 0.1}};
    std::string budget = "source,state,final_variance,final_share,peak_variance,peak_share\n";
    for (const auto& [source, share] : sources) {
      std::string csv = "t";
      for (const auto& s : states) csv += "," + s;
      csv += "\n";
      for (std::size_t r = 0; r < o.rows; ++r) {
        const double t = r * o.dt_s;
        // Shares move linearly from equal thirds at t=0 to the final split.
        const double f = o.rows > 1 ? static_cast<double>(r) / (o.rows - 1) : 1.0;
        const double w = (1.0 - f) / 3.0 + f * share;
        csv += g(t);
        for (const auto& s : states) csv += "," + g(std::sqrt(w) * fixture_sigma(o, s, t));
        csv += "\n";
      }
      write_text(dir / "error_budget" / (source + ".csv"), csv);
      for (const auto& s : states) {
        const double v = std::pow(fixture_sigma(o, s, (o.rows - 1) * o.dt_s), 2);
        budget += source + "," + s + "," + g(share * v) + "," + g(share) + "," + g(share * v) +
                  "," + g(share) + "\n";
      }
    }
    write_text(dir / "error_budget.csv", budget);
  }

  const double t_end = (o.rows - 1) * o.dt_s;
  std::ostringstream json;
  // The layout pntfuse's run modes write (see a real summary.json).
  json << "{\n  \"name\": \"" << o.name << "\",\n  \"mode\": \""
       << (o.monte_carlo ? "monte_carlo" : "covariance") << "\",\n"
       << "  \"epochs\": " << o.rows << ",\n  \"wall_time_s\": 0.25,\n"
       << "  \"plugins\": [{\"label\": \"ins\", \"plugin\": \"pinson15_ned\", "
          "\"version\": \"1.0.0\"}],\n"
       << "  \"sensors\": [\n"
       << "    {\"label\": \"gps\", \"plugin\": \"position\", \"interval\": 1, "
          "\"active\": [{\"from\": 0, \"to\": " << g(o.gps_off_from_s) << "}],\n"
       << "     \"config\": {\"plugin\": \"position\", \"sigma\": [10, 10, 10]}, "
          "\"updates\": " << static_cast<long>(o.gps_off_from_s) + 1 << ", \"skipped\": 0},\n"
       << "    {\"label\": \"baro\", \"plugin\": \"altitude\", \"interval\": 1, "
          "\"active\": [], \"config\": {\"sigma\": 1.5}, \"updates\": " << o.rows << "}\n"
       << "  ],\n"
       << "  \"outages\": [{\"label\": \"gps\", \"active\": [{\"from\": 0, \"to\": "
       << g(o.gps_off_from_s) << "}]}],\n"
       << "  \"state_blocks\": [{\"label\": \"ins\", \"plugin\": \"pinson15_ned\", "
          "\"config\": {\"imu\": \"hg9900\"},\n"
       << "     \"imu\": {\"gyro_random_walk_sigma\": [5.817764173314431e-07, "
          "5.817764173314431e-07, 5.817764173314431e-07], \"gyro_bias_sigma\": 1.454441043328608e-08, "
          "\"accel_bias_sigma\": 0.00024516625, \"accel_random_walk_sigma\": 0.000196133}}],\n"
       << "  \"updates\": {\"gps\": " << static_cast<long>(o.gps_off_from_s) + 1
       << ", \"baro\": " << o.rows << "},\n"
       << "  \"final_sigma\": {\"ins.pos_n\": " << g(fixture_sigma(o, "ins.pos_n", t_end))
       << "}\n}\n";
  write_text(dir / "summary.json", json.str());
}

namespace {

std::uint32_t be32(const std::string& b, std::size_t at) {
  const auto* p = reinterpret_cast<const unsigned char*>(b.data() + at);
  return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 |
         std::uint32_t(p[3]);
}

}  // namespace

std::uint32_t PngImage::at(std::uint32_t x, std::uint32_t y) const {
  const std::uint8_t* p = &rgb[(static_cast<std::size_t>(y) * width + x) * 3];
  return std::uint32_t(p[0]) << 16 | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]);
}

PngImage decode_png(const std::string& b) {
  PngImage image;
  if (b.size() < 8 || b.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) != 0) {
    image.error = "no PNG signature";
    return image;
  }
  std::string idat;
  bool end = false;
  for (std::size_t pos = 8; !end; ) {
    if (pos + 12 > b.size()) {
      image.error = "truncated before IEND";
      return image;
    }
    const std::uint32_t length = be32(b, pos);
    if (pos + 12 + length > b.size()) {
      image.error = "truncated chunk";
      return image;
    }
    const std::string type = b.substr(pos + 4, 4);
    const auto crc = crc32(0L, reinterpret_cast<const Bytef*>(b.data() + pos + 4), length + 4);
    if (crc != be32(b, pos + 8 + length)) {
      image.error = "bad CRC of " + type;
      return image;
    }
    if (type == "IHDR") {
      image.width = be32(b, pos + 8);
      image.height = be32(b, pos + 12);
      if (b.compare(pos + 16, 5, std::string("\x08\x02\x00\x00\x00", 5)) != 0) {
        image.error = "not 8-bit RGB without interlace";
        return image;
      }
    } else if (type == "IDAT") {
      idat += b.substr(pos + 8, length);
    } else if (type == "IEND") {
      end = true;
    }
    pos += 12 + length;
  }
  const std::size_t stride = 3 * static_cast<std::size_t>(image.width);
  std::vector<std::uint8_t> raw((stride + 1) * image.height);
  uLongf raw_size = static_cast<uLongf>(raw.size());
  if (uncompress(raw.data(), &raw_size, reinterpret_cast<const Bytef*>(idat.data()),
                 static_cast<uLong>(idat.size())) != Z_OK || raw_size != raw.size()) {
    image.error = "IDAT does not inflate to the image's size";
    return image;
  }
  image.rgb.assign(stride * image.height, 0);
  for (std::size_t r = 0; r < image.height; ++r) {
    const std::uint8_t filter = raw[r * (stride + 1)];
    const std::uint8_t* in = &raw[r * (stride + 1) + 1];
    std::uint8_t* out = &image.rgb[r * stride];
    const std::uint8_t* up = r > 0 ? out - stride : nullptr;
    if (filter > 4) {
      image.error = "filter type " + std::to_string(filter) + " in row " + std::to_string(r);
      return image;
    }
    for (std::size_t k = 0; k < stride; ++k) {
      const int a = k >= 3 ? out[k - 3] : 0, u = up ? up[k] : 0, c = (up && k >= 3) ? up[k - 3] : 0;
      int predicted = 0;
      if (filter == 1) predicted = a;
      else if (filter == 2) predicted = u;
      else if (filter == 3) predicted = (a + u) / 2;
      else if (filter == 4) {
        const int p = a + u - c, pa = std::abs(p - a), pb = std::abs(p - u), pc = std::abs(p - c);
        predicted = pa <= pb && pa <= pc ? a : pb <= pc ? u : c;
      }
      out[k] = static_cast<std::uint8_t>(in[k] + predicted);
    }
  }
  return image;
}

PngInfo png_info(const fs::path& file) {
  PngInfo info;
  const std::string b = read_text(file);
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (b.size() < 33) return info;
  info.signature_ok = std::equal(sig, sig + 8, reinterpret_cast<const unsigned char*>(b.data()));
  std::size_t pos = 8;
  while (pos + 8 <= b.size()) {
    const std::uint32_t len = be32(b, pos);
    const std::string type = b.substr(pos + 4, 4);
    if (pos + 12 + len > b.size()) break;
    if (type == "IHDR" && len >= 8) {
      info.width = be32(b, pos + 8);
      info.height = be32(b, pos + 12);
    } else if (type == "IDAT") {
      info.idat_bytes += len;
    } else if (type == "IEND") {
      info.iend = true;
      break;
    }
    pos += 12 + len;
  }
  const PngImage image = decode_png(b);
  if (image.error.empty() && !image.rgb.empty()) {
    std::size_t inked = 0;
    for (std::size_t i = 0; i < image.rgb.size(); i += 3)
      inked += image.rgb[i] != 255 || image.rgb[i + 1] != 255 || image.rgb[i + 2] != 255;
    info.ink = static_cast<double>(inked) / static_cast<double>(image.rgb.size() / 3);
  }
  return info;
}

bool xml_well_formed(const std::string& text, std::string* why) {
  std::vector<std::string> stack;
  bool root_seen = false;
  std::size_t pos = 0;
  auto fail = [&](const std::string& m) {
    if (why) *why = m + " at offset " + std::to_string(pos);
    return false;
  };
  while ((pos = text.find('<', pos)) != std::string::npos) {
    if (text.compare(pos, 4, "<!--") == 0) {
      pos = text.find("-->", pos);
      if (pos == std::string::npos) return fail("unterminated comment");
      continue;
    }
    if (text.compare(pos, 9, "<![CDATA[") == 0) {
      pos = text.find("]]>", pos);
      if (pos == std::string::npos) return fail("unterminated CDATA");
      continue;
    }
    const std::size_t end = text.find('>', pos);
    if (end == std::string::npos) return fail("unterminated tag");
    const std::string tag = text.substr(pos + 1, end - pos - 1);
    pos = end + 1;
    if (tag.empty()) return fail("empty tag");
    if (tag[0] == '?' || tag[0] == '!') continue;
    if (tag[0] == '/') {
      const std::string name = tag.substr(1, tag.find_first_of(" \t\n") - 1);
      if (stack.empty() || stack.back() != name) return fail("mismatched </" + name + ">");
      stack.pop_back();
      continue;
    }
    const std::string name = tag.substr(0, tag.find_first_of(" \t\n/"));
    if (stack.empty()) {
      if (root_seen) return fail("second root element <" + name + ">");
      root_seen = true;
    }
    if (tag.back() != '/') stack.push_back(name);
  }
  if (!stack.empty()) return fail("unclosed <" + stack.back() + ">");
  if (!root_seen) return fail("no root element");
  return true;
}

}  // namespace report_test
