#pragma once
/// @file
/// The gyroscope calibration as a problem built once and fits that are pure functions of it.
/// The problem holds what every candidate model needs from the log and the accelerometer
/// calibration, found once: the motions between consecutive still poses with their gravity
/// directions and their rates ready for integration (as read and, for the models that take
/// something out of them first, corrected), the still start's bias, the still poses' rates
/// against the specific force and against temperature, and the scale-and-signs start. A fit
/// reads the problem and returns a calibration; fits of one problem may run side by side.
///
///     const calib::GyroProblem problem(log, accel, options);
///     const auto matrix = calib::fit_gyro(problem, {}, options);
///     const auto g = calib::fit_gyro(problem, {.g_sensitive = true}, options);

#include <memory>
#include <string>

#include "plumb/calib/gyro_calibrator.hpp"

namespace plumb::calib {

/// The gyroscope model a fit makes (the fields GyroCalibrationOptions also has, which the spec
/// overrides).
struct GyroModelSpec {
  bool g_sensitive = false;       ///< also the g-sensitivity G: w = M·(raw − b) − G·a
  bool fit_bias = false;          ///< refine the bias with the motions (else held at its estimate)
  bool bias_temperature = false;  ///< the bias linear in temperature
  /// The model `options` name (its choose_model ignored).
  static GyroModelSpec of(const GyroCalibrationOptions& options);
  /// "matrix", "g-sensitive + fitted bias", ... (what the model-choice table names it).
  [[nodiscard]] std::string name() const;
};

/// What every gyroscope fit of one log against one accelerometer calibration needs, found once.
/// Immutable once built; copies share it.
class GyroProblem {
 public:
  /// Builds the problem for the models `options` may ask for: the rates with H·a taken out are
  /// prepared when a g-sensitive model is asked for or chosen among, the rates with the
  /// temperature drift taken out with options.bias_temperature. Throws InputError when the log
  /// has no gyroscope columns. A fit the data cannot support is refused by fit_gyro.
  GyroProblem(const io::ImuLog& log, const AccelCalibration& accel,
              const GyroCalibrationOptions& options);

  /// The log's name, as refusals quote it.
  [[nodiscard]] const std::string& source() const;
  /// How many motions lie between the still poses (used or not).
  [[nodiscard]] std::size_t motions() const;

  struct Data;  ///< the problem's contents (src/calib/gyro_problem_data.hpp)
  [[nodiscard]] const Data& data() const { return *data_; }

 private:
  std::shared_ptr<const Data> data_;
};

/// The calibration with the model `spec` (the other settings from `options`; choose_model
/// ignored). A fitted bias is refined from where the fit with the bias held ends, so it is the
/// same whether fitted alone or among the model choice's candidates. Throws DataError when the
/// motions cannot support the fit, and std::logic_error when `problem` was built without the
/// rates `spec` needs.
GyroCalibration fit_gyro(const GyroProblem& problem, const GyroModelSpec& spec,
                         const GyroCalibrationOptions& options);

/// Fits every candidate `options.choice` leaves free (independently, up to options.num_threads
/// at once) and returns the chosen one's calibration, with the table in model_choice. Throws
/// what the simplest candidate's fit throws.
GyroCalibration choose_gyro_model(const GyroProblem& problem,
                                  const GyroCalibrationOptions& options);

}  // namespace plumb::calib
