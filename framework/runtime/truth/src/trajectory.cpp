#include <pntfuse/earth.hpp>
#include <pntfuse/rotation.hpp>
#include <pntfuse/runtime/trajectory.hpp>
#include <pntfuse/strapdown.hpp>

#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace pntfuse::runtime {

namespace {

// Right Jacobian of SO(3): d/dt exp(φ) = exp(φ) [(J_r(φ) φ̇)×] (Barfoot, "State Estimation
// for Robotics", (7.77a)), and its inverse (7.77b).
Eigen::Matrix3d right_jacobian(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  const Eigen::Matrix3d K = skew(phi);
  if (angle < 1e-5) return Eigen::Matrix3d::Identity() - 0.5 * K + K * K / 6.0;
  const double a2 = angle * angle;
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(angle)) / a2 * K +
         (angle - std::sin(angle)) / (a2 * angle) * K * K;
}

Eigen::Matrix3d right_jacobian_inverse(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  const Eigen::Matrix3d K = skew(phi);
  if (angle < 1e-5) return Eigen::Matrix3d::Identity() + 0.5 * K + K * K / 12.0;
  const double c = 1.0 / (angle * angle) - (1.0 + std::cos(angle)) / (2.0 * angle * std::sin(angle));
  return Eigen::Matrix3d::Identity() + 0.5 * K + c * K * K;
}

// Cubic Hermite on [0, h] with s = τ/h: value and derivative from end values p0, p1 and end
// slopes m0, m1 (per unit time).
template <typename T>
void hermite(double s, double h, const T& p0, const T& m0, const T& p1, const T& m1, T& value,
             T& rate) {
  const double s2 = s * s, s3 = s2 * s;
  value = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * h * m0 + (3 * s2 - 2 * s3) * p1 +
          (s3 - s2) * h * m1;
  rate = (6 * s2 - 6 * s) / h * (p0 - p1) + (3 * s2 - 4 * s + 1) * m0 + (3 * s2 - 2 * s) * m1;
}

Eigen::Vector3d position_rates(double lat_rad, double alt_m, const Eigen::Vector3d& v_ned) {
  return {v_ned.x() / (earth::meridian_radius_m(lat_rad) + alt_m),
          v_ned.y() / ((earth::transverse_radius_m(lat_rad) + alt_m) * std::cos(lat_rad)),
          -v_ned.z()};
}

std::string format_s(double t) {
  std::ostringstream out;
  out.precision(12);
  out << t;
  return out.str();
}

}  // namespace

const std::vector<std::string>& truth_column_names() {
  static const std::vector<std::string> names = {"t",  "lat_deg", "lon_deg",  "alt_m",     "vn",
                                                 "ve", "vd",      "roll_deg", "pitch_deg", "yaw_deg"};
  return names;
}

ColumnMapping seed_column_mapping() {
  return {{"t", "time"}, {"lat_deg", "lat"}, {"lon_deg", "long"}, {"alt_m", "alt"},
          {"vn", "vN"},  {"ve", "vE"},       {"vd", "vD"},        {"roll_deg", "R"},
          {"pitch_deg", "P"}, {"yaw_deg", "Y"}};
}

ColumnMapping column_mapping_from_config(const ConfigNode& node) {
  if (!node.is_map())
    throw ConfigError(node.location(), node.key_path(),
                      "expected a map from truth column names (docs/scenario.md) to file column names");
  const auto& names = truth_column_names();
  ColumnMapping mapping;
  for (const std::string& key : node.keys()) {
    if (std::find(names.begin(), names.end(), key) == names.end())
      node.fail(key, "unknown truth column; expected one of t, lat_deg, lon_deg, alt_m, vn, ve, "
                     "vd, roll_deg, pitch_deg, yaw_deg");
    mapping[key] = node.string(key);
  }
  return mapping;
}

TruthSmoothing smoothing_from_config(const ConfigNode& node) {
  if (!node.is_map())
    throw ConfigError(node.location(), node.key_path(), "expected a map {half_window, degree}");
  for (const std::string& key : node.keys())
    if (key != "half_window" && key != "degree")
      node.fail(key, "unknown key; expected half_window or degree");
  TruthSmoothing s;
  s.half_window = static_cast<int>(node.integer("half_window", s.half_window));
  if (s.half_window < 1 || s.half_window > 500)
    node.fail("half_window", "expected an integer from 1 to 500 (samples on each side)");
  s.degree = static_cast<int>(node.integer("degree", std::min(4, 2 * s.half_window)));
  if (s.degree < 1 || s.degree > 2 * s.half_window)
    node.fail("degree", "expected an integer from 1 to 2·half_window = " +
                            std::to_string(2 * s.half_window));
  return s;
}

