// Truth CSV ingestion: validation errors with file:line, the seed layout through a column
// mapping, configuration helpers, real reference data, and load speed.
#include <sys/stat.h>

#include <pntfuse/config.hpp>
#include <pntfuse/earth.hpp>
#include <pntfuse/runtime/trajectory.hpp>

#include <gtest/gtest.h>

#include <ctime>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

using pntfuse::ConfigError;
using pntfuse::runtime::ColumnMapping;
using pntfuse::runtime::Trajectory;
using pntfuse::runtime::TruthSmoothing;
namespace fs = std::filesystem;

namespace {

const fs::path kMagNavJl = PNTFUSE_MAGNAVJL_DATA;
const fs::path kNaveGo = PNTFUSE_NAVEGO_DATA;
const fs::path kFigure8 = fs::path(PNTFUSE_SOURCE_DIR) / "data/figure8_truth.csv";

const std::string kHeader = "t,lat_deg,lon_deg,alt_m,vn,ve,vd,roll_deg,pitch_deg,yaw_deg\n";

fs::path write_temp(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("pntfuse_truth_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / name;
  std::ofstream(file, std::ios::binary) << text;
  return file;
}

std::string row(double t) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%g,45.0,-75.0,400,%g,0,0,0,0,0\n", t, 50.0 + t);
  return buf;
}

std::string load_error(const std::string& name, const std::string& text, const ColumnMapping& m = {}) {
  const fs::path file = write_temp(name, text);
  try {
    Trajectory::load_csv(file, m);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string tmp(const std::string& name) { return write_temp(name, "").string(); }

}  // namespace

TEST(TruthCsv, BadFilesGiveRowNumberedErrors) {
  const std::string ok = kHeader + row(0) + row(1);
  EXPECT_EQ(load_error("nan.csv", ok + "2,45.0,-75.0,400,nan,0,0,0,0,0\n"),
            tmp("nan.csv") + ":4:18: vn: expected a finite number, got 'nan'");
  EXPECT_EQ(load_error("inf.csv", ok + "2,45.0,-75.0,inf,1,0,0,0,0,0\n"),
            tmp("inf.csv") + ":4:14: alt_m: expected a finite number, got 'inf'");
  EXPECT_EQ(load_error("back.csv", ok + row(0.5)),
            tmp("back.csv") + ":4: t: time goes backwards: t = 0.5 s after 1.000000 s; time must be strictly increasing");
  EXPECT_EQ(load_error("dup.csv", ok + row(1)),
            tmp("dup.csv") + ":4: t: duplicated time: t = 1 s after 1.000000 s; time must be strictly increasing");
  EXPECT_EQ(load_error("text.csv", ok + "2,45.0,-75.0,400,1,abc,0,0,0,0\n"),
            tmp("text.csv") + ":4:20: ve: expected a number, got 'abc'");
  EXPECT_EQ(load_error("partial.csv", ok + "2,45.0,-75.0,400,1.5x,0,0,0,0,0\n"),
            tmp("partial.csv") + ":4:18: vn: expected a number, got '1.5x'");
  EXPECT_EQ(load_error("empty_cell.csv", ok + "2,45.0,-75.0,400,1,0,,0,0,0\n"),
            tmp("empty_cell.csv") + ":4:22: vd: expected a number, got ''");
  EXPECT_EQ(load_error("short.csv", ok + "2,45.0,-75.0,400,1,0,0,0,0\n"),
            tmp("short.csv") + ":4: short row: 9 cells, the header has 10");
  EXPECT_EQ(load_error("long.csv", ok + "2,45.0,-75.0,400,1,0,0,0,0,0,7\n"),
            tmp("long.csv") + ":4: long row: 11 cells, the header has 10");
  EXPECT_EQ(load_error("empty.csv", ""),
            tmp("empty.csv") + ":1: empty file: expected a header row naming the columns t, lat_deg, "
                               "lon_deg, alt_m, vn, ve, vd, roll_deg, pitch_deg, yaw_deg");
  EXPECT_EQ(load_error("header_only.csv", kHeader),
            tmp("header_only.csv") + ":1: too few rows: a truth trajectory needs at least 2 data rows, found 0");
  EXPECT_EQ(load_error("one_row.csv", kHeader + row(0) + "\n\n"),
            tmp("one_row.csv") + ":4: too few rows: a truth trajectory needs at least 2 data rows, found 1");
  EXPECT_EQ(load_error("missing.csv", "t,lat_deg,lon_deg,alt_m,vn,ve,roll_deg,pitch_deg,yaw_deg\n0,1,2,3,4,5,6,7,8\n"),
            tmp("missing.csv") + ":1: vd: missing column 'vd'; the header has: t, lat_deg, lon_deg, "
                                 "alt_m, vn, ve, roll_deg, pitch_deg, yaw_deg");
  EXPECT_EQ(load_error("lat.csv", ok + "2,95.0,-75.0,400,1,0,0,0,0,0\n"),
            tmp("lat.csv") + ":4: lat_deg: expected a latitude strictly between -90 and 90 degrees");
  EXPECT_EQ(load_error("lon.csv", ok + "2,45.0,400,400,1,0,0,0,0,0\n"),
            tmp("lon.csv") + ":4: lon_deg: expected a longitude between -360 and 360 degrees, got 400");
  // The trajectory's own checks name the row too.
  EXPECT_EQ(load_error("turn.csv", ok + "2,45.0,-75.0,400,1,0,0,0,0,179\n").rfind(tmp("turn.csv") + ":4: roll_deg, pitch_deg, yaw_deg: attitude turns", 0),
            0u);
  // Blank lines count for the line number; the error names the file's line, not the data row.
  EXPECT_EQ(load_error("blank.csv", kHeader + "\n" + row(0) + "\r\n" + row(1) + row(1)),
            tmp("blank.csv") + ":6: t: duplicated time: t = 1 s after 1.000000 s; time must be strictly increasing");
  try {
    Trajectory::load_csv("/nonexistent/truth.csv");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "/nonexistent/truth.csv: cannot open truth trajectory file '/nonexistent/truth.csv': "
              "No such file or directory");
  }
  // A 100k-character cell is echoed as its first 200 characters and its length.
  const std::string huge(100000, 'x');
  const std::string long_cell = load_error("huge.csv", ok + "2,45.0,-75.0,400," + huge + ",0,0,0,0,0\n");
  EXPECT_LT(long_cell.size(), 400u) << long_cell.substr(0, 400);
  EXPECT_NE(long_cell.find("... (100000 characters)"), std::string::npos) << long_cell.substr(0, 400);
  // A FIFO is refused at once (opening it would block until a writer comes).
  const std::string fifo = tmp("fifo.csv");
  std::filesystem::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    Trajectory::load_csv(fifo);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("is not a regular file"), std::string::npos) << e.what();
  }
  std::filesystem::remove(fifo);
}

