#pragma once
// Internal to the gyroscope calibration: what the still poses' mean rates say about the bias,
// against the specific force (g-sensitivity) and against temperature.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "calib/gyro_motions.hpp"

namespace plumb::calib::detail {

/// The still poses' mean raw rates against their calibrated specific force, rate_p = b + H·a_p,
/// by least squares (every pose counts once: the pose means scatter by the bias instability
/// more than by white noise, which the sample counts would suggest). Earth's rotation
/// (7.3e-5 rad/s) rides on every pose; it is far below what MEMS g-sensitivity reaches.
struct PoseRateFit {
  Eigen::Vector3d b = Eigen::Vector3d::Zero();        ///< [raw units]
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();        ///< [raw units per m/s²]
  Eigen::Matrix3d H_sigma = Eigen::Matrix3d::Zero();  ///< 1-sigma of H
  Eigen::Vector3d b_sigma = Eigen::Vector3d::Zero();  ///< 1-sigma of b
  double ss_constant = 0.0, ss_linear = 0.0;          ///< [raw units², over all axes]
  std::size_t poses = 0;
  bool determined = false;  ///< gravity spread over all three axes
};

/// The fit above; `mps2`: raw accelerometer reading at its temperature -> m/s².
PoseRateFit fit_pose_rates(const std::vector<detect::StillPose>& poses, const AccelToFrameAt& mps2);

/// The evidence on g-sensitivity in output units, `to_out` output units per raw unit.
GyroCalibration::PoseRates pose_rate_evidence(const PoseRateFit& pr, double to_out);

/// Bias against temperature, from the still intervals: the still start `ss` in 5 s pieces and
/// every later pose, each a point (mean temperature, mean rate − H·a, the g-sensitive part out
/// when `correction` has H), fitted by a line per axis. Unset without a temperature column, with
/// fewer than 3 points or a span under 0.5 K.
std::optional<BiasTemperatureLine> bias_temperature_line(
    const io::ImuLog& log, const detect::SampleRange& ss,
    const std::vector<detect::StillPose>& poses, const RateCorrection* correction);

}  // namespace plumb::calib::detail