struct Trajectory::Knots {
  struct Knot {
    double lat_rad, lon_rad, alt_m;  // lon unwrapped (continuous)
    Eigen::Vector3d pos_rate;        // lat, lon rad/s, alt m/s
    Eigen::Vector3d v_ned, v_ned_dot;
    Eigen::Matrix3d C_b_n;
    Eigen::Vector3d omega_nb_b;
    // Segment k → k+1 (unused for the last knot).
    Eigen::Vector3d dphi;      // log(C_kᵀ C_{k+1})
    Eigen::Vector3d dphi_end;  // φ̇ at the segment end, J_r⁻¹(dphi) ω_{k+1}
  };
  std::vector<double> t_s;
  std::vector<Knot> knots;
};

Trajectory::Trajectory(std::vector<TrajectorySample> samples, const TruthSmoothing& smoothing,
                       std::string source, const std::vector<int>& sample_lines)
    : samples_(std::move(samples)), source_(std::move(source)) {
  // "file:line" of sample k when the reader gave the lines, else the source.
  const auto at_sample = [&](std::size_t k) {
    return k < sample_lines.size() ? source_ + ":" + std::to_string(sample_lines[k]) : source_;
  };
  const int n_samples = static_cast<int>(samples_.size());
  if (n_samples < 2)
    throw ConfigError(source_, "", "a truth trajectory needs at least 2 samples, got " +
                                       std::to_string(n_samples));
  if (smoothing.half_window < 1 || smoothing.degree < 1 ||
      smoothing.degree > 2 * smoothing.half_window)
    throw ConfigError(source_, "smoothing",
                      "expected half_window >= 1 and 1 <= degree <= 2·half_window");
  for (int k = 1; k < n_samples; ++k)
    if (!(samples_[k].t_s > samples_[k - 1].t_s))
      throw ConfigError(at_sample(static_cast<std::size_t>(k)), "t", "time not strictly increasing at sample " + std::to_string(k));

  auto knots = std::make_shared<Knots>();
  knots->t_s.resize(n_samples);
  knots->knots.resize(n_samples);
  std::vector<Eigen::Matrix3d> C_raw(n_samples);
  for (int k = 0; k < n_samples; ++k) {
    const TrajectorySample& s = samples_[k];
    knots->t_s[k] = s.t_s;
    C_raw[k] = dcm_from_euler(s.rpy_rad.x(), s.rpy_rad.y(), s.rpy_rad.z());
  }

  // Local polynomial fit at each sample. Value/slope weights depend only on the sample times,
  // so they are reused while the normalized time pattern repeats (uniformly sampled files).
  const int window = std::min(2 * smoothing.half_window + 1, n_samples);
  const int degree = std::min(smoothing.degree, window - 1);
  Eigen::VectorXd tau(window), last_tau;
  Eigen::RowVectorXd w_value, w_slope;
  Eigen::MatrixXd Y(window, 6);
  for (int k = 0; k < n_samples; ++k) {
    const int j0 = std::clamp(k - smoothing.half_window, 0, n_samples - window);
    const double scale = (knots->t_s[j0 + window - 1] - knots->t_s[j0]) / (window - 1);
    for (int i = 0; i < window; ++i) tau[i] = (knots->t_s[j0 + i] - knots->t_s[k]) / scale;
    if (last_tau.size() != window || (tau - last_tau).cwiseAbs().maxCoeff() > 1e-9) {
      Eigen::MatrixXd A(window, degree + 1);
      for (int i = 0; i < window; ++i) {
        double p = 1.0;
        for (int d = 0; d <= degree; ++d, p *= tau[i]) A(i, d) = p;
      }
      const Eigen::MatrixXd pinv =
          A.colPivHouseholderQr().solve(Eigen::MatrixXd::Identity(window, window));
      w_value = pinv.row(0);
      w_slope = pinv.row(1);
      last_tau = tau;
    }
    const Eigen::Matrix3d C_k_T = C_raw[k].transpose();
    for (int i = 0; i < window; ++i) {
      const int j = j0 + i;
      Y.block<1, 3>(i, 0) = samples_[j].v_ned.transpose();
      Y.block<1, 3>(i, 3) = (j == k ? Eigen::Vector3d::Zero() : log_so3(C_k_T * C_raw[j])).transpose();
    }
    Eigen::Matrix<double, 1, 6> value = Eigen::Matrix<double, 1, 6>::Zero(), slope = value;
    for (int i = 0; i < window; ++i) {
      value += w_value[i] * Y.row(i);
      slope += (w_slope[i] / scale) * Y.row(i);
    }
    Knots::Knot& K = knots->knots[k];
    const Eigen::Vector3d phi0 = value.tail<3>().transpose();
    K.v_ned = value.head<3>().transpose();
    K.v_ned_dot = slope.head<3>().transpose();
    K.C_b_n = C_raw[k] * exp_so3(phi0);
    K.omega_nb_b = right_jacobian(phi0) * slope.tail<3>().transpose();
    K.lat_rad = samples_[k].lat_rad;
    K.alt_m = samples_[k].alt_m;
    K.lon_rad = k == 0 ? samples_[k].lon_rad
                       : knots->knots[k - 1].lon_rad +
                             std::remainder(samples_[k].lon_rad - knots->knots[k - 1].lon_rad, 2 * M_PI);
    K.pos_rate = position_rates(K.lat_rad, K.alt_m, K.v_ned);
  }
  for (int k = 0; k + 1 < n_samples; ++k) {
    Knots::Knot& K = knots->knots[k];
    const Knots::Knot& next = knots->knots[k + 1];
    K.dphi = log_so3(K.C_b_n.transpose() * next.C_b_n);
    if (K.dphi.norm() > M_PI / 2)
      throw ConfigError(at_sample(static_cast<std::size_t>(k) + 1), "roll_deg, pitch_deg, yaw_deg",
                        "attitude turns by more than 90° between samples at t = " +
                            format_s(knots->t_s[k]) + " s; the truth is sampled too coarsely");
    K.dphi_end = right_jacobian_inverse(K.dphi) * next.omega_nb_b;
  }
  knots->knots.back().dphi.setZero();
  knots->knots.back().dphi_end.setZero();
  knots_ = std::move(knots);
}

