#include "plumb/formats/imu_tk.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "plumb/core/error.hpp"
#include "plumb/core/linalg.hpp"
#include "plumb/io/log_reader.hpp"
#include "plumb/io/text_file.hpp"

namespace plumb::formats {

ImuTkTriad parse_imu_tk_calib(const std::string& text, const std::string& source) {
  std::vector<double> v;
  std::vector<std::string_view> fields;
  std::size_t line_no = 0, start = 0;
  while (start <= text.size()) {
    const std::size_t nl = text.find('\n', start);
    const std::string_view line(text.data() + start,
                                (nl == std::string::npos ? text.size() : nl) - start);
    ++line_no;
    io::split_fields(line, ' ', fields);
    for (auto f : fields) {
      double x;
      if (!io::parse_double(f, x))
        throw InputError(
            fmt::format("{}:{}: not a number: \"{}\" (an imu_tk .calib holds 21 "
                        "numbers: 9 misalignment, 9 scale, 3 bias)",
                        source, line_no, f.substr(0, 40)));
      v.push_back(x);
    }
    if (nl == std::string::npos) break;
    start = nl + 1;
  }
  if (v.size() != 21)
    throw InputError(
        fmt::format("{}: expected 21 numbers (9 misalignment, 9 scale, 3 bias), "
                    "found {}",
                    source, v.size()));
  ImuTkTriad t;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      t.misalignment(r, c) = v[3 * r + c];
      t.scale(r, c) = v[9 + 3 * r + c];
    }
  t.bias << v[18], v[19], v[20];
  if (std::abs(t.matrix().determinant()) < 1e-300)
    throw InputError(fmt::format("{}: misalignment*scale is singular", source));
  return t;
}

ImuTkTriad read_imu_tk_calib(const std::string& path) {
  return parse_imu_tk_calib(
      io::read_text_file(path, io::kMaxSmallFileBytes, "an imu_tk .calib file"), path);
}

std::string to_imu_tk_calib(const ImuTkTriad& t) {
  std::string out;
  auto rows = [&out](const Eigen::Matrix3d& m) {
    for (int r = 0; r < 3; ++r)
      out += fmt::format("{:.17g} {:.17g} {:.17g}\n", m(r, 0), m(r, 1), m(r, 2));
    out += "\n";
  };
  rows(t.misalignment);
  rows(t.scale);
  out += fmt::format("{:.17g}\n{:.17g}\n{:.17g}\n\n", t.bias[0], t.bias[1], t.bias[2]);
  return out;
}

models::ImuCalibration from_imu_tk(const ImuTkTriad& accel, const ImuTkTriad* gyro,
                                   AccelUnits accel_in, AccelUnits accel_out, GyroUnits gyro_in,
                                   GyroUnits gyro_out) {
  // K = R·L with L lower triangular (plumb's T·S): KᵀK = LᵀL.
  const Eigen::Matrix3d K = accel.matrix();
  const Eigen::Matrix3d L = lower_triangular_root(K.transpose() * K);
  Eigen::Matrix3d R = K * L.inverse();
  models::ImuCalibration f;
  f.generator = "imported from imu_tk .calib";
  models::AccelBlock a;
  a.model.bias = accel.bias;
  a.model.scale = L.diagonal();
  a.model.nonorthogonality << L(1, 0) / L(0, 0), L(2, 0) / L(0, 0), L(2, 1) / L(1, 1);
  a.model.input_units = accel_in;
  a.model.output_units = accel_out;
  f.accelerometer = a;
  if (gyro != nullptr) {
    models::GyroBlock g;
    g.model.bias = gyro->bias;
    g.model.matrix = R.transpose() * gyro->matrix();
    g.model.input_units = gyro_in;
    g.model.output_units = gyro_out;
    f.gyroscope = g;
  }
  return f;
}

ImuTkTriad accel_to_imu_tk(const models::AccelBlock& block) {
  if (!block.model.linear())
    throw InputError(fmt::format("imu_tk's accelerometer model is T*K*(raw - b); this "
                                 "calibration's accelerometer is the "
                                 "{} model: export it as yaml or json instead",
                                 models::to_string(block.model.kind)),
                     Remedy::kUseNineParameterModel);
  ImuTkTriad t;
  t.misalignment = block.model.T();
  t.scale = block.model.S();
  t.bias = block.model.bias;
  return t;
}

ImuTkTriad gyro_to_imu_tk(const models::GyroBlock& block) {
  if (block.model.temperature_compensated())
    throw InputError(
        "imu_tk's gyroscope model has no temperature term; this calibration's gyroscope bias "
        "follows the temperature: export it as yaml or json instead");
  if (block.model.g_sensitive())
    throw InputError(
        "imu_tk's gyroscope model has no g-sensitivity term; this calibration's gyroscope is "
        "g-sensitive: export it as yaml, json, c or kalibr instead");
  ImuTkTriad t;
  const Eigen::Vector3d d = block.model.matrix.diagonal();
  t.scale = d.asDiagonal();
  t.misalignment = block.model.matrix * d.cwiseInverse().asDiagonal();
  t.bias = block.model.bias;
  return t;
}

}  // namespace plumb::formats
