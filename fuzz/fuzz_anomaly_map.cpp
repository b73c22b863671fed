// Fuzz target: the ESRI ASCII grid reader of the magnetic anomaly map, from the file's text,
// then bilinear and bicubic samples at the grid's centre and corner. Bad input must be a
// ConfigError.
#include "anomaly_map.hpp"

#include <pntfuse/config.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    pntfuse::anomaly::Grid grid = pntfuse::anomaly::parse_esri_ascii(text, "fuzz.asc");
    const double lat = grid.south_center_lat_deg() + 0.5 * (grid.nrows - 1) * grid.cellsize_deg;
    const double lon = grid.west_center_lon_deg() + 0.5 * (grid.ncols - 1) * grid.cellsize_deg;
    for (const auto method : {pntfuse::anomaly::Interpolation::bilinear, pntfuse::anomaly::Interpolation::bicubic}) {
      const pntfuse::anomaly::Map map(grid, method);
      map.sample(lat, lon);
      map.sample(grid.south_center_lat_deg(), grid.west_center_lon_deg());
    }
  } catch (const pntfuse::ConfigError&) {
  }
  return 0;
}