TEST(TruthCsv, ColumnsByNameInAnyOrderExtraColumnsIgnored) {
  const fs::path file = write_temp(
      "reordered.csv",
      " yaw_deg, \"t\" ,note,vd,ve,vn,alt_m,lon_deg,lat_deg,pitch_deg,roll_deg\r\n"
      "90,0,x,0.5,10,1,400,-75,45,2,3\r\n"
      "90,1,y,0.5,10,1,400,-74.9999,45.00001,+2,3e0\r\n");
  const Trajectory traj = Trajectory::load_csv(file);
  ASSERT_EQ(traj.samples().size(), 2u);
  const auto& s = traj.samples()[1];
  EXPECT_DOUBLE_EQ(s.t_s, 1.0);
  EXPECT_DOUBLE_EQ(s.lat_rad, 45.00001 * M_PI / 180);
  EXPECT_DOUBLE_EQ(s.lon_rad, -74.9999 * M_PI / 180);
  EXPECT_EQ(s.v_ned, Eigen::Vector3d(1, 10, 0.5));
  EXPECT_TRUE(s.rpy_rad.isApprox(Eigen::Vector3d(3, 2, 90) * M_PI / 180, 1e-15));
}

// The seed's TruthwRPY.csv layout (time, lat, long, alt, vN, vE, vD, R, P, Y) in another
// column order, through seed_column_mapping(), gives exactly the standard-layout trajectory
// (docs/scenario.md "Truth CSV").
TEST(TruthCsv, SeedLayoutThroughColumnMappingLoadsIdentically) {
  if (!fs::exists(kFigure8)) GTEST_SKIP() << kFigure8 << " missing";
  std::ifstream in(kFigure8);
  std::string line, spec = kHeader, seed = "Y,P,R,vD,vE,vN,alt,long,lat,time,extra\n";
  std::getline(in, line);
  for (int i = 0; i < 300 && std::getline(in, line); ++i) {
    spec += line + "\n";
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) c.push_back(cell);
    for (int j = 9; j >= 0; --j) seed += c[j] + ",";
    seed += "0\n";
  }
  const Trajectory a = Trajectory::load_csv(write_temp("spec.csv", spec));
  const Trajectory b = Trajectory::load_csv(write_temp("seed.csv", seed), pntfuse::runtime::seed_column_mapping());
  ASSERT_EQ(a.samples().size(), 300u);
  ASSERT_EQ(b.samples().size(), 300u);
  for (std::size_t i = 0; i < 300; ++i) {
    EXPECT_EQ(a.samples()[i].t_s, b.samples()[i].t_s);
    EXPECT_EQ(a.samples()[i].lat_rad, b.samples()[i].lat_rad);
    EXPECT_EQ(a.samples()[i].lon_rad, b.samples()[i].lon_rad);
    EXPECT_EQ(a.samples()[i].alt_m, b.samples()[i].alt_m);
    EXPECT_EQ(a.samples()[i].v_ned, b.samples()[i].v_ned);
    EXPECT_EQ(a.samples()[i].rpy_rad, b.samples()[i].rpy_rad);
  }
  for (double t = 0.0; t < 29.9; t += 0.37) {
    const auto na = a.at(t), nb = b.at(t);
    EXPECT_EQ(na.f_ned, nb.f_ned);
    EXPECT_EQ(na.omega_ib_b, nb.omega_ib_b);
  }
  // A mapping whose file name is absent names both.
  EXPECT_NE(load_error("seed_bad.csv", "time,lat\n0,1\n", pntfuse::runtime::seed_column_mapping())
                .find(":1: lon_deg: missing column 'long' (mapped from lon_deg); the header has: time, lat"),
            std::string::npos);
}

