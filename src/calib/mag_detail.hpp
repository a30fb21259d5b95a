#pragma once
// Internal to the magnetometer calibration: what its ellipsoid fit (mag_ellipsoid_fit.cpp),
// its alignment to the accelerometer (mag_alignment.cpp) and their whole (mag_calibrator.cpp)
// share.

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "plumb/calib/mag_calibrator.hpp"

namespace plumb::calib::detail {

// Dot-product residual of the alignment: ĝᵀ·R·m̂ − s, R from a unit quaternion (x, y, z, w).
struct DipResidual {
  Eigen::Vector3d down, field;
  template <typename T>
  bool operator()(const T* q, const T* s, T* r) const {
    const Eigen::Quaternion<T> Q(q[3], q[0], q[1], q[2]);
    const Eigen::Matrix<T, 3, 1> v = Q * field.cast<T>();
    r[0] = down.cast<T>().dot(v) - s[0];
    return true;
  }
};

// 1.4826 × the median of |r|: the standard deviation of Gaussian residuals, unmoved by
// a few spikes.
double robust_sigma(const std::vector<double>& r);

/// The robust loss `loss` at `scale` (a new object, for Ceres to own).
ceres::LossFunction* make_loss(MagCalibrationOptions::Loss loss, double scale);

/// Levenberg–Marquardt to tight tolerances, dense normal Cholesky: the fits are small.
ceres::Solver::Options solver_options(int max_iterations);

// Worst sqrt(n·[(JᵀJ)⁻¹]_kk) over the parameters (infinite when JᵀJ is singular), with
// the inverse information for the covariance.
double amplification(const Eigen::MatrixXd& J, Eigen::MatrixXd* info_inv,
                     std::vector<double>* per_param = nullptr);

// The rotation's and the dip's 1-sigma from the alignment's covariance.
void set_alignment_sigmas(MagAlignment& a);

// The symmetric basis matrix of the upper-triangle entry k (a_xx, a_xy, a_xz, a_yy, a_yz,
// a_zz): an off-diagonal entry sits in both of its places.
Eigen::Matrix3d sym_basis(int k);

// The symmetric matrix of an upper triangle (a_xx, a_xy, a_xz, a_yy, a_yz, a_zz).
Eigen::Matrix3d sym_from_upper(const std::array<double, 6>& a);

// Adds a diagnostic about the magnetometer to `s`.
void add(MagCalibration& s, DiagnosticCode code, Severity severity, std::string message,
         std::vector<std::pair<std::string, double>> values = {});

}  // namespace plumb::calib::detail
