#include <pntfuse/rotation.hpp>

#include <Eigen/SVD>

#include <cmath>

namespace pntfuse {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

Eigen::Matrix3d dcm_from_euler(double roll_rad, double pitch_rad, double yaw_rad) {
  const double cr = std::cos(roll_rad), sr = std::sin(roll_rad);
  const double cp = std::cos(pitch_rad), sp = std::sin(pitch_rad);
  const double cy = std::cos(yaw_rad), sy = std::sin(yaw_rad);
  Eigen::Matrix3d C;
  C << cp * cy, -cr * sy + sr * sp * cy, sr * sy + cr * sp * cy,  //
      cp * sy, cr * cy + sr * sp * sy, -sr * cy + cr * sp * sy,   //
      -sp, sr * cp, cr * cp;
  return C;
}

Eigen::Vector3d euler_from_dcm(const Eigen::Matrix3d& C) {
  const double pitch = std::asin(std::clamp(-C(2, 0), -1.0, 1.0));
  const double roll = std::atan2(C(2, 1), C(2, 2));
  const double yaw = std::atan2(C(1, 0), C(0, 0));
  return {roll, pitch, yaw};
}

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  const Eigen::Matrix3d K = skew(phi);
  if (angle < 1e-8) return Eigen::Matrix3d::Identity() + K + 0.5 * K * K;
  return Eigen::Matrix3d::Identity() + std::sin(angle) / angle * K +
         (1.0 - std::cos(angle)) / (angle * angle) * K * K;
}

Eigen::Vector3d log_so3(const Eigen::Matrix3d& C) {
  const double c = std::clamp(0.5 * (C.trace() - 1.0), -1.0, 1.0);
  const double angle = std::acos(c);
  const Eigen::Vector3d w(C(2, 1) - C(1, 2), C(0, 2) - C(2, 0), C(1, 0) - C(0, 1));
  if (angle < 1e-8) return 0.5 * w;
  if (M_PI - angle < 1e-6) {
    // Near π the antisymmetric part vanishes; take the axis from the symmetric part.
    const Eigen::Matrix3d B = 0.5 * (C + Eigen::Matrix3d::Identity());
    Eigen::Index i = 0;
    B.diagonal().maxCoeff(&i);
    Eigen::Vector3d axis = B.col(i) / std::sqrt(std::max(B(i, i), 1e-300));
    if (axis.dot(w) < 0.0) axis = -axis;
    return angle * axis.normalized();
  }
  return angle / (2.0 * std::sin(angle)) * w;
}

Eigen::Matrix3d orthonormalize(const Eigen::Matrix3d& C) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

Eigen::Matrix3d so3_left_jacobian(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  const Eigen::Matrix3d K = skew(phi);
  if (angle < 1e-5) return Eigen::Matrix3d::Identity() + 0.5 * K + K * K / 6.0;
  const double a2 = angle * angle;
  return Eigen::Matrix3d::Identity() + (1.0 - std::cos(angle)) / a2 * K +
         (angle - std::sin(angle)) / (a2 * angle) * K * K;
}

Eigen::Matrix3d d_rotate_d_psi(const Eigen::Vector3d& psi, const Eigen::Vector3d& a) {
  // exp(ψ+δ) a ≈ (I + [J_l δ ×]) exp(ψ) a  ⇒  ∂/∂ψ = −[(exp(ψ) a)×] J_l(ψ).
  return -skew(exp_so3(psi) * a) * so3_left_jacobian(psi);
}

Eigen::Matrix3d d_rotate_transposed_d_psi(const Eigen::Vector3d& psi, const Eigen::Vector3d& a) {
  // exp(ψ)ᵀ = exp(−ψ), so the chain rule on the previous form gives +[(exp(−ψ) a)×] J_l(−ψ).
  return skew(exp_so3(-psi) * a) * so3_left_jacobian(-psi);
}

}  // namespace pntfuse
