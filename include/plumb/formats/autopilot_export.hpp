#pragma once
/// @file
/// A calibration as an autopilot's calibration parameters: PX4's `CAL_ACCn_*`, `CAL_GYROn_*`,
/// `CAL_MAGn_*` and ArduPilot's `INS_ACC*`, `INS_GYR*`, `COMPASS_*`, with what the autopilot
/// cannot hold stated and its cost computed (docs/drone_logs.md has the mapping table).
///
/// Both autopilots correct each sensor with fewer terms than plumb fits, in SI units
/// (PX4 src/lib/sensor_calibration/*.hpp `Correct()`; ArduPilot AP_InertialSensor_Backend
/// `_rotate_and_correct_*`, AP_Compass_Backend `correct_field`):
///
///     accelerometer   a = s ⊙ (raw − o)              [m/s²]    both
///     gyroscope       w = raw − o                    [rad/s]   both
///     magnetometer    m = S · (raw − o)              [gauss]   PX4, S symmetric
///                     m = S · (raw + o)              [mGauss]  ArduPilot, S symmetric
///
/// plumb's a = T·S·(raw − b) keeps b and diag(S) (T dropped); w = M·(raw − b) − G·a keeps b
/// (M and G dropped); m = A·(raw − h) keeps h and the symmetric part of A's polar
/// decomposition scaled to unit determinant (the rotation dropped; the field keeps its strength
/// in the sensor's units). The calibration file keeps no pose means or motions, so the held
/// parameters are the projection of the full model, and each dropped term's cost is computed
/// over 26 directions spread over the sphere (the cube's faces, edges and corners).

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "plumb/formats/autopilot_params.hpp"
#include "plumb/models/imu_calibration.hpp"

