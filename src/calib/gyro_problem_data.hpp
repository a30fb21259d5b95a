#pragma once
// Internal to the gyroscope calibration: what a GyroProblem holds, and the fit of one problem
// that the public fit_gyro and the model choice share.

#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "calib/gyro_motions.hpp"
#include "calib/gyro_pose_rates.hpp"
#include "plumb/calib/gyro_problem.hpp"

namespace plumb::calib {

namespace detail {

/// The gyro bias [raw units] and its 1-sigma, as the fit holds them (unless it refines them).
struct BiasEstimate {
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();
};

/// The rates a model of one g-sensitivity integrates, and what it takes out of them.
struct GyroRates {
  bool prepared = false;  ///< built for this problem (the options asked for such a model)
  /// The bias against temperature, with H·a out of its points for the g-sensitive model.
  std::optional<BiasTemperatureLine> line;
  /// H (g-sensitive) and, with a bias linear in temperature, its slope; unset: as read.
  std::optional<RateCorrection> correction;
  BiasEstimate bias;             ///< the bias the model holds (or starts its refinement from)
  std::vector<Motion> motions;   ///< with `correction` out; empty when it is unset
  std::optional<Matrix9> start;  ///< a start on these rates (the bias linear in temperature)
};

}  // namespace detail

struct GyroProblem::Data {
  std::string source;
  GyroUnits input_units = GyroUnits::kCounts;
  bool units_assumed = false;       ///< neither the options nor the log said (counts, noted)
  bool has_temp = false;            ///< the log has a temperature column
  bool bias_temperature = false;    ///< the rates' bias follows the temperature (the options')
  std::size_t poses = 0;            ///< the accelerometer's still poses
  detail::BiasEstimate still_bias;  ///< the mean of the still start
  detail::PoseRateFit pose_rates;
  std::vector<detail::Motion> motions;  ///< of the rates as read
  /// The scale-and-signs start on the rates as read, at the still start's bias: every model's
  /// start but those whose bias follows the temperature.
  detail::Matrix9 start = detail::Matrix9::Zero();
  detail::GyroRates rates[2];  ///< [0]: plain, [1]: g-sensitive (H·a out)
};

namespace detail {

/// A candidate fitted, and each motion's error predicted by the fit made without it (NaN for a
/// motion the fit did not use; empty unless asked for); or what its fit threw.
struct CandidateFit {
  GyroCalibration calibration;
  std::vector<double> held_out_deg;
  std::exception_ptr error;
};

/// What fit_candidates fits: the models of one g-sensitivity with the bias held, fitted, or
/// both (the fitted one refines the held one's end, found even when only the fitted is asked for).
struct CandidateRequest {
  bool g_sensitive = false;
  bool held = true, fitted = false;
  bool held_out = false;  ///< also each motion's held-out error
  int solver_threads = 1;
};

/// The candidates `request` asks for, held first, each with what its fit threw if it threw
/// (a fitted bias whose held fit was refused is refined from the start instead).
std::vector<CandidateFit> fit_candidates(const GyroProblem& problem,
                                         const CandidateRequest& request,
                                         const GyroCalibrationOptions& options);

}  // namespace detail

}  // namespace plumb::calib
