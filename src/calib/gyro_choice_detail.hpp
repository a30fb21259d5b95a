#pragma once
// Internals shared by the gyroscope calibration (gyro_calibrator.cpp) and its model choice
// (gyro_model_choice.cpp).

#include <memory>
#include <vector>

#include "plumb/calib/gyro_calibrator.hpp"

namespace plumb::calib::detail {

/// The motions a fit made (with its Jacobian at its end, bias columns included) and the matrix
/// it ended at: a sibling takes them rather than making the same again, and starts there.
struct GyroFitMotions;

/// The calibration with the model `options` names (choose_model ignored). With
/// `held_out_deg`, also each motion's error predicted by the fit without it (NaN for the
/// motions the fit did not use). With `sibling` (the same model with the bias held), its
/// scale-only start is taken as this fit's (the same motions and bias give the same one) and
/// the motion fit starts from its fitted matrix; with `sibling_motions` (the sibling's `made`)
/// also its motions. With `made`, this fit's motions for a sibling.
GyroCalibration calibrate_gyro_one(const io::ImuLog& log, const AccelCalibration& accel,
                                   const GyroCalibrationOptions& options,
                                   std::vector<double>* held_out_deg,
                                   const GyroCalibration* sibling = nullptr,
                                   const GyroFitMotions* sibling_motions = nullptr,
                                   std::shared_ptr<const GyroFitMotions>* made = nullptr);

/// Fits every candidate `options.choice` leaves free and returns the chosen one's
/// calibration, with the table in model_choice.
GyroCalibration choose_gyro_model(const io::ImuLog& log, const AccelCalibration& accel,
                                  const GyroCalibrationOptions& options);

}  // namespace plumb::calib::detail