namespace plumb::formats {

enum class Autopilot { kPx4, kArduPilot };
/// "px4", "ardupilot".
const char* to_string(Autopilot a);

/// A term the autopilot cannot hold, and what leaving it out costs on the calibration's own
/// model (the full model's readings against the held parameters' at 26 directions).
struct DroppedTerm {
  std::string sensor;  ///< "accelerometer", "gyroscope", "magnetometer"
  std::string term;    ///< e.g. "non-orthogonality T [t_yx, t_zx, t_zy] = [..]"
  double cost = 0.0;   ///< the figure `how` names
  std::string unit;    ///< of `cost`
  std::string how;     ///< what `cost` is, e.g. "RMS of |a| - g over 26 directions at |g|"
};

/// The autopilot's own calibration of a sensor as a log records it, PX4's form (SI units):
/// a = s ⊙ (raw − o), w = raw − o, m = S·(raw − o). Set for a sensor only when the readings
/// calibrated were the autopilot's corrected ones.
struct RecordedCalibration {
  std::optional<Eigen::Vector3d> accel_offset, accel_scale;  ///< [m/s²], [1]
  std::optional<Eigen::Vector3d> gyro_offset;                ///< [rad/s]
  std::optional<Eigen::Vector3d> mag_offset;                 ///< [gauss]
  std::optional<Eigen::Matrix3d> mag_matrix;                 ///< [1]
  std::vector<std::string> notes;  ///< which parameters were read, for the file's header
};

/// The calibration PX4 applied, from the parameters a ULog records (io::ulog_parameters()):
/// the `CAL_ACCn_*` / `CAL_GYROn_*` / `CAL_MAGn_*` slot whose `_ID` is the device id, for each
/// sensor with `corrected` set. Throws InputError (naming `source`) when no slot has the id,
/// or when the correction involves what the composition cannot undo (a rotation other than
/// none, PX4's thermal correction enabled).
RecordedCalibration px4_recorded_calibration(const std::map<std::string, double>& parameters,
                                             const std::string& source,
                                             std::optional<std::uint32_t> accel_id,
                                             std::optional<std::uint32_t> gyro_id,
                                             std::optional<std::uint32_t> mag_id);

/// The calibration ArduPilot applied, from the parameters a DataFlash log records
/// (io::dataflash_parameters()), in the form above: for each sensor given, the instance's
/// INS_ACC[n]OFFS_* and INS_ACC[n]SCAL_* (a = s ⊙ (raw − o)), INS_GYR[n]OFFS_* (w = raw − o),
/// COMPASS_OFS[n]_*, COMPASS_DIA[n]_*, COMPASS_ODI[n]_* and COMPASS_SCALE[n]
/// (m = k·S·(raw + ofs) in milligauss: o = −ofs/1000 gauss, the matrix k·S). Throws InputError
/// (naming `source`) when the offsets are not in the log, or the correction involves what the
/// composition cannot undo (AHRS_ORIENTATION or COMPASS_ORIENT[n] other than none,
/// INS_TCAL[n]_ENABLE on).
RecordedCalibration ardupilot_recorded_calibration(const std::map<std::string, double>& parameters,
                                                   const std::string& source,
                                                   std::optional<int> accel_instance,
                                                   std::optional<int> gyro_instance,
                                                   std::optional<int> mag_instance);

/// Which of a calibration's sensors were fitted to the autopilot's corrected readings, and
/// their PX4 device ids (PX4 finds its CAL_* slot by them; ArduPilot's follow the instance in
/// the message read, ImuCalibration::imu_source).
struct CorrectedSensors {
  bool accel = false, gyro = false, mag = false;
  std::optional<std::uint32_t> accel_id, gyro_id, mag_id;
};

/// The calibration the autopilot applied, from the log `log_path` the calibration was fitted
/// to: a ULog's CAL_* (px4_recorded_calibration) or a DataFlash log's INS_*/COMPASS_*
/// (ardupilot_recorded_calibration), by the file's first bytes. Throws InputError naming the
/// file when it is neither.
RecordedCalibration recorded_calibration_of_log(const std::string& log_path,
                                                const models::ImuCalibration& calibration,
                                                const CorrectedSensors& sensors);

/// `relative` (fitted to readings the autopilot had corrected with `recorded`) as the
/// calibration of the uncorrected readings: each model composed with the recorded correction
/// so that the parameters written are absolute. Units: the model's inputs must be SI (what
/// the corrected topics hold).
models::ImuCalibration compose_with_recorded(const models::ImuCalibration& relative,
                                             const RecordedCalibration& recorded,
                                             const std::string& source);

struct AutopilotExportOptions {
  Autopilot target = Autopilot::kPx4;
  int instance = 0;  ///< PX4 0..3 (CAL_ACC0..3), ArduPilot 0..2 (INS_ACC, INS_ACC2, INS_ACC3)
  /// The sensors' device ids (PX4's `_ID`, which must match for PX4 to use the block);
  /// ArduPilot's are read-only and written as comments.
  std::optional<std::uint32_t> accel_device_id, gyro_device_id, mag_device_id;
};

/// The parameters, in the order written, with what was dropped and how it was decided.
struct AutopilotExport {
  Autopilot target = Autopilot::kPx4;
  std::vector<AutopilotParam> params;
  std::vector<DroppedTerm> dropped;
  std::vector<std::string> decisions;  ///< how the held parameters were chosen
  std::vector<std::string> warnings;   ///< values outside a parameter's documented range
};

/// Builds the parameters. Throws InputError naming `source` when a sensor's units cannot be
/// the autopilot's (raw counts, arbitrary magnetometer units: the autopilots' sensor topics are
/// already in SI), when PX4 has no device id for a block, or when the instance is out of range.
AutopilotExport export_for_autopilot(const models::ImuCalibration& calibration,
                                     const AutopilotExportOptions& options,
                                     const std::string& source);

/// The parameter file's text (px4_params_text / ardupilot_param_text), `header` lines first,
/// then the decisions and every dropped term with its cost as comments.
std::string autopilot_file_text(const AutopilotExport& e, const std::vector<std::string>& header);

}  // namespace plumb::formats
