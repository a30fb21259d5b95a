#pragma once
// Internal to the accelerometer calibrator: the still-pose path of calibrate_accel and the
// one that adds (or replaces it by) the quasi-static samples of the motion
// (accel_data.cpp).

#include "plumb/calib/accel_calibrator.hpp"

namespace plumb::calib::detail {

/// The still start, the threshold sweep and the fit on the still poses. Throws DataError.
AccelCalibration calibrate_accel_from_poses(const io::ImuLog& log,
                                            const AccelCalibrationOptions& options);

/// calibrate_accel for AccelCalibrationOptions::data other than kPoses.
AccelCalibration calibrate_accel_with_motion(const io::ImuLog& log,
                                             const AccelCalibrationOptions& options);

}  // namespace plumb::calib::detail
