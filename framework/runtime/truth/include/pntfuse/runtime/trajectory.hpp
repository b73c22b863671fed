#pragma once
// Truth trajectory: the truth CSV (docs/scenario.md "Truth CSV") turned into a smooth,
// continuous-time reference.
// Contract shared by covariance mode (reference at each propagation epoch) and Monte Carlo
// mode (IMU simulation at the IMU rate). Implementation: framework/runtime/truth/.
//
// Method (see docs/data.md "Truth ingestion"):
//  1. At every sample k a local polynomial of degree `degree` is fitted by least squares to the
//     2·half_window+1 nearest samples (window shifted inward at the ends) of the velocity and of
//     the attitude expressed as rotation vectors φ_j = log(C_kᵀ C_j) in the chart at C_k. The
//     fit gives smoothed values (v_k, C_k) and rates (v̇_k, ω_nb^b,k = J_r(φ) φ̇ at the fit's
//     φ(t_k)). With the default degree = 2·half_window = 4 the fit interpolates: values are the
//     samples and the rates are 5-point Lagrange derivatives, error O(h⁴·v⁽⁵⁾). A
//     Savitzky–Golay-type smoother for noisy (real) 1 Hz data: {half_window: 5, degree: 3}.
//  2. Between samples, cubic Hermite interpolation with those values and rates:
//       velocity       v(t) through (v_k, v̇_k), so v and v̇ (hence f_ned) are continuous (C¹);
//       position       lat, lon, alt through the samples with slopes from v_k
//                      (L̇ = v_N/(R_N+h), λ̇ = v_E/((R_E+h) cos L), ḣ = −v_D), so ṗ equals the
//                      interpolated velocity at every sample and differs from it inside a
//                      segment by O(h³·p⁽⁴⁾) with zero mean over the segment to O(h⁵);
//       attitude       C(t) = C_k exp(φ(t)), φ cubic Hermite from (0, ω_k) to
//                      (log(C_kᵀC_{k+1}), J_r⁻¹ ω_{k+1}), so C and ω_nb^b = J_r(φ) φ̇ are
//                      continuous (C¹ on SO(3)).
//     Interpolation error of a cubic Hermite with O(h⁴) slopes: value O(h⁴), rate O(h³).
//  3. f_ned = v̇ − g + (2ω_ie + ω_en) × v (specific_force_ned) and
//     ω_ib^b = ω_nb^b + C_n^b (ω_ie + ω_en) (body_rate_ib_b) at the interpolated state, so an
//     ideal IMU built from at() mechanizes back onto at() to the integrator's accuracy.
// at() costs a binary search plus O(1) arithmetic (well below 1 µs); everything else is
// precomputed at load. Objects are immutable and safe to share across threads.
#include <pntfuse/config.hpp>
#include <pntfuse/types.hpp>

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace pntfuse::runtime {

// Maps truth column names (t, lat_deg, lon_deg, alt_m, vn, ve, vd, roll_deg, pitch_deg, yaw_deg)
// to the names used in a file, e.g. {"t": "time", "lat_deg": "lat", ...} for the seed's layout.
using ColumnMapping = std::map<std::string, std::string>;

// The truth column names, in the order of docs/scenario.md "Truth CSV".
const std::vector<std::string>& truth_column_names();

// The seed's TruthwRPY.csv layout (time, lat, long, alt, vN, vE, vD, R, P, Y).
ColumnMapping seed_column_mapping();

// Local-polynomial smoothing of the samples before interpolation (see the method above).
struct TruthSmoothing {
  int half_window = 2;  // samples on each side of the fitted one, >= 1
  int degree = 4;       // polynomial degree, 1 <= degree <= 2·half_window
};

// Reads a `trajectory.columns` map node ({truth_name: file_name, ...}); unknown truth names and
// non-string values are ConfigErrors at the offending key.
ColumnMapping column_mapping_from_config(const ConfigNode& columns_node);
// Reads a `trajectory.smoothing` map node ({half_window: N, degree: D}), validated.
TruthSmoothing smoothing_from_config(const ConfigNode& smoothing_node);

struct TrajectorySample {
  double t_s;
  double lat_rad, lon_rad, alt_m;
  Eigen::Vector3d v_ned;
  Eigen::Vector3d rpy_rad;  // roll, pitch, yaw
};

class Trajectory {
 public:
  // Reads and validates a truth CSV; bad input throws pntfuse::ConfigError naming file and row
  // ("file:line" or "file:line:column", the key being the offending column).
  static Trajectory load_csv(const std::filesystem::path& file, const ColumnMapping& columns = {},
                             const TruthSmoothing& smoothing = {});
  // The same from the file's text in memory; `name` stands for the file in messages (tests,
  // fuzzing). Does not check `columns` names (load_csv does).
  static Trajectory from_csv_text(const std::string& text, const std::string& name,
                                  const ColumnMapping& columns = {}, const TruthSmoothing& smoothing = {});
  // `source` names the data in error messages (the file for load_csv). Throws ConfigError for
  // fewer than 2 samples, non-increasing time or a bad smoothing setting.
  // `sample_lines` (optional, one per sample): the file line of each sample, for messages.
  explicit Trajectory(std::vector<TrajectorySample> samples, const TruthSmoothing& smoothing = {},
                      std::string source = "<samples>", const std::vector<int>& sample_lines = {});

  double start_time_s() const;
  double end_time_s() const;
  const std::vector<TrajectorySample>& samples() const;

  // Smooth interpolation at any t in [start, end]: position, velocity, C_b^n, and the derived
  // specific force in NED and body rate wrt inertial space (see specific_force_ned,
  // body_rate_ib_b in strapdown.hpp). Outside [start, end] throws ConfigError naming the
  // source and the span.
  NavSolution at(double t_s) const;

 private:
  struct Knots;
  std::vector<TrajectorySample> samples_;
  std::shared_ptr<const Knots> knots_;  // per-sample fitted values and rates, per-segment data
  std::string source_;
};

}  // namespace pntfuse::runtime
