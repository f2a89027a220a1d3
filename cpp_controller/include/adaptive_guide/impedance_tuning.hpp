// Impedance tuning (paper Sec. II-B, eqs. 4-9): the translational stiffness and damping of the
// Cartesian impedance controller are shaped as an ellipsoid whose axes follow the motion of the
// equilibrium. ROS-free, header-only, fixed-size Eigen: no heap allocation.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace adaptive_guide {

/// Motion axes U = [a_x, a_y, a_z] of the impedance ellipsoid (eqs. 5-8).
///
/// a_x = x_d,t - x_d,t-1 (eq. 6) is the motion of the translational equilibrium over one
/// control cycle, a_y = [-a_x(y), a_x(x), 0] (eq. 7) is horizontal and orthogonal to it, and
/// a_z = a_x x a_y (eq. 8). When the equilibrium does not move, or moves (almost) straight up
/// or down, a_y degenerates and the basis is undefined: the previous U is kept, so the
/// ellipsoid never flips on noise. The initial U is the identity (the arm base axes).
class MotionAxes {
 public:
  /// @param min_step_m minimum horizontal motion of the equilibrium in one cycle [m] for a
  ///        new basis to be computed (|a_y| = horizontal norm of a_x).
  explicit MotionAxes(double min_step_m = 1e-7) : min_step_m_(min_step_m) { reset(); }

  void reset() { U_.setIdentity(); }

  void setMinStep(double min_step_m) { min_step_m_ = min_step_m; }
  double minStep() const { return min_step_m_; }

  /// Update U from the equilibrium displacement of this cycle [m]. Returns true if U changed.
  bool update(const Eigen::Vector3d& a_x) {
    const Eigen::Vector3d a_y(-a_x.y(), a_x.x(), 0.0);  // eq. 7
    const double horizontal = a_y.norm();               // = |a_x| projected on the ground
    if (!(horizontal > min_step_m_)) {
      return false;  // no motion or vertical motion: keep the last U
    }
    const Eigen::Vector3d a_z = a_x.cross(a_y);  // eq. 8
    U_.col(0) = a_x.normalized();                // eq. 5, hats: normalised columns
    U_.col(1) = a_y / horizontal;
    U_.col(2) = a_z.normalized();
    return true;
  }

  /// The orthonormal, right-handed basis U (columns a_x, a_y, a_z) in the arm base frame.
  const Eigen::Matrix3d& basis() const { return U_; }

 private:
  double min_step_m_;
  Eigen::Matrix3d U_;
};

/// K = U diag(k) U^T (eq. 4 with eq. 9). k_i >= 0 along the columns of U.
inline void shapeStiffness(const Eigen::Matrix3d& U, const Eigen::Vector3d& k, Eigen::Matrix3d& K) {
  K.noalias() = U * k.asDiagonal() * U.transpose();
}

/// d_i = 2 zeta sqrt(k_i) (Sec. II-B, after eq. 9; Albu-Schaeffer et al. 2003).
inline Eigen::Vector3d dampingFromStiffness(const Eigen::Vector3d& k, double zeta) {
  return (2.0 * zeta) * k.cwiseMax(0.0).cwiseSqrt();
}

}  // namespace adaptive_guide
