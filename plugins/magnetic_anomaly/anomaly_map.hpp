#pragma once
// Magnetic anomaly map: ESRI ASCII grid reader/writer and interpolation (value and gradient).
// Grid: x = longitude (deg), y = latitude (deg), values in nT, rows stored north to south as in
// the file. Cell values sit at cell centres. NODATA cells are held as NaN.
#include <Eigen/Core>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace pntfuse::anomaly {

struct Grid {
  int ncols = 0;
  int nrows = 0;
  double x_ll_deg = 0.0;  // as in the header: lower-left corner or centre of the lower-left cell
  double y_ll_deg = 0.0;
  bool ll_is_center = false;  // xllcenter/yllcenter (true) or xllcorner/yllcorner (false)
  double cellsize_deg = 0.0;
  std::optional<double> nodata_value;
  std::vector<double> values_nT;  // nrows * ncols, row 0 = northernmost; NODATA as NaN

  double at(int row, int col) const { return values_nT[static_cast<std::size_t>(row) * ncols + col]; }
  double& at(int row, int col) { return values_nT[static_cast<std::size_t>(row) * ncols + col]; }
  // Centre of the westernmost column / southernmost row.
  double west_center_lon_deg() const { return ll_is_center ? x_ll_deg : x_ll_deg + 0.5 * cellsize_deg; }
  double south_center_lat_deg() const { return ll_is_center ? y_ll_deg : y_ll_deg + 0.5 * cellsize_deg; }
  double lon_of_col_deg(int col) const { return west_center_lon_deg() + col * cellsize_deg; }
  double lat_of_row_deg(int row) const { return south_center_lat_deg() + (nrows - 1 - row) * cellsize_deg; }
};

// Reads a grid; any malformed input throws pntfuse::ConfigError naming the file and line.
// Only regular files are read (a FIFO is refused); a header declaring more cells than the file
// can hold allocates no more than the file's size implies.
Grid read_esri_ascii(const std::filesystem::path& file);
// The same from the file's text in memory; `name` stands for the file in messages (fuzzing).
Grid parse_esri_ascii(const std::string& content, const std::string& name);
// Writes with round-trip precision (%.17g), to a temporary name then renamed into place.
// NaN cells need a nodata_value (std::invalid_argument otherwise).
void write_esri_ascii(const Grid& grid, const std::filesystem::path& file);

enum class Interpolation { bilinear, bicubic };

struct MapSample {
  double value_nT = 0.0;
  double d_dlat_nT_per_deg = 0.0;  // ∂value/∂latitude
  double d_dlon_nT_per_deg = 0.0;  // ∂value/∂longitude
};

// Bilinear: between cell centres, C0 (gradient of the cell's patch). Bicubic: Catmull-Rom
// (Keys 1981, a = −1/2) tensor product, C1, reproduces quadratics exactly; needs the 4×4 stencil,
// so it is defined from the second to the next-to-last cell centre. std::nullopt off the
// usable area or when any stencil cell is NODATA.
class Map {
 public:
  explicit Map(Grid grid, Interpolation method = Interpolation::bicubic);
  std::optional<MapSample> sample(double lat_deg, double lon_deg) const;
  const Grid& grid() const { return grid_; }
  Interpolation method() const { return method_; }

 private:
  Grid grid_;
  Interpolation method_;
};

}  // namespace pntfuse::anomaly
