// The tracked biases moved back into the calibration's raw-side models.

#include <cmath>

#include "plumb/core/units.hpp"
#include "plumb/track/tracker.hpp"

namespace plumb::track {
namespace {

// 1-sigma of A·x for independent components of x with 1-sigma `s`.
Eigen::Vector3d sigma_through(const Eigen::Matrix3d& A, const Eigen::Vector3d& s) {
  return (A.cwiseAbs2() * s.cwiseAbs2()).cwiseSqrt();
}

void update_gyro(models::GyroBlock& g, const TrackResult& r) {
  auto& m = g.model;
  // w_cal = M·(raw − b) = ω + b_g  ⇒  b ← b + M⁻¹·b_g (b_g in the output units).
  const double to_out = 1.0 / gyro_factor(m.output_units, GyroUnits::kRadPerSecond);
  const Eigen::Matrix3d Minv = m.matrix.inverse();
  const TrackState& s = r.final_state;
  if (r.gyro_temperature) {
    const TemperatureLine& l = *r.gyro_temperature;
    const double ref = m.temperature_compensated() ? m.reference_temp_c : l.reference_temp_c;
    const Eigen::Vector3d at_ref = l.bias + l.slope * (ref - l.reference_temp_c);
    m.bias += Minv * (at_ref * to_out);
    m.bias_temp += Minv * (l.slope * to_out);
    m.reference_temp_c = ref;
    g.bias_temp_sigma = sigma_through(Minv, l.slope_sigma * to_out);
  } else {
    m.bias += Minv * (s.gyro_bias * to_out);
  }
  if (!g.sigma) g.sigma = models::GyroModel::Params::Zero();
  g.sigma->head<3>() = sigma_through(Minv, s.gyro_bias_sigma * to_out);
}

void update_accel(models::AccelBlock& a, const TrackResult& r) {
  auto& m = a.model;
  const double to_out = 1.0 / accel_factor(m.output_units, AccelUnits::kMetersPerSecond2);
  // a_cal ≈ T·S·(raw − b) = f + b_a  ⇒  b ← b + (T·S)⁻¹·b_a (exact for the linear model).
  const Eigen::Matrix3d Ainv = m.matrix().inverse();
  const TrackState& s = r.final_state;
  const bool line = r.accel_temperature && (m.linear() || m.needs_temperature());
  if (line) {
    const TemperatureLine& l = *r.accel_temperature;
    const bool had = m.needs_temperature();
    const double ref = had ? m.reference_temp_c : l.reference_temp_c;
    const Eigen::Vector3d at_ref = l.bias + l.slope * (ref - l.reference_temp_c);
    m.bias += Ainv * (at_ref * to_out);
    m.bias_temp += Ainv * (l.slope * to_out);
    m.reference_temp_c = ref;
    if (!had) {
      m.kind = models::AccelModelKind::kTemperature;
      m.scale_temp.setZero();
      Eigen::VectorXd e = Eigen::VectorXd::Zero(6);
      e.head<3>() = sigma_through(Ainv, l.slope_sigma * to_out);
      if (a.sigma) a.extra_sigma = e;
    } else if (a.extra_sigma && a.extra_sigma->size() == 6) {
      a.extra_sigma->head<3>() = sigma_through(Ainv, l.slope_sigma * to_out);
    }
  } else {
    m.bias += Ainv * (s.accel_bias * to_out);
  }
  if (!a.sigma) a.sigma = models::AccelModel::Params::Zero();
  a.sigma->head<3>() = sigma_through(Ainv, s.accel_bias_sigma * to_out);
  // A sigma block needs the extra parameters' sigmas of the model's kind (zero: not tracked).
  const int extra = models::extra_param_count(m.kind);
  if (!a.extra_sigma || a.extra_sigma->size() != extra) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(extra);
    if (line && extra == 6)
      e.head<3>() = sigma_through(Ainv, r.accel_temperature->slope_sigma * to_out);
    a.extra_sigma = e;
  }
}

}  // namespace

models::ImuCalibration updated_calibration(const models::ImuCalibration& calibration,
                                           const TrackResult& result) {
  models::ImuCalibration c = calibration;
  if (c.gyroscope) update_gyro(*c.gyroscope, result);
  if (c.accelerometer) update_accel(*c.accelerometer, result);
  // The magnetometer's offset on the calibrated side: m = A·(raw − h) = R·m_w + δh.
  if (c.magnetometer && result.used_magnetometer) {
    auto& mm = c.magnetometer->model;
    mm.offset += mm.matrix.inverse() * result.final_state.mag_offset;
  }
  return c;
}

}  // namespace plumb::track
