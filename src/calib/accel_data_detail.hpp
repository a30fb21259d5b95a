#pragma once
// Internal to the accelerometer calibrator: the still-pose path of calibrate_accel and the
// one that adds (or replaces it by) the quasi-static samples of the motion
// (accel_data.cpp).

#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "plumb/calib/accel_calibrator.hpp"

namespace plumb::calib::detail {

/// The fit's options from the calibration's: the input units given, the log's, or detected
/// from the |a| of a reference that `reference_norm` gives (computed only then), noted as
/// "(`reference` |a| = …)"; the output units given, else g for counts, else the input's.
AccelFitOptions fit_options(const io::ImuLog& log, const AccelCalibrationOptions& options,
                            const std::function<double()>& reference_norm,
                            std::string_view reference, AccelCalibration& out);

/// Adds a decision to `out`'s diagnostics (a note about the accelerometer).
void add_note(AccelCalibration& out, DiagnosticCode code, std::string message,
              std::vector<std::pair<std::string, double>> values = {});

/// The still start, the threshold sweep and the fit on the still poses. Throws DataError.
AccelCalibration calibrate_accel_from_poses(const io::ImuLog& log,
                                            const AccelCalibrationOptions& options);

/// calibrate_accel for AccelCalibrationOptions::data other than kPoses.
AccelCalibration calibrate_accel_with_motion(const io::ImuLog& log,
                                             const AccelCalibrationOptions& options);

}  // namespace plumb::calib::detail
