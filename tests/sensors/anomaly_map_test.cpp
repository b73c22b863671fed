// Anomaly map library: ESRI ASCII round trip, malformed input with line numbers, interpolation
// exactness and gradients, NODATA/off-map, the MagNav.jl reference map.
#include "anomaly_map.hpp"
#include "test_support.hpp"

#include <pntfuse/config.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

namespace pntfuse::anomaly {
namespace {

using test::ScratchDir;
using test::uniform;
using test::write_text;

Grid make_grid(bool center, int ncols, int nrows, double cell, const std::function<double(double, double)>& f) {
  Grid g;
  g.ncols = ncols;
  g.nrows = nrows;
  g.cellsize_deg = cell;
  g.ll_is_center = center;
  g.x_ll_deg = -76.37;
  g.y_ll_deg = 44.81;
  g.values_nT.resize(static_cast<std::size_t>(ncols) * nrows);
  for (int r = 0; r < nrows; ++r)
    for (int c = 0; c < ncols; ++c) g.at(r, c) = f(g.lat_of_row_deg(r), g.lon_of_col_deg(c));
  return g;
}

TEST(AnomalyMap, RoundTripCornerAndCenter) {
  ScratchDir dir;
  std::mt19937_64 rng(1);
  for (const bool center : {false, true}) {
    Grid g = make_grid(center, 17, 9, 0.0025, [&](double, double) { return uniform(rng, -900, 1200); });
    g.nodata_value = -99999.0;
    g.at(3, 4) = std::nan("");
    g.at(0, 16) = std::nan("");
    const auto file = dir / (center ? "center.asc" : "corner.asc");
    write_esri_ascii(g, file);
    const Grid r = read_esri_ascii(file);
    EXPECT_EQ(r.ncols, g.ncols);
    EXPECT_EQ(r.nrows, g.nrows);
    EXPECT_EQ(r.ll_is_center, center);
    EXPECT_EQ(r.x_ll_deg, g.x_ll_deg);
    EXPECT_EQ(r.y_ll_deg, g.y_ll_deg);
    EXPECT_EQ(r.cellsize_deg, g.cellsize_deg);
    ASSERT_TRUE(r.nodata_value);
    EXPECT_EQ(*r.nodata_value, -99999.0);
    ASSERT_EQ(r.values_nT.size(), g.values_nT.size());
    for (std::size_t i = 0; i < g.values_nT.size(); ++i) {
      if (std::isnan(g.values_nT[i]))
        EXPECT_TRUE(std::isnan(r.values_nT[i])) << i;
      else
        EXPECT_EQ(r.values_nT[i], g.values_nT[i]) << i;
    }
    // The corner convention puts the first cell centre half a cell in.
    EXPECT_DOUBLE_EQ(r.west_center_lon_deg(), center ? -76.37 : -76.37 + 0.00125);
    EXPECT_DOUBLE_EQ(r.lat_of_row_deg(r.nrows - 1), center ? 44.81 : 44.81 + 0.00125);
    EXPECT_DOUBLE_EQ(r.lat_of_row_deg(0), r.lat_of_row_deg(r.nrows - 1) + 8 * 0.0025);
  }
}

TEST(AnomalyMap, HeaderKeysAreCaseInsensitiveAndRowsNorthToSouth) {
  ScratchDir dir;
  const auto file = write_text(dir / "m.asc",
                               "NCOLS 3\nNRows 2\nXLLCENTER 10\nyllCenter 20\nCellSize 0.5\nNODATA_VALUE -1\n"
                               "1 2 3\n4 -1 6\n");
  const Grid g = read_esri_ascii(file);
  EXPECT_EQ(g.at(0, 0), 1.0);   // north-west
  EXPECT_EQ(g.at(1, 2), 6.0);   // south-east
  EXPECT_TRUE(std::isnan(g.at(1, 1)));
  EXPECT_EQ(g.lat_of_row_deg(0), 20.5);
  EXPECT_EQ(g.lon_of_col_deg(2), 11.0);
}

// Returns "line|key" of the ConfigError for a malformed file.
std::string error_of(const std::string& text) {
  ScratchDir dir;
  const auto file = write_text(dir / "bad.asc", text);
  try {
    read_esri_ascii(file);
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().rfind(file.string() + ":", 0), 0u) << e.what();
    const std::string rest = e.where().substr(file.string().size() + 1);
    return rest.substr(0, rest.find(':')) + "|" + e.key();
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return "";
}

TEST(AnomalyMap, MalformedInputNamesLineAndKey) {
  const std::string ok_header = "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n";
  EXPECT_EQ(error_of("ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\n1 2 3\n4 5 6\n"), "5|cellsize");   // missing key
  EXPECT_EQ(error_of("ncols 3\nnrows 2\nxllcorner abc\nyllcorner 0\ncellsize 1\n1 2 3\n"), "3|xllcorner");
  EXPECT_EQ(error_of("ncols 3.5\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n"), "1|ncols");
  EXPECT_EQ(error_of("ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize -1\n1 2 3\n"), "5|cellsize");
  EXPECT_EQ(error_of("ncols 3\nnrows 2\nxllcorner 0\nyllcenter 0\ncellsize 1\n1 2 3\n4 5 6\n"), "3|xllcorner");
  EXPECT_EQ(error_of("ncols 3\nnrows 2\ncolour 0\n"), "3|colour");
  EXPECT_EQ(error_of(ok_header + "1 2 3\n"), "6|nrows");                       // too few values (rows)
  EXPECT_EQ(error_of(ok_header + "1 2 3\n4 5\n"), "7|row 2");                   // wrong row length
  EXPECT_EQ(error_of(ok_header + "1 2 3 4\n4 5 6\n"), "6|row 1");
  EXPECT_EQ(error_of(ok_header + "1 2 3\n4 x5 6\n"), "7|row 2");                // non-numeric cell
  EXPECT_EQ(error_of(ok_header + "1 2 3\n4 5 6\n7 8 9\n"), "8|nrows");          // too many rows
  EXPECT_EQ(error_of(ok_header), "5|nrows");                                    // no data at all
  EXPECT_EQ(error_of(ok_header + "1 nan 3\n4 5 6\n"), "6|row 1");               // NaN is not a value
  EXPECT_EQ(error_of("ncols 100000\nnrows 100000\nxllcorner 0\nyllcorner 0\ncellsize 1\n1\n"), "1|ncols");
}

TEST(AnomalyMap, ErrorMessageHasColumnOfBadCell) {
  ScratchDir dir;
  const auto file = write_text(dir / "bad.asc", "ncols 3\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 zz\n");
  try {
    read_esri_ascii(file);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where(), file.string() + ":6:5");
    EXPECT_NE(std::string(e.what()).find("'zz'"), std::string::npos);
  }
}

TEST(AnomalyMap, InterpolationReproducesPlaneExactly) {
  const auto plane = [](double lat, double lon) { return 120.0 + 3000.0 * (lat - 45.0) - 4500.0 * (lon + 76.0); };
  const Grid g = make_grid(false, 30, 25, 0.003, plane);
  std::mt19937_64 rng(2);
  for (const Interpolation method : {Interpolation::bilinear, Interpolation::bicubic}) {
    const Map map(g, method);
    for (int i = 0; i < 500; ++i) {
      const double lat = uniform(rng, g.lat_of_row_deg(23), g.lat_of_row_deg(1));
      const double lon = uniform(rng, g.lon_of_col_deg(1), g.lon_of_col_deg(28));
      const std::optional<MapSample> s = map.sample(lat, lon);
      ASSERT_TRUE(s);
      EXPECT_NEAR(s->value_nT, plane(lat, lon), 1e-9);
      EXPECT_NEAR(s->d_dlat_nT_per_deg, 3000.0, 1e-6);
      EXPECT_NEAR(s->d_dlon_nT_per_deg, -4500.0, 1e-6);
    }
  }
}

// Quadratic f = a u² + b v² + c u v in cell units u, v (cell size h). Catmull-Rom reproduces
// quadratics exactly (its node slopes are central differences, exact for parabolas, and Hermite
// cubics with exact values and slopes reproduce them). Bilinear reproduces u v exactly and
// interpolates u² between nodes u0, u0+1 as u² + t(1−t), so its error is exactly
// a t_u(1−t_u) + b t_v(1−t_v) ≤ (|a| + |b|)/4 with t the fractional position in the cell.
TEST(AnomalyMap, QuadraticExactForBicubicBoundedForBilinear) {
  const double a = 2.5, b = -1.5, c = 4.0;
  Grid g = make_grid(true, 20, 20, 0.01, [](double, double) { return 0.0; });
  const auto uv = [&](double lat, double lon) {
    return std::make_pair((lon - g.west_center_lon_deg()) / g.cellsize_deg,
                          (lat - g.south_center_lat_deg()) / g.cellsize_deg);
  };
  const auto f = [&](double lat, double lon) {
    const auto [u, v] = uv(lat, lon);
    return a * u * u + b * v * v + c * u * v;
  };
  g = make_grid(true, 20, 20, 0.01, f);
  const Map cubic(g, Interpolation::bicubic), linear(g, Interpolation::bilinear);
  std::mt19937_64 rng(3);
  double worst_bilinear = 0.0;
  for (int i = 0; i < 500; ++i) {
    const double lat = uniform(rng, g.lat_of_row_deg(18), g.lat_of_row_deg(1));
    const double lon = uniform(rng, g.lon_of_col_deg(1), g.lon_of_col_deg(18));
    const auto [u, v] = uv(lat, lon);
    EXPECT_NEAR(cubic.sample(lat, lon)->value_nT, f(lat, lon), 1e-9 * (1 + std::abs(f(lat, lon))));
    EXPECT_NEAR(cubic.sample(lat, lon)->d_dlon_nT_per_deg, (2 * a * u + c * v) / g.cellsize_deg, 1e-6);
    const double tu = u - std::floor(u), tv = v - std::floor(v);
    const double err = linear.sample(lat, lon)->value_nT - f(lat, lon);
    EXPECT_NEAR(err, a * tu * (1 - tu) + b * tv * (1 - tv), 1e-9);
    EXPECT_LE(std::abs(err), (std::abs(a) + std::abs(b)) / 4 + 1e-12);
    worst_bilinear = std::max(worst_bilinear, std::abs(err));
  }
  std::printf("[ map ] quadratic: bilinear max error %.3f nT (bound %.3f), bicubic exact\n", worst_bilinear,
              (std::abs(a) + std::abs(b)) / 4);
}

TEST(AnomalyMap, GradientMatchesFiniteDifferencesOfInterpolant) {
  std::mt19937_64 rng(4);
  const Grid g = make_grid(false, 40, 30, 0.0025, [&](double, double) { return uniform(rng, -500, 500); });
  for (const Interpolation method : {Interpolation::bicubic, Interpolation::bilinear}) {
    const Map map(g, method);
    for (int i = 0; i < 300; ++i) {
      // Bilinear is smooth only inside a cell: stay 0.1 cell away from its edges.
      const double tu = uniform(rng, 0.1, 0.9), tv = uniform(rng, 0.1, 0.9);
      const int col = 1 + static_cast<int>(uniform(rng, 0, 36)), row = 2 + static_cast<int>(uniform(rng, 0, 26));
      const double lon = g.lon_of_col_deg(col) + tu * g.cellsize_deg;
      const double lat = g.lat_of_row_deg(row) + tv * g.cellsize_deg;
      const double step = 1e-7;  // truncation ~ f''' step²/6 ≪ tolerance
      const MapSample s = *map.sample(lat, lon);
      const double d_lat = (map.sample(lat + step, lon)->value_nT - map.sample(lat - step, lon)->value_nT) / (2 * step);
      const double d_lon = (map.sample(lat, lon + step)->value_nT - map.sample(lat, lon - step)->value_nT) / (2 * step);
      const double scale = std::max(std::abs(s.d_dlat_nT_per_deg), std::abs(s.d_dlon_nT_per_deg));
      EXPECT_NEAR(s.d_dlat_nT_per_deg, d_lat, 1e-6 * scale);
      EXPECT_NEAR(s.d_dlon_nT_per_deg, d_lon, 1e-6 * scale);
    }
  }
}

TEST(AnomalyMap, NodataAndOffMapGiveNullopt) {
  Grid g = make_grid(true, 12, 12, 1.0, [](double lat, double lon) { return lat + lon; });
  g.at(5, 5) = std::nan("");  // centre at lat = y_ll + 6, lon = x_ll + 5
  const double lat5 = g.lat_of_row_deg(5), lon5 = g.lon_of_col_deg(5);
  const Map cubic(g, Interpolation::bicubic), linear(g, Interpolation::bilinear);
  // Bilinear: the four cells around the NODATA centre are unusable, their neighbours are fine.
  EXPECT_FALSE(linear.sample(lat5 + 0.5, lon5 - 0.5));
  EXPECT_FALSE(linear.sample(lat5 - 0.9, lon5 + 0.9));
  EXPECT_TRUE(linear.sample(lat5 + 1.5, lon5));
  EXPECT_TRUE(linear.sample(lat5, lon5 - 1.5));
  // Bicubic: the 4×4 stencil reaches one more cell out.
  EXPECT_FALSE(cubic.sample(lat5 + 1.5, lon5 + 0.5));
  EXPECT_FALSE(cubic.sample(lat5 - 1.5, lon5 - 1.5));
  EXPECT_TRUE(cubic.sample(lat5 + 2.5, lon5));
  EXPECT_TRUE(cubic.sample(lat5, lon5 - 2.5));
  // Off the map, and the bicubic border strip without a full stencil.
  const double south = g.south_center_lat_deg(), west = g.west_center_lon_deg();
  EXPECT_FALSE(linear.sample(south - 0.01, west + 2));
  EXPECT_TRUE(linear.sample(south + 0.01, west + 2));
  EXPECT_TRUE(linear.sample(south + 11, west + 11));  // north-east centre, inclusive
  EXPECT_FALSE(linear.sample(south + 2, west + 11.01));
  EXPECT_FALSE(cubic.sample(south + 0.5, west + 2));
  EXPECT_TRUE(cubic.sample(south + 1.0, west + 2));
  EXPECT_TRUE(cubic.sample(south + 10.0, west + 10.0));
  EXPECT_FALSE(cubic.sample(south + 10.2, west + 3));
  EXPECT_FALSE(linear.sample(std::nan(""), west + 3));
}

TEST(AnomalyMap, MagNavReferenceMap) {
  const std::filesystem::path dir = PNTFUSE_MAGNAVJL_DATA;
  const Grid g = read_esri_ascii(dir / "anomaly.asc");
  EXPECT_EQ(g.ncols, 100);
  EXPECT_EQ(g.nrows, 100);
  double lo = 1e300, hi = -1e300;
  for (double v : g.values_nT) {
    ASSERT_TRUE(std::isfinite(v));
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_NEAR(lo, -587.0, 1.0);
  EXPECT_NEAR(hi, 947.0, 1.0);
  // Values along the MagNav.jl truth trajectory (t, lat_deg, lon_deg, ... CSV).
  std::ifstream truth(dir / "truth.csv");
  std::string line;
  std::getline(truth, line);
  const Map map(g, Interpolation::bicubic);
  int n = 0;
  double v_min = 1e300, v_max = -1e300;
  while (std::getline(truth, line)) {
    std::istringstream row(line);
    std::string t, lat, lon;
    std::getline(row, t, ',');
    std::getline(row, lat, ',');
    std::getline(row, lon, ',');
    const std::optional<MapSample> s = map.sample(std::stod(lat), std::stod(lon));
    ASSERT_TRUE(s) << line;
    ASSERT_TRUE(std::isfinite(s->value_nT));
    EXPECT_GE(s->value_nT, lo);
    EXPECT_LE(s->value_nT, hi);
    v_min = std::min(v_min, s->value_nT);
    v_max = std::max(v_max, s->value_nT);
    ++n;
  }
  EXPECT_EQ(n, 100);
  std::printf("[ map ] MagNav.jl map: %d x %d, %.1f..%.1f nT; along truth %.1f..%.1f nT at %d points\n", g.ncols,
              g.nrows, lo, hi, v_min, v_max, n);
}

}  // namespace
}  // namespace pntfuse::anomaly
