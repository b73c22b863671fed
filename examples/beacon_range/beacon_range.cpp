#include "beacon_range.hpp"

#include <pntfuse/earth.hpp>

#include <cmath>

namespace beacon {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// Geodetic → ECEF, Groves (2nd ed.) eq. (2.112).
Eigen::Vector3d ecef_m(double lat_rad, double lon_rad, double alt_m) {
  const double R_E = pntfuse::earth::transverse_radius_m(lat_rad);
  const double e2 = pntfuse::earth::kEccentricitySq;
  return {(R_E + alt_m) * std::cos(lat_rad) * std::cos(lon_rad),
          (R_E + alt_m) * std::cos(lat_rad) * std::sin(lon_rad),
          ((1.0 - e2) * R_E + alt_m) * std::sin(lat_rad)};
}

}  // namespace

double predict_range_m(const RangeGeometry& g, const pntfuse::NavSolution& ref,
                       const Eigen::VectorXd& x, Eigen::MatrixXd* H) {
  using pntfuse::earth::meridian_radius_m;
  using pntfuse::earth::transverse_radius_m;
  // True position = indicated − δp, through the radii of curvature at the reference (Groves
  // (2.119)); δp_d = −δh.
  const pntfuse::earth::Geodetic p = pntfuse::earth::offset_position(ref, -pntfuse::gather(x, g.pos));
  const Eigen::Vector3d los = ecef_m(p.lat_rad, p.lon_rad, p.alt_m) - g.beacon_ecef_m;
  const double range = los.norm();
  if (H) {
    // ∂r/∂L = (R_N + h) n̂, ∂r/∂λ = (R_E + h) cos L ê, ∂r/∂h = −d̂ (NED unit vectors in ECEF at
    // the corrected point), chained with ∂(L, λ, h)/∂δp = diag(−1/(R_N + h), −1/((R_E + h) cos L), 1)
    // at the reference; u the unit line of sight.
    const double RN_h = meridian_radius_m(ref.lat_rad) + ref.alt_m;
    const double RE_h_cos = (transverse_radius_m(ref.lat_rad) + ref.alt_m) * std::cos(ref.lat_rad);
    const Eigen::Vector3d u = los / range;
    const double sL = std::sin(p.lat_rad), cL = std::cos(p.lat_rad);
    const double sl = std::sin(p.lon_rad), cl = std::cos(p.lon_rad);
    const Eigen::Vector3d north(-sL * cl, -sL * sl, cL), east(-sl, cl, 0.0), down(-cL * cl, -cL * sl, -sL);
    const Eigen::RowVector3d J(-u.dot(north) * (meridian_radius_m(p.lat_rad) + p.alt_m) / RN_h,
                               -u.dot(east) * (transverse_radius_m(p.lat_rad) + p.alt_m) * cL / RE_h_cos,
                               -u.dot(down));
    H->setZero(1, x.size());
    pntfuse::scatter_columns(*H, 0, g.pos, J);
    if (g.bias >= 0) (*H)(0, g.bias) = 1.0;
  }
  return range + (g.bias >= 0 ? x(g.bias) : 0.0);
}

void BeaconRange::configure(const pntfuse::ConfigNode& config) {
  const double lat_deg = config.number("beacon_lat_deg");
  if (std::abs(lat_deg) > 90.0) config.fail("beacon_lat_deg", "a latitude in [-90, 90] degrees");
  const double lon_deg = config.number("beacon_lon_deg");
  if (std::abs(lon_deg) > 180.0) config.fail("beacon_lon_deg", "a longitude in [-180, 180] degrees");
  const double alt_m = config.number("beacon_alt_m");
  if (alt_m < -11000.0 || alt_m > 100000.0)
    config.fail("beacon_alt_m", "a height above the ellipsoid in [-11000, 100000] m");
  sigma_m_ = config.positive_vector("sigma", 1);
  geometry_.beacon_ecef_m = ecef_m(lat_deg * kDegToRad, lon_deg * kDegToRad, alt_m);

  // The INS block (the one inertial block, or `ins_block`) and its pos_n, pos_e, pos_d states.
  const pntfuse::InsStates ins = pntfuse::resolve_ins_block(config, context(), pntfuse::kPosition);
  geometry_.pos = ins.pos;
  geometry_.bias = -1;
  labels_ = {ins.label};
  if (config.has("bias_block")) {
    const pntfuse::NamedState bias = pntfuse::resolve_named_block(config, "bias_block", context(), "value");
    if (bias.label == ins.label) config.fail("bias_block", "expected a block other than the INS block");
    labels_.push_back(bias.label);
    geometry_.bias = ins.size + bias.index;
  }
}

std::vector<std::string> BeaconRange::block_labels() const { return labels_; }

bool BeaconRange::generate_model(const pntfuse::Measurement& measurement, const pntfuse::NavSolution& reference,
                                 const Eigen::VectorXd& x_touched, pntfuse::MeasurementModel& model) const {
  const double range = predict_range_m(geometry_, reference, x_touched, &model.H);
  // Over the beacon the line of sight, hence H, is undefined: skip the measurement.
  if (!(range - (geometry_.bias >= 0 ? x_touched(geometry_.bias) : 0.0) > 1e-3)) return false;
  model.R = sigma_m_.array().square().matrix().asDiagonal();
  pntfuse::set_measurement(*this, measurement, reference, x_touched, model);
  return true;
}

void BeaconRange::measurement_function(const pntfuse::NavSolution& reference, const Eigen::VectorXd&,
                                       const Eigen::VectorXd& x, Eigen::VectorXd& h) const {
  h.setConstant(1, predict_range_m(geometry_, reference, x, nullptr));
}

bool BeaconRange::simulate(const pntfuse::NavSolution& truth, const Eigen::VectorXd& true_touched, pntfuse::Rng& rng,
                           pntfuse::Measurement& out) const {
  out.t_s = truth.t_s;
  out.z.setConstant(1, predict_range_m(geometry_, truth, true_touched, nullptr));
  pntfuse::add_gaussian_noise(sigma_m_, rng, out.z);
  return true;
}

}  // namespace beacon
