#include "plumb/sim/mag_simulator.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "plumb/core/error.hpp"
#include "plumb/sim/random.hpp"

namespace plumb::sim {
namespace {

Eigen::Matrix3d orientation(const MagTumbleOptions& o, double t) {
  using Eigen::AngleAxisd;
  using Eigen::Vector3d;
  if (o.motion == MagTumbleOptions::Motion::kOneAxis)
    return (AngleAxisd(2 * kPi * 0.05 * t, Vector3d::UnitZ()) *
            AngleAxisd(0.4, Vector3d(1, 1, 0).normalized()))
        .toRotationMatrix();
  return (AngleAxisd(2 * kPi * 0.031 * t, Vector3d::UnitZ()) *
          AngleAxisd(2 * kPi * 0.0171 * t + 0.3, Vector3d::UnitX()) *
          AngleAxisd(2 * kPi * 0.0529 * t, Vector3d::UnitZ()))
      .toRotationMatrix();
}

}  // namespace

bool MagTumbleOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(rate_hz > 0 && rate_hz <= 1e5)) return bad("the rate must be in (0, 100000] Hz");
  if (!(duration_s > 0) || !(rate_hz * duration_s <= 5e7))
    return bad("the length must be positive and at most 5e7 samples");
  if (!(field_norm > 0)) return bad("the field norm must be positive");
  if (!(noise >= 0) || !(accel_noise >= 0) || !(spike_size >= 0)) return bad("noise must be >= 0");
  if (!(spike_fraction >= 0 && spike_fraction <= 1)) return bad("spike_fraction must be in [0, 1]");
  return true;
}

MagTumbleRecording simulate_mag_tumble(const MagTumbleOptions& o) {
  require_valid(o, "magnetometer simulation options");
  PLUMB_ENSURE(o.rate_hz > 0 && o.duration_s > 0, "rate and duration must be positive");
  PLUMB_ENSURE(o.field_norm > 0, "field_norm must be positive");
  MagTumbleRecording rec;
  auto& log = rec.log;
  log.source = "simulated magnetometer tumble";
  log.accel_units = AccelUnits::kG;
  log.mag_units = MagUnits::kCounts;
  const auto n = static_cast<std::size_t>(std::floor(o.duration_s * o.rate_hz));
  // One generator per noise source (OpenVINS' sim_seed_* habit).
  std::mt19937_64 rng_mag(o.seed * 4 + 0), rng_acc(o.seed * 4 + 1), rng_spike(o.seed * 4 + 2);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const double dip = o.dip_deg / kDegPerRad;
  const Eigen::Vector3d f_w = o.field_norm * Eigen::Vector3d(std::cos(dip), 0, -std::sin(dip));
  const Eigen::Vector3d g_w(0, 0, 1);
  const Eigen::Matrix3d Ainv = o.soft_iron.inverse();

  rec.truth_mag.offset = o.offset;
  rec.truth_mag.matrix = o.soft_iron;
  rec.truth_mag.field_norm = o.field_norm;
  rec.truth_mag.input_units = MagUnits::kCounts;
  rec.truth = rec.truth_mag;
  rec.truth.matrix = o.R_a_m * o.soft_iron;
  rec.truth.aligned_to_accelerometer = true;

  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / o.rate_hz;
    log.t_s.push_back(t);
    const Eigen::Matrix3d R = orientation(o, t);
    Eigen::Vector3d a = R.transpose() * g_w;
    if (o.accel_noise > 0) a += o.accel_noise * sim::draw3(nd, rng_acc);
    log.accel_raw.push_back(a);

    const double tm = t + o.mag_time_offset_s;
    log.mag_t_s.push_back(tm);
    Eigen::Vector3d b_a = orientation(o, tm).transpose() * f_w;
    if (o.noise > 0) b_a += o.noise * sim::draw3(nd, rng_mag);
    bool spike = false;
    if (o.spike_fraction > 0 && ud(rng_spike) < o.spike_fraction) {
      const Eigen::Vector3d d = draw3(nd, rng_spike);
      b_a += o.spike_size * d.normalized();
      spike = true;
    }
    rec.spike.push_back(spike);
    Eigen::Vector3d m = Ainv * (o.R_a_m.transpose() * b_a) + o.offset;
    if (o.quantize) m = m.array().round().matrix();
    log.mag_raw.push_back(m);
  }
  log.rate_hz = o.rate_hz;
  return rec;
}

}  // namespace plumb::sim
