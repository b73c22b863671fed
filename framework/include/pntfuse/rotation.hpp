#pragma once
// Rotation helpers. Euler angles are yaw-pitch-roll (Z-Y-X): C_b^n = Rz(yaw) Ry(pitch) Rx(roll).
#include <pntfuse/export.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace pntfuse {

// [v×], so that skew(a) * b == a.cross(b).
PNTFUSE_SDK_API Eigen::Matrix3d skew(const Eigen::Vector3d& v);
PNTFUSE_SDK_API Eigen::Matrix3d dcm_from_euler(double roll_rad, double pitch_rad, double yaw_rad);
// Returns (roll, pitch, yaw) in rad, yaw in (−π, π].
PNTFUSE_SDK_API Eigen::Vector3d euler_from_dcm(const Eigen::Matrix3d& C_b_n);
// Rotation vector → DCM (Rodrigues) and back; |log| ≤ π.
PNTFUSE_SDK_API Eigen::Matrix3d exp_so3(const Eigen::Vector3d& rotation_vector_rad);
PNTFUSE_SDK_API Eigen::Vector3d log_so3(const Eigen::Matrix3d& C);
// Nearest orthonormal matrix (removes numerical drift of a propagated DCM).
PNTFUSE_SDK_API Eigen::Matrix3d orthonormalize(const Eigen::Matrix3d& C);

// Left Jacobian of SO(3): exp(φ + δ) ≈ exp([J_l(φ) δ ×]) exp(φ) (Barfoot, "State Estimation
// for Robotics", 2017, §7.1.5). J_l(0) = I.
PNTFUSE_SDK_API Eigen::Matrix3d so3_left_jacobian(const Eigen::Vector3d& phi);
// ∂/∂ψ of exp([ψ×]) a and of exp([ψ×])ᵀ a, 3 x 3 (tilt-dependent measurement models).
PNTFUSE_SDK_API Eigen::Matrix3d d_rotate_d_psi(const Eigen::Vector3d& psi, const Eigen::Vector3d& a);
PNTFUSE_SDK_API Eigen::Matrix3d d_rotate_transposed_d_psi(const Eigen::Vector3d& psi,
                                                          const Eigen::Vector3d& a);

}  // namespace pntfuse
