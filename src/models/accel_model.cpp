#include "plumb/models/accel_model.hpp"

#include <array>
#include <cmath>

#include "plumb/core/error.hpp"

namespace plumb::models {
namespace {

constexpr std::array<std::string_view, 4> kKindNames = {"linear", "quadratic", "asymmetric",
                                                        "temperature"};

}  // namespace

std::string_view to_string(AccelModelKind kind) {
  return kKindNames[static_cast<std::size_t>(kind)];
}

std::optional<AccelModelKind> parse_accel_model_kind(std::string_view text) {
  // "linear" is what files written before the model was named for what it is say.
  if (text == "seed9") return AccelModelKind::kLinear;
  for (std::size_t i = 0; i < kKindNames.size(); ++i)
    if (text == kKindNames[i]) return static_cast<AccelModelKind>(i);
  return std::nullopt;
}

int extra_param_count(AccelModelKind kind) {
  switch (kind) {
    case AccelModelKind::kLinear:
      return 0;
    case AccelModelKind::kQuadratic:
    case AccelModelKind::kAsymmetric:
      return 3;
    case AccelModelKind::kTemperature:
      return 6;
  }
  return 0;
}

const char* extra_param_name(AccelModelKind kind, int i) {
  static constexpr const char* q[] = {"q_x", "q_y", "q_z"};
  static constexpr const char* a[] = {"alpha_x", "alpha_y", "alpha_z"};
  static constexpr const char* t[] = {"beta_x",  "beta_y",  "beta_z",
                                      "kappa_x", "kappa_y", "kappa_z"};
  PLUMB_ENSURE(i >= 0 && i < extra_param_count(kind), "extra_param_name: index out of range");
  switch (kind) {
    case AccelModelKind::kQuadratic:
      return q[i];
    case AccelModelKind::kAsymmetric:
      return a[i];
    case AccelModelKind::kTemperature:
      return t[i];
    case AccelModelKind::kLinear:
      break;
  }
  return "";
}

Eigen::VectorXd AccelModel::extra_params() const {
  Eigen::VectorXd e(extra_param_count(kind));
  switch (kind) {
    case AccelModelKind::kQuadratic:
      e = quadratic;
      break;
    case AccelModelKind::kAsymmetric:
      e = asymmetry;
      break;
    case AccelModelKind::kTemperature:
      e << bias_temp, scale_temp;
      break;
    case AccelModelKind::kLinear:
      break;
  }
  return e;
}

void AccelModel::set_extra_params(const Eigen::VectorXd& e) {
  PLUMB_ENSURE(e.size() == extra_param_count(kind), "set_extra_params: wrong size");
  switch (kind) {
    case AccelModelKind::kQuadratic:
      quadratic = e;
      break;
    case AccelModelKind::kAsymmetric:
      asymmetry = e;
      break;
    case AccelModelKind::kTemperature:
      bias_temp = e.head<3>();
      scale_temp = e.tail<3>();
      break;
    case AccelModelKind::kLinear:
      break;
  }
}

Eigen::Vector3d AccelModel::apply(const Eigen::Vector3d& raw, double temp_c) const {
  if (linear()) return matrix() * (raw - bias);
  // Called per sample by `plumb apply`: fixed-size buffers, no allocation.
  const Params p = params();
  Eigen::Matrix<double, 6, 1> e;
  switch (kind) {
    case AccelModelKind::kQuadratic:
      e.head<3>() = quadratic;
      break;
    case AccelModelKind::kAsymmetric:
      e.head<3>() = asymmetry;
      break;
    default:
      e << bias_temp, scale_temp;
      break;
  }
  const double dtemp = std::isfinite(temp_c) ? temp_c - reference_temp_c : 0.0;
  Eigen::Vector3d out;
  apply<double>(kind, p.data(), e.data(), raw.data(), dtemp, asymmetry_width(), out.data());
  return out;
}

Eigen::Vector3d AccelModel::invert(const Eigen::Vector3d& calibrated, double temp_c) const {
  if (linear()) return matrix().inverse() * calibrated + bias;
  const double dtemp = std::isfinite(temp_c) ? temp_c - reference_temp_c : 0.0;
  const double width = asymmetry_width();
  const Eigen::Vector3d target = T().inverse() * calibrated;  // y'
  Eigen::Vector3d raw;
  for (int k = 0; k < 3; ++k) {
    // y' = f(y) per axis, monotonic for the small terms calibration meets: Newton from y'.
    double y = target[k];
    if (kind == AccelModelKind::kQuadratic || kind == AccelModelKind::kAsymmetric) {
      for (int it = 0; it < 60; ++it) {
        double f = 0.0, df = 1.0;
        if (kind == AccelModelKind::kQuadratic) {
          f = y + quadratic[k] * y * y;
          df = 1.0 + 2.0 * quadratic[k] * y;
        } else {
          const double th = std::tanh(y / width);
          f = y * (1.0 + asymmetry[k] * th);
          df = 1.0 + asymmetry[k] * (th + y * (1.0 - th * th) / width);
        }
        const double step = (f - target[k]) / df;
        y -= step;
        if (std::abs(step) <= 1e-15 * (1.0 + std::abs(y))) break;
      }
    }
    if (kind == AccelModelKind::kTemperature) {
      const double s = scale[k] * (1.0 + scale_temp[k] * dtemp);
      raw[k] = y / s + bias[k] + bias_temp[k] * dtemp;
    } else {
      raw[k] = y / scale[k] + bias[k];
    }
  }
  return raw;
}

}  // namespace plumb::models
