#pragma once
// Internal to the gyroscope calibration: the scale-and-signs start, M = s·diag(±1, ±1, ±1), in
// closed form from the angle each motion turns about its integrated raw rates' axis
// (docs/gyro_start.md).

#include <Eigen/Core>
#include <vector>

#include "calib/gyro_motions.hpp"

namespace plumb::calib::detail {

/// M = s·diag(signs), in rad/s per input unit.
Matrix9 scaled_signs(double s, const Eigen::Vector3d& signs);

/// The start: M = s·diag(signs) in rad/s per input unit, for the used `motions` at `bias` [raw
/// units]. The signs are the set (of eight) whose closed-form scale predicts a dozen motions
/// best; the scale is then refined on all of them.
Matrix9 initial_matrix(const std::vector<Motion>& motions, const Eigen::Vector3d& bias);

}  // namespace plumb::calib::detail
