#include "magnetic_anomaly.hpp"

#include <pntfuse/earth.hpp>

#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace pntfuse::sensors {

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

struct Prediction {
  double value_nT;
  Eigen::Vector2d d_dne_nT_per_m;  // ∂map/∂north, ∂map/∂east at the sampled point
};

// Map at the position offset by −δp (N, E) from `reference`; gradient wrt north/east metres in
// the chart of offset_position (radii at the reference), so it is the exact derivative of the value.
std::optional<Prediction> predict(const anomaly::Map& map, const NavSolution& reference,
                                  const Eigen::Vector2d& dp_ne_m) {
  const earth::Geodetic p = earth::offset_position(reference, Eigen::Vector3d(-dp_ne_m.x(), -dp_ne_m.y(), 0.0));
  const std::optional<anomaly::MapSample> s = map.sample(p.lat_rad * kRadToDeg, p.lon_rad * kRadToDeg);
  if (!s) return std::nullopt;
  const double RN = earth::meridian_radius_m(reference.lat_rad) + reference.alt_m;
  const double RE = earth::transverse_radius_m(reference.lat_rad) + reference.alt_m;
  return Prediction{s->value_nT,
                    {s->d_dlat_nT_per_deg * kRadToDeg / RN,
                     s->d_dlon_nT_per_deg * kRadToDeg / (RE * std::cos(reference.lat_rad))}};
}

}  // namespace

void MagneticAnomalyProcessor::configure(const ConfigNode& config) {
  sigma_nT_ = config.positive_vector("sigma", 1);
  const std::string method = config.string("interpolation", "bicubic");
  if (method != "bilinear" && method != "bicubic")
    config.fail("interpolation", "expected bilinear or bicubic, got '" + method + "'");
  ins_ = resolve_ins_block(config, context(), kPosition);
  n_touched_ = ins_.size;
  if (config.has("bias_block")) {
    const NamedState bias = resolve_named_block(config, "bias_block", context(), "value");
    if (bias.label == ins_.label) config.fail("bias_block", "expected a block other than the INS block");
    bias_label_ = bias.label;
    n_touched_ += bias.block_size;
    bias_index_ = ins_.size + bias.index;
  }
  const std::filesystem::path file = config.path("map");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    config.fail("map", "cannot open map file '" + file.string() + "'");
  map_ = std::make_shared<const anomaly::Map>(
      anomaly::read_esri_ascii(file),
      method == "bilinear" ? anomaly::Interpolation::bilinear : anomaly::Interpolation::bicubic);
}

std::vector<std::string> MagneticAnomalyProcessor::block_labels() const {
  if (bias_label_.empty()) return {ins_.label};
  return {ins_.label, bias_label_};
}

bool MagneticAnomalyProcessor::generate_model(const Measurement& measurement, const NavSolution& reference,
                                              const Eigen::VectorXd& x_touched, MeasurementModel& model) const {
  const std::optional<Prediction> at_estimate = predict(*map_, reference, dp_ne(x_touched));
  if (!at_estimate) return false;
  model.H.setZero(1, n_touched_);
  model.H(0, ins_.pos[0]) = -at_estimate->d_dne_nT_per_m.x();
  model.H(0, ins_.pos[1]) = -at_estimate->d_dne_nT_per_m.y();
  if (bias_index_ >= 0) model.H(0, bias_index_) = 1.0;
  model.R.setConstant(1, 1, sigma_nT_[0] * sigma_nT_[0]);
  if (measurement.z.size() == 0) {
    model.z.resize(0);
    model.h.resize(0);
    return true;
  }
  model.z = measurement.z;
  model.h.setConstant(1, at_estimate->value_nT + bias(x_touched));
  return true;
}

// Sigma points that leave the map fall back to the linearization about the estimate x̂.
void MagneticAnomalyProcessor::measurement_function(const NavSolution& reference, const Eigen::VectorXd& x_hat,
                                                    const Eigen::VectorXd& x, Eigen::VectorXd& h) const {
  if (const std::optional<Prediction> p = predict(*map_, reference, dp_ne(x))) {
    h.setConstant(1, p->value_nT + bias(x));
    return;
  }
  const std::optional<Prediction> at_estimate = predict(*map_, reference, dp_ne(x_hat));
  if (!at_estimate)
    throw std::domain_error(label() + ": the estimate the model was linearized about is off the map");
  const Eigen::Vector2d d_ne = dp_ne(x) - dp_ne(x_hat);
  h.setConstant(1, at_estimate->value_nT + bias(x) - at_estimate->d_dne_nT_per_m.dot(d_ne));
}

bool MagneticAnomalyProcessor::simulate(const NavSolution& truth, const Eigen::VectorXd& true_touched, Rng& rng,
                                        Measurement& out) const {
  const std::optional<anomaly::MapSample> s =
      map_->sample(truth.lat_rad * kRadToDeg, truth.lon_rad * kRadToDeg);
  if (!s) return false;
  out.t_s = truth.t_s;
  out.z.setConstant(1, s->value_nT + bias(true_touched));
  add_gaussian_noise(sigma_nT_, rng, out.z);
  return true;
}

}  // namespace pntfuse::sensors
