#include "plumb/formats/json.hpp"

#include <fmt/format.h>

#include <cmath>

#include "plumb/core/units.hpp"
#include "plumb/formats/json_writer.hpp"

namespace plumb::formats {
namespace {

using json::mat;
using json::num;
using json::Object;
using json::str;
using json::vec;

std::string accel(const models::AccelBlock& a) {
  const auto& m = a.model;
  Object o(2);
  o.add("model", str(std::string(models::to_string(m.kind))))
      .add("input_units", str(to_string(m.input_units)))
      .add("output_units", str(to_string(m.output_units)))
      .add("bias", vec(m.bias))
      .add("scale", vec(m.scale))
      .add("nonorthogonality", vec(m.nonorthogonality))
      .add("matrix", mat(m.matrix()));
  // The extended model's terms, keyed as in the YAML.
  std::vector<std::pair<const char*, int>> extra;  // key, offset into extra_params()
  switch (m.kind) {
    case models::AccelModelKind::kQuadratic:
      extra = {{"quadratic", 0}};
      break;
    case models::AccelModelKind::kAsymmetric:
      extra = {{"asymmetry", 0}};
      o.add("asymmetry_width", num(m.asymmetry_width()));
      break;
    case models::AccelModelKind::kTemperature:
      extra = {{"bias_temperature", 0}, {"scale_temperature", 3}};
      o.add("reference_temperature", num(m.reference_temp_c));
      break;
    case models::AccelModelKind::kLinear:
      break;
  }
  const Eigen::VectorXd e = m.extra_params();
  for (const auto& [key, at] : extra) o.add(key, vec(Eigen::Vector3d(e.segment<3>(at))));
  if (a.sigma) {
    Object s(4);
    s.add("bias", vec(a.sigma->segment<3>(0)))
        .add("scale", vec(a.sigma->segment<3>(3)))
        .add("nonorthogonality", vec(a.sigma->segment<3>(6)));
    if (a.extra_sigma && a.extra_sigma->size() == e.size())
      for (const auto& [key, at] : extra)
        s.add(key, vec(Eigen::Vector3d(a.extra_sigma->segment<3>(at))));
    o.add("sigma", s.text());
  }
  if (a.fit) {
    const auto& f = *a.fit;
    Object s(4);
    s.add("poses", std::to_string(f.poses))
        .add("rmse_before", num(f.rmse_before))
        .add("rmse_after", num(f.rmse_after))
        .add("units", str(to_string(f.units)))
        .add("before_model", str(f.before_model.empty() ? "identity" : f.before_model))
        .add("gravity", num(f.gravity))
        .add("threshold_factor", num(f.threshold_factor));
    if (f.rmse_held_out) s.add("rmse_held_out", num(*f.rmse_held_out));
    o.add("fit", s.text());
  }
  return o.text();
}

std::string gyro(const models::GyroBlock& g) {
  const auto& m = g.model;
  Object o(2);
  o.add("model", str(m.g_sensitive() ? "g-sensitive" : "matrix"))
      .add("input_units", str(to_string(m.input_units)))
      .add("output_units", str(to_string(m.output_units)))
      .add("bias", vec(m.bias))
      .add("matrix", mat(m.matrix));
  if (m.g_sensitive()) o.add("g_sensitivity", mat(m.g_sensitivity));
  if (m.temperature_compensated())
    o.add("reference_temperature", num(m.reference_temp_c))
        .add("bias_temperature", vec(m.bias_temp));
  const auto d = m.decompose();
  Object dj(4);
  dj.add("misalignment_euler_zyx_deg", vec(d.euler_zyx_rad * kDegPerRad))
      .add("nonorthogonality", vec(d.nonorthogonality))
      .add("scale", vec(d.scale));
  o.add("decomposition", dj.text());
  if (g.sigma) {
    Eigen::Matrix3d sm;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) sm(r, c) = (*g.sigma)[3 + 3 * r + c];
    Object s(4);
    s.add("bias", vec(g.sigma->head<3>())).add("matrix", mat(sm));
    if (g.g_sensitivity_sigma && m.g_sensitive())
      s.add("g_sensitivity", mat(*g.g_sensitivity_sigma));
    if (g.bias_temp_sigma && m.temperature_compensated())
      s.add("bias_temperature", vec(*g.bias_temp_sigma));
    o.add("sigma", s.text());
  }
  if (g.fit) {
    Object s(4);
    s.add("motions", std::to_string(g.fit->motions))
        .add("residual_before_deg", num(g.fit->residual_before_deg))
        .add("residual_after_deg", num(g.fit->residual_after_deg));
    o.add("fit", s.text());
  }
  return o.text();
}

std::string mag(const models::MagBlock& b) {
  const auto& m = b.model;
  Object o(2);
  o.add("input_units", str(to_string(m.input_units)))
      .add("offset", vec(m.offset))
      .add("matrix", mat(m.matrix))
      .add("field_norm", num(m.field_norm))
      .add("aligned_to_accelerometer", m.aligned_to_accelerometer ? "true" : "false");
  if (b.dip_deg) o.add("dip_deg", num(*b.dip_deg));
  if (b.sigma) {
    Object s(4);
    s.add("offset", vec(b.sigma->offset)).add("matrix", mat(b.sigma->matrix));
    if (b.sigma->rotation_deg) s.add("rotation_deg", vec(*b.sigma->rotation_deg));
    if (b.sigma->dip_deg) s.add("dip_deg", num(*b.sigma->dip_deg));
    o.add("sigma", s.text());
  }
  if (b.fit) {
    const auto& f = *b.fit;
    Object s(4);
    s.add("samples", std::to_string(f.samples))
        .add("rejected", std::to_string(f.rejected))
        .add("rmse_before", num(f.rmse_before))
        .add("rmse_after", num(f.rmse_after))
        .add("coverage", num(f.coverage));
    o.add("fit", s.text());
  }
  return o.text();
}

}  // namespace

std::string to_json(const models::ImuCalibration& file) {
  Object root(0);
  root.add("format", str(io::kCalibrationFormat));
  if (!file.generator.empty()) root.add("generator", str(file.generator));
  if (file.accelerometer) root.add("accelerometer", accel(*file.accelerometer));
  if (file.gyroscope) root.add("gyroscope", gyro(*file.gyroscope));
  if (file.magnetometer) root.add("magnetometer", mag(*file.magnetometer));
  return root.text() + "\n";
}

}  // namespace plumb::formats
