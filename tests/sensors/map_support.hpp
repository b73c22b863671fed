#pragma once
// A smooth synthetic magnetic anomaly map around 45°N 75°W and references on it, shared by the
// sensor tests and the hot-path allocation test.
#include "anomaly_map.hpp"
#include "test_support.hpp"

#include <pntfuse/earth.hpp>

#include <cmath>

namespace pntfuse::test {

// A smooth synthetic map (value in nT) around 45°N 75°W written to a scratch file.
inline std::filesystem::path write_smooth_map(const ScratchDir& dir, double gn_nT_per_m = 0.0, double ge_nT_per_m = 0.0) {
  anomaly::Grid g;
  g.ncols = 120;
  g.nrows = 100;
  g.cellsize_deg = 0.002;
  g.ll_is_center = true;
  g.x_ll_deg = -75.12;
  g.y_ll_deg = 44.9;
  g.nodata_value = -99999.0;
  g.values_nT.resize(static_cast<std::size_t>(g.ncols) * g.nrows);
  const double lat0 = 45.0 * M_PI / 180.0;
  const double m_per_deg_n = (earth::meridian_radius_m(lat0) + 300.0) * M_PI / 180.0;
  const double m_per_deg_e = (earth::transverse_radius_m(lat0) + 300.0) * std::cos(lat0) * M_PI / 180.0;
  for (int r = 0; r < g.nrows; ++r)
    for (int c = 0; c < g.ncols; ++c) {
      const double n_m = (g.lat_of_row_deg(r) - 45.0) * m_per_deg_n, e_m = (g.lon_of_col_deg(c) + 75.0) * m_per_deg_e;
      g.at(r, c) = gn_nT_per_m * n_m + ge_nT_per_m * e_m +
                   (gn_nT_per_m == 0.0 && ge_nT_per_m == 0.0
                        ? 300.0 * std::sin(n_m / 3000.0) * std::cos(e_m / 4500.0) + 80.0 * std::sin(e_m / 1700.0)
                        : 0.0);
    }
  g.at(10, 10) = std::nan("");  // one NODATA cell (row 10 counted from the north)
  const std::filesystem::path file = dir / "smooth.asc";
  anomaly::write_esri_ascii(g, file);
  return file;
}

inline NavSolution on_map_reference(std::mt19937_64& rng) {
  NavSolution s = random_reference(rng);
  s.lat_rad = uniform(rng, 44.96, 45.04) * M_PI / 180.0;
  s.lon_rad = uniform(rng, -75.06, -74.94) * M_PI / 180.0;
  s.alt_m = 300.0;
  return s;
}

}  // namespace pntfuse::test
