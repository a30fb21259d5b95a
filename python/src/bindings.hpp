#pragma once
// Shared pieces of the Python module plumb._plumb: the Log wrapper and the conversions between
// numpy arrays and the library's vectors. The module holds no algorithm: every call goes to
// the library, and errors come back as plumb.InputError / plumb.DataError.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "plumb/calib/pipeline.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/models/imu_calibration.hpp"

namespace plumb::python {

namespace py = pybind11;

/// plumb.Log: an io::ImuLog owned by Python; its arrays are read-only views of its memory.
struct Log {
  std::shared_ptr<io::ImuLog> log;
};

/// plumb.Calibration: a models::ImuCalibration.
struct Calibration {
  models::ImuCalibration cal;
  /// {"accelerometer": SensorBlock or None, ...}, made on first access (calibration.cpp);
  /// null until then, so a Calibration can be made without the GIL.
  py::object blocks;
};

/// plumb.SensorBlock: one block of a calibration as the calibration file's keys.
struct SensorBlock {
  std::string name;  ///< "accelerometer", "gyroscope", "magnetometer"
  py::object raw;    ///< the block as json.loads reads it (plain Python types)
  py::dict values;   ///< the same with vectors and matrices as float64 arrays
  [[nodiscard]] py::list keys() const { return py::list(values.attr("keys")()); }
};

/// A (N, 3) float64 view of `v` kept alive by `owner` (Eigen::Vector3d is three packed doubles).
py::object view3(const std::vector<Eigen::Vector3d>& v, py::handle owner);
/// A (N,) float64 view of `v` kept alive by `owner`.
py::object view1(const std::vector<double>& v, py::handle owner);
/// A numpy array of any real dtype and memory order with shape (N, 3) copied into vectors
/// (converted to float64 only when it is not already); InputError naming `what` otherwise.
std::vector<Eigen::Vector3d> to_vec3(const py::handle& a, const char* what);
std::vector<double> to_vec1(const py::handle& a, const char* what);
/// Small fixed-size values to numpy.
py::array_t<double> to_array(const Eigen::MatrixXd& m);
py::array_t<double> to_array(const Eigen::VectorXd& v);

/// Registers plumb.InputError, plumb.DataError (also called plumb.UnsupportedFit) and the
/// translation of the library's exceptions into them.
void bind_errors(py::module_& m);
void bind_diagnostics(py::module_& m);
void bind_log(py::module_& m);
void bind_calibration(py::module_& m);
void bind_noise_plan(py::module_& m);
void bind_history(py::module_& m);
void bind_replay(py::module_& m);

/// The library's result inside a plumb.CalibrationResult, nullptr when `h` is none; `log`
/// gets the log it calibrated.
const calib::CalibrationResult* calibration_result_of(const py::handle& h,
                                                      std::shared_ptr<io::ImuLog>* log);

/// os.fspath(p) as text.
std::string fspath(const py::handle& p);

/// The log a call takes: a plumb.Log, or a path read with default options.
std::shared_ptr<io::ImuLog> log_of(const py::handle& log_or_path);

}  // namespace plumb::python
