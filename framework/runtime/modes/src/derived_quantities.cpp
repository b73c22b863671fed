#include <pntfuse/runtime/covariance_mode.hpp>
#include <pntfuse/runtime/columns.hpp>
#include <pntfuse/runtime/derived_quantities.hpp>
#include <pntfuse/runtime/output.hpp>

#include <algorithm>
#include <cmath>

namespace pntfuse::runtime {

namespace {

// The joint index of "<label>.<state>" for the first block label that has all of `states`.
std::vector<Eigen::Index> navigation_states(const std::vector<std::string>& names,
                                            const std::vector<std::string>& states) {
  for (const std::string& name : names) {
    const std::size_t dot = name.find('.');
    if (dot == std::string::npos || name.substr(dot + 1) != states.front()) continue;
    const std::string label = name.substr(0, dot + 1);
    std::vector<Eigen::Index> out;
    for (const std::string& state : states) {
      const auto it = std::find(names.begin(), names.end(), label + state);
      if (it == names.end()) break;
      out.push_back(static_cast<Eigen::Index>(it - names.begin()));
    }
    if (out.size() == states.size()) return out;
  }
  return {};
}

struct DerivedQuantity {
  std::string name;
  std::vector<std::string> states;  // of the navigation block
};

const std::vector<DerivedQuantity>& derived_quantities() {
  static const std::vector<DerivedQuantity> quantities = {
      {"horizontal_position", {"pos_n", "pos_e"}},
      {"position_3d", {"pos_n", "pos_e", "pos_d"}},
      {"horizontal_velocity", {"vel_n", "vel_e"}},
      {"heading", {"tilt_d"}},
      {"along_track_position", {"pos_n", "pos_e"}},
      {"cross_track_position", {"pos_n", "pos_e"}},
      {"along_track_velocity", {"vel_n", "vel_e"}},
      {"cross_track_velocity", {"vel_n", "vel_e"}},
  };
  return quantities;
}

}  // namespace

HorizontalCovariance HorizontalCovariance::for_states(const std::vector<std::string>& state_names,
                                                      std::size_t epochs) {
  HorizontalCovariance h;
  const std::vector<Eigen::Index> idx = navigation_states(state_names, {"pos_n", "pos_e", "vel_n", "vel_e"});
  if (idx.empty()) return h;
  h.pos_n = idx[0];
  h.pos_e = idx[1];
  h.vel_n = idx[2];
  h.vel_e = idx[3];
  h.position_m2.resize(epochs);
  h.velocity_m2ps2.resize(epochs);
  h.heading_rad.resize(epochs);
  return h;
}

void HorizontalCovariance::record(Eigen::Index row, const Eigen::MatrixXd& P, const NavSolution& truth) {
  const auto r = static_cast<std::size_t>(row);
  position_m2[r] << P(pos_n, pos_n), P(pos_n, pos_e), P(pos_e, pos_n), P(pos_e, pos_e);
  velocity_m2ps2[r] << P(vel_n, vel_n), P(vel_n, vel_e), P(vel_e, vel_n), P(vel_e, vel_e);
  heading_rad[r] = std::atan2(truth.C_b_n(1, 0), truth.C_b_n(0, 0));
}

const std::vector<std::string>& derived_quantity_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const DerivedQuantity& q : derived_quantities()) out.push_back(q.name);
    return out;
  }();
  return names;
}

std::string quantity_problem(const std::vector<std::string>& state_names, const std::string& quantity) {
  if (std::find(state_names.begin(), state_names.end(), quantity) != state_names.end()) return "";
  for (const DerivedQuantity& q : derived_quantities()) {
    if (q.name != quantity) continue;
    if (navigation_states(state_names, q.states).empty())
      return "no state block has the states it needs (" + q.states.front() + ", ...)";
    return "";
  }
  std::vector<std::string> candidates = state_names;
  candidates.insert(candidates.end(), derived_quantity_names().begin(), derived_quantity_names().end());
  const std::string guess = closest_word(quantity, candidates);
  return "unknown quantity '" + quantity + "'" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
         "; expected a state column such as " + state_names.front() + " or one of horizontal_position, "
         "position_3d, horizontal_velocity, heading, along_track_position, cross_track_position, "
         "along_track_velocity, cross_track_velocity";
}

std::vector<double> quantity_series(const CovarianceResult& result, const std::string& quantity) {
  const auto epochs = static_cast<Eigen::Index>(result.t_s.size());
  std::vector<double> out(result.t_s.size());
  const auto column = std::find(result.state_names.begin(), result.state_names.end(), quantity);
  if (column != result.state_names.end()) {
    const Eigen::Index j = column - result.state_names.begin();
    for (Eigen::Index r = 0; r < epochs; ++r) out[static_cast<std::size_t>(r)] = result.sigma(r, j);
    return out;
  }
  const auto q = std::find_if(derived_quantities().begin(), derived_quantities().end(),
                              [&](const DerivedQuantity& d) { return d.name == quantity; });
  const bool along = quantity.rfind("along_track", 0) == 0;
  if (along || quantity.rfind("cross_track", 0) == 0) {
    const auto& blocks = quantity.find("position") != std::string::npos ? result.horizontal.position_m2
                                                                         : result.horizontal.velocity_m2ps2;
    for (std::size_t r = 0; r < out.size(); ++r) {
      const double heading_rad = result.horizontal.heading_rad[r];
      const Eigen::Vector2d along_axis(std::cos(heading_rad), std::sin(heading_rad));
      const Eigen::Vector2d u = along ? along_axis : Eigen::Vector2d(-along_axis.y(), along_axis.x());
      out[r] = std::sqrt(std::max(0.0, u.dot(blocks[r] * u)));
    }
    return out;
  }
  const std::vector<Eigen::Index> idx = navigation_states(result.state_names, q->states);
  for (Eigen::Index r = 0; r < epochs; ++r) {
    double variance = 0.0;
    for (const Eigen::Index j : idx) variance += result.sigma(r, j) * result.sigma(r, j);
    out[static_cast<std::size_t>(r)] = std::sqrt(variance);
  }
  return out;
}

void write_derived_csv(const std::filesystem::path& file, const CovarianceResult& result,
                       const std::vector<std::string>& quantities) {
  std::vector<std::vector<double>> series;
  for (const std::string& q : quantities) series.push_back(quantity_series(result, q));
  AtomicFile out(file);
  std::vector<std::string> header{kTimeColumn};
  header.insert(header.end(), quantities.begin(), quantities.end());
  CsvWriter csv(out.stream(), header);
  std::vector<double> row(header.size());
  for (std::size_t r = 0; r < result.t_s.size(); ++r) {
    row[0] = result.t_s[r];
    for (std::size_t q = 0; q < series.size(); ++q) row[q + 1] = series[q][r];
    csv.row(row);
  }
  out.commit();
}

}  // namespace pntfuse::runtime