double Trajectory::start_time_s() const { return knots_->t_s.front(); }
double Trajectory::end_time_s() const { return knots_->t_s.back(); }
const std::vector<TrajectorySample>& Trajectory::samples() const { return samples_; }

NavSolution Trajectory::at(double t_s) const {
  const std::vector<double>& T = knots_->t_s;
  const double tol = 1e-9 * std::max(1.0, std::abs(T.back()));
  if (!(t_s >= T.front() - tol && t_s <= T.back() + tol))
    throw ConfigError(source_, "trajectory",
                      "time t = " + format_s(t_s) + " s is outside the truth trajectory's span [" +
                          format_s(T.front()) + ", " + format_s(T.back()) + "] s");
  t_s = std::clamp(t_s, T.front(), T.back());
  const auto it = std::upper_bound(T.begin(), T.end(), t_s);
  const std::size_t k = std::min<std::size_t>(std::max<std::ptrdiff_t>(it - T.begin() - 1, 0), T.size() - 2);
  const Knots::Knot& A = knots_->knots[k];
  const Knots::Knot& B = knots_->knots[k + 1];
  const double h = T[k + 1] - T[k];
  const double s = (t_s - T[k]) / h;

  NavSolution nav;
  nav.t_s = t_s;
  const Eigen::Vector3d p0(A.lat_rad, A.lon_rad, A.alt_m), p1(B.lat_rad, B.lon_rad, B.alt_m);
  Eigen::Vector3d p, p_rate;
  hermite(s, h, p0, A.pos_rate, p1, B.pos_rate, p, p_rate);
  nav.lat_rad = p.x();
  nav.lon_rad = std::remainder(p.y(), 2 * M_PI);
  nav.alt_m = p.z();

  Eigen::Vector3d v_dot;
  hermite(s, h, A.v_ned, A.v_ned_dot, B.v_ned, B.v_ned_dot, nav.v_ned, v_dot);

  Eigen::Vector3d phi, phi_dot;
  hermite(s, h, Eigen::Vector3d::Zero().eval(), A.omega_nb_b, A.dphi, A.dphi_end, phi, phi_dot);
  nav.C_b_n = A.C_b_n * exp_so3(phi);
  const Eigen::Vector3d omega_nb_b = right_jacobian(phi) * phi_dot;

  nav.f_ned = specific_force_ned(nav.lat_rad, nav.alt_m, nav.v_ned, v_dot);
  nav.omega_ib_b = body_rate_ib_b(nav.lat_rad, nav.alt_m, nav.v_ned, nav.C_b_n, omega_nb_b);
  return nav;
}

}  // namespace pntfuse::runtime
