#pragma once
/// @file
/// The calibration file, `format: plumb-calibration/1` (YAML). One block per sensor, each
/// with the units of the raw readings its parameters apply to, the parameters, and
/// optionally the fit that produced them and 1-sigma uncertainties:
///
///     format: plumb-calibration/1
///     accelerometer:
///       model: seed9
///       input_units: counts        # units of the raw readings the parameters apply to
///       output_units: m/s^2
///       bias: [bx, by, bz]         # input units
///       scale: [sx, sy, sz]        # S
///       nonorthogonality: [t_yx, t_zx, t_zy]   # T below the diagonal
///       matrix: [[..],[..],[..]]   # T·S: calibrated = matrix (raw - bias)
///       sigma: {bias: [..], scale: [..], nonorthogonality: [..]}
///       fit: {poses: 38, rmse_before: .., rmse_after: .., units: m/s^2}
///
/// An extended model (`model: quadratic | asymmetric | temperature`, see accel_model.hpp)
/// adds its terms, and its sigma the same keys:
///
///       quadratic: [q_x, q_y, q_z]             # 1/output unit
///       asymmetry: [a_x, a_y, a_z]             # scale s(1+a) above zero, s(1-a) below
///       asymmetry_width: 0.02                  # output units (0.02 g)
///       reference_temperature: 31.2            # degC
///       bias_temperature: [..]                 # input units per K
///       scale_temperature: [..]                # 1/K
///
/// Files are written atomically (a temporary file renamed into place), never over an input.

#include <optional>
#include <string>
#include <vector>

#include "plumb/models/accel_model.hpp"
#include "plumb/models/gyro_model.hpp"
#include "plumb/models/mag_model.hpp"

namespace plumb::io {

inline constexpr const char* kCalibrationFormat = "plumb-calibration/1";

struct AccelFitInfo {
  std::size_t poses = 0;
  double rmse_before = 0.0;       ///< RMSE of |a| − g over the pose means before [units]
  double rmse_after = 0.0;        ///< and after
  std::string before_model;       ///< "identity" or "sphere fit"
  double gravity = 0.0;           ///< |g| fitted to [units]
  double threshold_factor = 0.0;  ///< still threshold used (× still-start variance)
  AccelUnits units = AccelUnits::kG;
  /// Leave-one-pose-out RMSE of |a| − g [units], when it was computed.
  std::optional<double> rmse_held_out;
};

struct AccelBlock {
  models::AccelModel model;
  std::optional<models::AccelModel::Params> sigma;  ///< 1-sigma, AccelModel::Params order
  std::optional<AccelFitInfo> fit;
  /// 1-sigma of the extended model's extra parameters (AccelModel::extra_params() order).
  std::optional<Eigen::VectorXd> extra_sigma;
};

struct GyroFitInfo {
  std::size_t motions = 0;
  double residual_before_deg = 0.0;  ///< RMS gravity-prediction error before [deg]
  double residual_after_deg = 0.0;   ///< and after [deg]
};

struct GyroBlock {
  models::GyroModel model;
  std::optional<models::GyroModel::Params> sigma;  ///< 1-sigma, GyroModel::Params order
  std::optional<GyroFitInfo> fit;
  std::optional<Eigen::Matrix3d> g_sensitivity_sigma;  ///< 1-sigma of model.g_sensitivity
  std::optional<Eigen::Vector3d> bias_temp_sigma;      ///< 1-sigma of model.bias_temp
};

/// How the magnetometer block was fitted (`fit:` in the `magnetometer:` block).
struct MagFitInfo {
  std::size_t samples = 0;   ///< magnetometer samples fitted
  std::size_t rejected = 0;  ///< spikes beyond the robust threshold
  double rmse_before = 0.0;  ///< RMS of |m| − r under a sphere fit [% of the field]
  double rmse_after = 0.0;   ///< and under the calibration [% of the field]
  double coverage = 0.0;     ///< fraction of icosphere directions sampled [1]
};

/// The `magnetometer:` block:
///
///     magnetometer:
///       input_units: counts
///       offset: [hx, hy, hz]         # h, input units
///       matrix: [[..],[..],[..]]     # A, or R_a_m·A when aligned
///       field_norm: 1                # |calibrated field| = |matrix (raw - offset)|
///       aligned_to_accelerometer: true
///       dip_deg: 64.1                # when aligned
///       sigma: {offset: [..], matrix: [[..],[..],[..]], rotation_deg: [..], dip_deg: ..}
///       fit: {samples: .., rejected: .., rmse_before: .., rmse_after: .., coverage: ..}
///
/// `sigma` holds 1-sigma values in the parameters' order and units; `rotation_deg` (the
/// alignment's, about the accelerometer frame's x, y, z) and `dip_deg` only when aligned.
struct MagSigma {
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< of h [input units]
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Zero();  ///< of matrix, entry by entry
  /// Of the rotation R_a_m = Exp(δθ)·R̂ about the accelerometer frame's axes [deg].
  std::optional<Eigen::Vector3d> rotation_deg;
  std::optional<double> dip_deg;  ///< of dip_deg [deg]
};

struct MagBlock {
  models::MagModel model;
  std::optional<double> dip_deg;  ///< inclination found by the alignment [deg]
  std::optional<MagFitInfo> fit;
  std::optional<MagSigma> sigma;  ///< 1-sigma of the parameters
};

struct CalibrationFile {
  std::optional<AccelBlock> accelerometer;
  std::optional<GyroBlock> gyroscope;
  std::optional<MagBlock> magnetometer;
  std::string generator;  ///< "plumb 0.1.0", informational
};

/// The file's text.
std::string to_yaml(const CalibrationFile& file);
/// Parses a calibration file's text; `source` names it in errors. Throws InputError naming
/// the key that is missing, unknown or malformed.
CalibrationFile parse_calibration(const std::string& text, const std::string& source);
/// Reads and parses a calibration file.
CalibrationFile read_calibration(const std::string& path);

/// Writes `content` to `path` through a temporary file in the same folder and a rename, so a
/// reader never sees half a file. Refuses (InputError) when `path` is one of `inputs`.
void write_file_atomic(const std::string& path, const std::string& content,
                       const std::vector<std::string>& inputs = {});

}  // namespace plumb::io
