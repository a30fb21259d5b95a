#include "plumb/history/parameters.hpp"

#include <fmt/format.h>

#include <cmath>

namespace plumb::history {
namespace {

constexpr const char* kAxes = "xyz";

std::vector<std::string> axis_names(const char* prefix) {
  std::vector<std::string> out;
  for (int k = 0; k < 3; ++k) out.push_back(fmt::format("{}_{}", prefix, kAxes[k]));
  return out;
}

std::vector<std::string> matrix_names(const char* prefix) {
  std::vector<std::string> out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.push_back(fmt::format("{}_{}{}", prefix, kAxes[r], kAxes[c]));
  return out;
}

Eigen::VectorXd row_major(const Eigen::Matrix3d& m) {
  Eigen::VectorXd v(9);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) v[3 * r + c] = m(r, c);
  return v;
}

ParameterGroup group(std::string name, std::string unit, std::vector<std::string> names,
                     const Eigen::VectorXd& value, const Eigen::VectorXd& sigma) {
  return {std::move(name), std::move(unit), std::move(names), value,
          sigma.cwiseAbs2().asDiagonal()};
}

// `correlated`'s correlations with the group's own sigmas: the file's sigmas are what every
// front end reports, and a fit's covariance may be scaled differently (or be absent: zero).
void take_correlations(ParameterGroup& g, const Eigen::MatrixXd& correlated) {
  const Eigen::VectorXd s = g.sigma(), c = correlated.diagonal().cwiseMax(0.0).cwiseSqrt();
  if (correlated.rows() != s.size() || !(c.array() > 0).all() || !(s.array() > 0).all()) return;
  const Eigen::VectorXd d = s.cwiseQuotient(c);
  g.covariance = d.asDiagonal() * correlated * d.asDiagonal();
}

std::string per(std::string_view out, std::string_view in) {
  return out == in ? std::string("1") : fmt::format("{}/{}", out, in);
}

void accel_groups(const models::AccelBlock& a, std::vector<ParameterGroup>& out) {
  if (!a.sigma) return;
  const auto& m = a.model;
  const auto& s = *a.sigma;
  const auto in = to_string(m.input_units), o = to_string(m.output_units);
  out.push_back(group("accel.bias", std::string(in), axis_names("b"), m.bias, s.segment<3>(0)));
  out.push_back(group("accel.scale", per(o, in), axis_names("s"), m.scale, s.segment<3>(3)));
  out.push_back(
      group("accel.T", "1", {"t_yx", "t_zx", "t_zy"}, m.nonorthogonality, s.segment<3>(6)));
}

void gyro_groups(const models::GyroBlock& g, std::vector<ParameterGroup>& out) {
  if (!g.sigma) return;
  const auto& m = g.model;
  const auto in = to_string(m.input_units), o = to_string(m.output_units);
  out.push_back(group("gyro.bias", std::string(in), axis_names("b"), m.bias, g.sigma->head<3>()));
  out.push_back(
      group("gyro.matrix", per(o, in), matrix_names("m"), row_major(m.matrix), g.sigma->tail<9>()));
}

// An unaligned magnetometer's matrix is symmetric: its six upper-triangle entries are the
// parameters (nine would count each off-diagonal one twice in a chi-square).
void mag_groups(const models::MagBlock& b, std::vector<ParameterGroup>& out) {
  if (!b.sigma) return;
  const auto& m = b.model;
  const std::string in(to_string(m.input_units)), unit = fmt::format("field/{}", in);
  out.push_back(group("mag.offset", in, axis_names("h"), m.offset, b.sigma->offset));
  if (b.dip_deg) {
    out.push_back(group("mag.matrix", unit, matrix_names("a"), row_major(m.matrix),
                        row_major(b.sigma->matrix)));
    return;
  }
  std::vector<std::string> names;
  Eigen::VectorXd value(6), sigma(6);
  int k = 0;
  for (int r = 0; r < 3; ++r)
    for (int c = r; c < 3; ++c, ++k) {
      names.push_back(fmt::format("a_{}{}", kAxes[r], kAxes[c]));
      value[k] = m.matrix(r, c);
      sigma[k] = b.sigma->matrix(r, c);
    }
  out.push_back(group("mag.matrix", unit, std::move(names), value, sigma));
}

ParameterGroup* find(std::vector<ParameterGroup>& groups, std::string_view name) {
  for (auto& g : groups)
    if (g.name == name) return &g;
  return nullptr;
}

}  // namespace

std::vector<ParameterGroup> parameter_groups(const models::ImuCalibration& c) {
  std::vector<ParameterGroup> out;
  if (c.accelerometer) accel_groups(*c.accelerometer, out);
  if (c.gyroscope) gyro_groups(*c.gyroscope, out);
  if (c.magnetometer) mag_groups(*c.magnetometer, out);
  return out;
}

std::vector<ParameterGroup> parameter_groups(const calib::CalibrationResult& r) {
  std::vector<ParameterGroup> out = parameter_groups(r.calibration);
  if (r.accel && !r.accel_given) {
    const Eigen::MatrixXd cov = r.accel->fit.covariance;
    const char* names[] = {"accel.bias", "accel.scale", "accel.T"};
    for (int k = 0; k < 3; ++k)
      if (auto* g = find(out, names[k])) take_correlations(*g, cov.block(3 * k, 3 * k, 3, 3));
  }
  if (r.gyro)
    if (auto* g = find(out, "gyro.matrix")) take_correlations(*g, r.gyro->matrix_covariance);
  if (r.mag) {
    if (auto* g = find(out, "mag.offset"))
      take_correlations(*g, r.mag->covariance.topLeftCorner(3, 3));
    // Unaligned: the fit's covariance of the upper triangle, in the group's order.
    if (auto* g = find(out, "mag.matrix"); g && g->value.size() == 6)
      take_correlations(*g, r.mag->covariance.bottomRightCorner(6, 6));
  }
  return out;
}

}  // namespace plumb::history