TEST(TruthCsv, ConfigHelpersValidateWithLocations) {
  const auto root = pntfuse::parse_config(
      "trajectory:\n  columns: {t: time, lat: latitude}\n  smoothing: {half_window: 3, degree: 7}\n"
      "ok:\n  columns: {t: time, yaw_deg: Y}\n  smoothing: {half_window: 6}\n",
      "s.yaml");
  const auto bad = root.child("trajectory");
  try {
    pntfuse::runtime::column_mapping_from_config(bad.child("columns"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where(), "s.yaml:2:22");
    EXPECT_EQ(e.key(), "trajectory.columns.lat");
  }
  try {
    pntfuse::runtime::smoothing_from_config(bad.child("smoothing"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "s.yaml:3:31: trajectory.smoothing.degree: expected an integer from 1 to 2·half_window = 6");
  }
  const auto good = root.child("ok");
  const ColumnMapping m = pntfuse::runtime::column_mapping_from_config(good.child("columns"));
  EXPECT_EQ(m, (ColumnMapping{{"t", "time"}, {"yaw_deg", "Y"}}));
  const TruthSmoothing s = pntfuse::runtime::smoothing_from_config(good.child("smoothing"));
  EXPECT_EQ(s.half_window, 6);
  EXPECT_EQ(s.degree, 4);
}

namespace {

struct Plausibility {
  double max_kinematic_accel = 0;  // max |f_ned + g| = |v̇ + (2ω_ie + ω_en) × v|, m/s²
  double max_body_rate = 0;        // max |ω_ib^b|, rad/s
  double rms_vertical = 0;         // RMS of the vertical kinematic acceleration, m/s²
};

Plausibility scan(const Trajectory& traj) {
  Plausibility p;
  int n = 0;
  for (double t = traj.start_time_s(); t <= traj.end_time_s(); t += 0.2, ++n) {
    const auto nav = traj.at(t);
    const Eigen::Vector3d a = nav.f_ned + pntfuse::earth::gravity_ned(nav.lat_rad, nav.alt_m);
    p.max_kinematic_accel = std::max(p.max_kinematic_accel, a.norm());
    p.rms_vertical += a.z() * a.z();
    p.max_body_rate = std::max(p.max_body_rate, nav.omega_ib_b.norm());
  }
  p.rms_vertical = std::sqrt(p.rms_vertical / n);
  return p;
}

}  // namespace

// Real car drive (NaveGo, Turin, 1 Hz post-processed Ekinox-D + GNSS, speeds up to 20 m/s).
// Measured max |f_ned + g| (kinematic acceleration): unsmoothed 3.54 m/s², with the local cubic
// fit {half_window 5, degree 3} 3.21 m/s² (hard braking); the RMS vertical acceleration, mostly
// v_D noise for a car on a road, drops from 0.079 to 0.019 m/s².
TEST(TruthCsv, RealNaveGoCarDriveLoadsAndGivesPlausibleSpecificForce) {
  if (kNaveGo.empty())
    GTEST_SKIP() << "the NaveGo drive (LGPL-3.0) is not part of the repository; configure with "
                 << "-DPNTFUSE_NAVEGO_DATA_DIR=<directory with its truth.csv> to run this test";
  const fs::path file = kNaveGo / "truth.csv";
  ASSERT_TRUE(fs::exists(file)) << file << " (PNTFUSE_NAVEGO_DATA_DIR) does not exist";
  const Trajectory raw = Trajectory::load_csv(file);
  EXPECT_EQ(raw.samples().size(), 1260u);
  EXPECT_DOUBLE_EQ(raw.start_time_s(), 138001.0);
  EXPECT_DOUBLE_EQ(raw.end_time_s(), 139260.0);
  const Trajectory smooth = Trajectory::load_csv(file, {}, TruthSmoothing{5, 3});
  const Plausibility pr = scan(raw), ps = scan(smooth);
  std::printf("  NaveGo Turin: max |f+g| raw %.2f, smoothed %.2f m/s^2; RMS vertical raw %.3f, smoothed %.3f m/s^2; "
              "max |w_ib| raw %.3f, smoothed %.3f rad/s\n", pr.max_kinematic_accel, ps.max_kinematic_accel,
              pr.rms_vertical, ps.rms_vertical, pr.max_body_rate, ps.max_body_rate);
  EXPECT_LT(ps.max_kinematic_accel, 10.0);
  EXPECT_LT(pr.max_kinematic_accel, 10.0);
  EXPECT_LT(ps.rms_vertical, 0.5 * pr.rms_vertical);  // the smoother removes the v_D noise
  EXPECT_GT(ps.max_kinematic_accel, 0.5);                      // and a car drive does accelerate
  EXPECT_LT(ps.max_body_rate, 1.0);
}

// Simulated MagNav.jl straight flight (1 Hz, ~290 m/s at 306 m).
TEST(TruthCsv, MagNavFlightLoads) {
  const fs::path file = kMagNavJl / "truth.csv";
  const Trajectory traj = Trajectory::load_csv(file);
  EXPECT_EQ(traj.samples().size(), 100u);
  const auto nav = traj.at(50.5);
  EXPECT_NEAR(nav.lat_rad * 180 / M_PI, 39.2, 0.1);
  EXPECT_NEAR(nav.v_ned.norm(), 290.0, 15.0);
  EXPECT_NEAR(nav.alt_m, 306.0, 1e-6);
  const Plausibility p = scan(traj);
  std::printf("  MagNav.jl flight: max |f+g| %.3f m/s^2, max |w_ib| %.4f rad/s\n", p.max_kinematic_accel, p.max_body_rate);
  EXPECT_LT(p.max_kinematic_accel, 5.0);
}

// The 10,800-row Ottawa survey file generated by the build (load time printed, not asserted).
TEST(TruthCsv, LoadsTheThreeHourSurvey) {
  const fs::path file = fs::path(PNTFUSE_GENERATED_DATA_DIR) / "ottawa_truth.csv";
  if (!fs::exists(file)) GTEST_SKIP() << file << " not generated (build target truth_data)";
  const std::clock_t t0 = std::clock();  // CPU time: the machine is shared
  const Trajectory traj = Trajectory::load_csv(file);
  const double ms = 1e3 * double(std::clock() - t0) / CLOCKS_PER_SEC;
  std::printf("  ottawa_truth.csv: %zu rows loaded and preprocessed in %.1f ms CPU\n", traj.samples().size(), ms);
  EXPECT_EQ(traj.samples().size(), 10801u);
  EXPECT_DOUBLE_EQ(traj.end_time_s() - traj.start_time_s(), 10800.0);
}
