#pragma once
/// @file
/// Kalibr, read and written: its IMU noise file and the intrinsics of its IMU models.
///
/// The noise file.
/// Kalibr's IMU noise file (`imu.yaml`, read by kalibr_calibrate_imu_camera --imu and by
/// OpenVINS, VINS and ORB-SLAM3 configs), with Kalibr's keys exactly:
///
///     accelerometer_noise_density: ..   # [m/s^2/sqrt(Hz)]  continuous-time white noise
///     accelerometer_random_walk: ..     # [m/s^3/sqrt(Hz)]  continuous-time bias random walk
///     gyroscope_noise_density: ..       # [rad/s/sqrt(Hz)]
///     gyroscope_random_walk: ..         # [rad/s^2/sqrt(Hz)]
///     rostopic: /imu0
///     update_rate: 200.0                # [Hz]
///
/// Kalibr takes one figure per sensor; plumb writes the largest of the three axes (the
/// conservative choice) and lists every axis, the discrete-time sigmas
/// (σ_d = σ_c·√rate, σ_bd = σ_b/√rate) and how they were found in comments.

///
/// The intrinsics.
/// Export to Kalibr: its `imu.yaml` (the noise file `kalibr_calibrate_imu_camera --imu` reads)
/// with the intrinsics of Kalibr's `scale-misalignment` IMU model in the keys Kalibr's results
/// use (`model`, `accelerometers: {M}`, `gyroscopes: {M, A, C_gyro_i}`).
///
/// Kalibr's model runs the other way from plumb's: it predicts the measurement from the true
/// value, in SI units (IMU messages in m/s² and rad/s),
///
///     a_meas = M_accel · a_true + b_a                         M_accel lower-triangular
///     w_meas = M_gyro · C_gyro_i · w_true + A · a + b_g        M_gyro lower-triangular
///
/// with `a_true`, `w_true` in the IMU frame i (Kalibr's IMU frame, which is plumb's calibrated
/// accelerometer frame) and C_gyro_i the rotation from the IMU frame into the gyro frame. A is
/// the g-sensitivity (plumb does not model it: zero). plumb calibrates raw → true,
/// a = T·S·(a_raw − b), w = M·(w_raw − b_g), so with k_in, k_out the factors of the input and
/// output units to SI:
///
///     M_accel = (k_in/k_out) · (T·S)⁻¹                 b_a = k_in · b
///     M_gyro · C_gyro_i = (k_in/k_out) · M⁻¹           b_g = k_in · b_g(plumb)
///
/// split exactly by an LQ factorisation (the QR of M⁻ᵀ, diagonal of M_gyro made positive; a
/// reflected triad keeps C_gyro_i a proper rotation and puts the sign in M_gyro's last
/// diagonal element). Kalibr estimates its biases as time-varying splines and stores none: the
/// biases go into comments.
///
/// Only physical input units can be expressed (Kalibr sees m/s² and rad/s messages); a
/// calibration in raw counts is refused with what to do instead.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "plumb/models/imu_calibration.hpp"
#include "plumb/models/noise_model.hpp"

namespace plumb::formats {

/// A noise file's contents: the measured noise (its largest axis in Kalibr's keys, every axis
/// in comments) and the keys Kalibr needs beside it.
struct KalibrImuNoise {
  models::MeasuredImuNoise noise;            ///< continuous-time, SI units
  std::string rostopic = "/imu0";            ///< the IMU topic Kalibr reads
  std::vector<std::string> header_comments;  ///< lines for the top of the file (no '#')
};

/// The file's text. A sensor that is absent is written as a comment, keys left out.
std::string to_kalibr_yaml(const KalibrImuNoise& noise);

/// Writes the file atomically (write_file_atomic), refusing to overwrite an input.
void write_kalibr_yaml(const std::string& path, const KalibrImuNoise& noise,
                       const std::vector<std::string>& inputs = {});

/// Kalibr's scale-misalignment intrinsics, SI units.
struct KalibrIntrinsics {
  Eigen::Matrix3d M_accel;   ///< a_meas = M_accel·a_true + b_a, lower-triangular [1]
  Eigen::Vector3d b_accel;   ///< b_a [m/s²], the bias in the measurement's frame
  Eigen::Matrix3d M_gyro;    ///< lower-triangular [1]
  Eigen::Matrix3d C_gyro_i;  ///< rotation: IMU (accelerometer) frame → gyro frame
  Eigen::Matrix3d A;         ///< g-sensitivity [(rad/s)/(m/s²)], zero
  Eigen::Vector3d b_gyro;    ///< b_g [rad/s]
};

/// The intrinsics of a calibration with both an accelerometer and a gyroscope block in
/// physical input units. Throws InputError (one line saying what to do) otherwise; `source`
/// names the calibration in the message.
KalibrIntrinsics kalibr_intrinsics(const models::ImuCalibration& file, const std::string& source);

/// What a Kalibr noise file holds (`plumb noise -o imu.yaml`, or any Kalibr imu.yaml; keys at
/// the top level or under `imu0:`): its noise keys as the model, and its topic. A key the
/// file does not hold stays unset.
struct KalibrNoiseFile {
  models::ImuNoiseModel noise;          ///< the four noise keys and update_rate
  std::optional<std::string> rostopic;  ///< the IMU topic
};

/// Parses a noise file's text; `source` names it in errors (InputError).
KalibrNoiseFile parse_kalibr_noise(const std::string& text, const std::string& source);
/// Reads and parses a noise file (InputError naming `path`).
KalibrNoiseFile read_kalibr_noise(const std::string& path);

/// The imu.yaml text. Without `noise` (or for keys it lacks) the noise keys are written as
/// comments telling the user to run `plumb noise`. `source` names the calibration.
std::string kalibr_yaml(const models::ImuCalibration& file, const KalibrNoiseFile* noise,
                        const std::string& source);

}  // namespace plumb::formats
