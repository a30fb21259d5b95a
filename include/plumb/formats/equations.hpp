#pragma once
/// @file
/// The correction written out as one equation per output axis, in the seed's expanded form
/// with the bias folded into the offset:
///
///     ACC_fx = 1.0064*acc_nx - 0.0009
///     ACC_fy = -0.0157*acc_nx + 0.9969*acc_ny + 0.0052
///
/// (`acc_n*` the raw reading, `ACC_f*` the calibrated one.)

#include <Eigen/Core>
#include <string>
#include <vector>

#include "plumb/models/accel_model.hpp"
#include "plumb/models/gyro_model.hpp"

namespace plumb::formats {

/// An affine map y = A·x + c written as equations `out_prefix + "x" = ...` over the inputs
/// `in_prefix + "x"`. `decimals` < 0 picks 4 significant decimals relative to the largest
/// coefficient of each row (4 for coefficients near 1, as the seed prints them).
std::vector<std::string> affine_equations(const Eigen::Matrix3d& A, const Eigen::Vector3d& c,
                                          const std::string& out_prefix,
                                          const std::string& in_prefix, int decimals = -1);

/// The accelerometer correction: A = T·S, c = −T·S·b. An extended model (not linear) is
/// written in steps: each axis's scaled reading `acc_s*` with its extra term (`temp` the
/// temperature in degC for the temperature model), then `ACC_f* = T·acc_s`.
std::vector<std::string> accel_equations(const models::AccelModel& m, int decimals = -1);
/// The gyroscope correction: A = M, c = −M·b; a g-sensitive model adds −G·a terms over the
/// calibrated accelerometer `ACC_f*`, whose units are `accel_to_mps2` m/s² each.
/// A bias that follows the temperature adds `+ c*(temp - T0)` to each row (temp in degC).
std::vector<std::string> gyro_equations(const models::GyroModel& m, int decimals = -1,
                                        double accel_to_mps2 = 1.0);
/// The same without the temperature term (the bias at the reference temperature).
std::vector<std::string> gyro_equations_at_reference(const models::GyroModel& m, int decimals = -1,
                                                     double accel_to_mps2 = 1.0);

}  // namespace plumb::formats
