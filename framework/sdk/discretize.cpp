#include <pntfuse/discretize.hpp>

#include <unsupported/Eigen/MatrixFunctions>

namespace pntfuse {

// Van Loan (1978): exp([[-F, Qc], [0, Fᵀ]] Δt) = [[·, Φ⁻¹ Qd], [0, Φᵀ]].
void discretize(const ContinuousModel& model, double dt_s, bool split_noise, DiscreteDynamics& out) {
  const Eigen::Index n = model.F.rows();
  Eigen::MatrixXd Qc = Eigen::MatrixXd::Zero(n, n);
  for (const NoiseTerm& term : model.noise) Qc += term.Q;

  auto van_loan = [&](const Eigen::MatrixXd& Q, Eigen::MatrixXd* Phi) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
    A.topLeftCorner(n, n) = -model.F * dt_s;
    A.topRightCorner(n, n) = Q * dt_s;
    A.bottomRightCorner(n, n) = model.F.transpose() * dt_s;
    const Eigen::MatrixXd E = A.exp();
    const Eigen::MatrixXd Phi_k = E.bottomRightCorner(n, n).transpose();
    if (Phi) *Phi = Phi_k;
    Eigen::MatrixXd Qd = Phi_k * E.topRightCorner(n, n);
    return Eigen::MatrixXd(0.5 * (Qd + Qd.transpose()));
  };

  out.Qd = van_loan(Qc, &out.Phi);
  if (split_noise) {
    out.Qd_terms.resize(model.noise.size());
    for (std::size_t i = 0; i < model.noise.size(); ++i) {
      out.Qd_terms[i].source = model.noise[i].source;
      out.Qd_terms[i].Q = van_loan(model.noise[i].Q, nullptr);
    }
  }
}

}  // namespace pntfuse
