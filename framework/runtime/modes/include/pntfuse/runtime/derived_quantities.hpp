#pragma once
// Quantities derived from a covariance run's σ and N/E covariance blocks (docs/studies.md
// "Quantities"): horizontal and 3-D position, horizontal velocity, heading, and along-track /
// cross-track position and velocity projected on the truth's heading with the cross terms.
#include <pntfuse/runtime/columns.hpp>
#include <pntfuse/types.hpp>

#include <Eigen/Core>

#include <filesystem>

#include <string>
#include <vector>

namespace pntfuse::runtime {

struct CovarianceResult;

// The full 2x2 north/east covariance of position and of velocity per epoch, of the first state
// block with pos_n, pos_e, vel_n, vel_e states (empty when there is none), and the truth's
// heading there (its body x axis in the N/E plane), for along/cross-track projections.
struct HorizontalCovariance {
  Eigen::Index pos_n = -1, pos_e = -1, vel_n = -1, vel_e = -1;  // joint state indices
  std::vector<Eigen::Matrix2d> position_m2;
  std::vector<Eigen::Matrix2d> velocity_m2ps2;
  std::vector<double> heading_rad;

  static HorizontalCovariance for_states(const std::vector<std::string>& state_names, std::size_t epochs);
  bool recorded() const { return pos_n >= 0; }
  void record(Eigen::Index row, const Eigen::MatrixXd& P, const NavSolution& truth);
};

// Names of the derived quantities, in documentation order.
const std::vector<std::string>& derived_quantity_names();

// Why `quantity` (a state column like ins.tilt_d or a derived quantity name) cannot be computed
// from runs with these state names; "" when it can.
std::string quantity_problem(const std::vector<std::string>& state_names, const std::string& quantity);

// The 1-σ of `quantity` per epoch of `result`. quantity_problem() must be "".
std::vector<double> quantity_series(const CovarianceResult& result, const std::string& quantity);

// derived.csv (output.derived of a covariance run): t, then each named quantity's 1-σ.
void write_derived_csv(const std::filesystem::path& file, const CovarianceResult& result,
                       const std::vector<std::string>& quantities);

}  // namespace pntfuse::runtime
