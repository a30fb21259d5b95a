#pragma once
// Internals shared by the gyroscope calibration (gyro_calibrator.cpp) and its model choice
// (gyro_model_choice.cpp).

#include <future>
#include <memory>
#include <vector>

#include "plumb/calib/gyro_calibrator.hpp"

namespace plumb::calib::detail {

/// The motions a fit made (with its Jacobian at its end, bias columns included) and the matrix
/// it ended at: a sibling takes them rather than making the same again, and starts there.
struct GyroFitMotions;

/// The scale-only start on the rates as read, and their motions: the first fit finds them, and
/// a g-sensitive fit beside it (whose own rates are corrected) takes them for its start and its
/// "before" figures (at its own bias) rather than finding them again.
struct GyroStart;

/// What a fit takes from the fits around it, and gives them.
struct GyroShare {
  /// The same model with the bias held, fitted: its scale-only start is taken as this fit's
  /// (the same motions and bias give the same one) and the motion fit starts from its matrix.
  const GyroCalibration* sibling = nullptr;
  const GyroFitMotions* sibling_motions = nullptr;        ///< the sibling's `made`: its motions too
  std::shared_ptr<const GyroFitMotions>* made = nullptr;  ///< this fit's, for a sibling
  /// Set to this fit's start (null when it has none to give: it failed first, or its rates are
  /// corrected), as soon as it is found.
  std::promise<std::shared_ptr<const GyroStart>>* start_out = nullptr;
  std::shared_future<std::shared_ptr<const GyroStart>> start_in;  ///< another fit's start_out
  /// Threads for each solve's evaluations: one for every fit of a choice that runs two chains
  /// (each thread a solve starts is a new one, and the chains mostly run side by side; a chain
  /// that outlasts the other leaves a core idle meanwhile).
  int solver_threads = 2;
};

/// The calibration with the model `options` names (choose_model ignored). With
/// `held_out_deg`, also each motion's error predicted by the fit without it (NaN for the
/// motions the fit did not use).
GyroCalibration calibrate_gyro_one(const io::ImuLog& log, const AccelCalibration& accel,
                                   const GyroCalibrationOptions& options,
                                   std::vector<double>* held_out_deg, const GyroShare& share = {});

/// Fits every candidate `options.choice` leaves free and returns the chosen one's
/// calibration, with the table in model_choice.
GyroCalibration choose_gyro_model(const io::ImuLog& log, const AccelCalibration& accel,
                                  const GyroCalibrationOptions& options);

}  // namespace plumb::calib::detail
