#pragma once
// Synthetic pntfuse output directories (file layout of docs/cli.md "Outputs") and image-file
// checks for the tests.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace report_test {

namespace fs = std::filesystem;

// A fresh empty directory under the system temp dir, removed by the destructor.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

struct FixtureOptions {
  std::string name = "fixture-nav";
  std::size_t rows = 601;     // epochs at dt
  double dt_s = 1.0;
  double scale = 1.0;         // multiplies every sigma
  bool map_bias = true;       // add a FOGM block "map_bias" (state `value`)
  double gps_off_from_s = 300.0;  // GPS active [0, gps_off_from_s]
  bool monte_carlo = false;   // also monte_carlo.csv and runs/
  std::size_t saved_runs = 5;
  bool error_budget = false;  // error_budget.csv and error_budget/<source>.csv
};

// Pinson-15 state names in the order of docs/models/pinson15.md "States".
const std::vector<std::string>& pinson15_states();

// 1-sigma of `<label>.<state>` at time t in the fixture (SI units).
double fixture_sigma(const FixtureOptions& o, const std::string& state, double t_s);

void write_run(const fs::path& dir, const FixtureOptions& options);
void write_text(const fs::path& file, const std::string& text);
std::string read_text(const fs::path& file);

// An 8-bit RGB PNG decoded by code of its own: chunk CRCs checked with zlib's crc32, IDAT
// inflated by zlib, any of the five filters undone (RFC 2083) — independent of the encoder.
struct PngImage {
  std::string error;  // empty when decoded
  std::uint32_t width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, 3 bytes per pixel
  std::uint32_t at(std::uint32_t x, std::uint32_t y) const;  // 0xRRGGBB
};
PngImage decode_png(const std::string& bytes);

struct PngInfo {
  bool signature_ok = false;
  std::uint32_t width = 0, height = 0;
  std::size_t idat_bytes = 0;
  bool iend = false;
  double ink = 0.0;  // share of the pixels that are not white (0 when it does not decode)
};
PngInfo png_info(const fs::path& file);

// Minimal XML well-formedness (balanced, properly nested tags; comments, PIs, doctype skipped).
bool xml_well_formed(const std::string& text, std::string* why = nullptr);

}  // namespace report_test
