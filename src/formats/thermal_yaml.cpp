#include "plumb/formats/thermal_yaml.hpp"

#include <fmt/format.h>

namespace plumb::formats {
namespace {

// A double-quoted YAML scalar: backslashes and quotes escaped.
std::string quoted(const std::string& text) {
  std::string q = "\"";
  for (const char c : text) {
    if (c == '\\' || c == '"') q += '\\';
    q += c;
  }
  return q + "\"";
}

std::string num(double v) { return fmt::format("{:.17g}", v); }

std::string list(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

void sensor(std::string& out, const char* name, const calib::ThermalSensor& s) {
  out += fmt::format("{}:\n  fitted: {}\n", name, s.fitted ? "true" : "false");
  if (!s.fitted) {
    out += fmt::format("  refusal: {}\n", quoted(s.refusal));
    return;
  }
  out += fmt::format("  units: \"{}\"\n  relative: {}\n  intervals: {}\n", s.units,
                     s.relative ? "true" : "false", s.intervals);
  const char* axes[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const auto& ax = s.axes[static_cast<std::size_t>(a)];
    out += fmt::format("  {}:\n    coefficients: {}\n    covariance:\n", axes[a], list(ax.coeffs));
    for (Eigen::Index r = 0; r < ax.covariance.rows(); ++r)
      out += fmt::format("      - {}\n", list(ax.covariance.row(r).transpose()));
    out += fmt::format(
        "    rmse_before: {}\n    rmse_after: {}\n    bias_walk: {}\n    reduced_chi2: {}\n",
        num(ax.rmse_before), num(ax.rmse_after), num(ax.bias_walk), num(ax.reduced_chi2));
  }
}

}  // namespace

std::string thermal_yaml(const calib::ThermalCalibration& cal) {
  std::string out = "# plumb thermal calibration: bias(T) = sum_k c_k (T - t_ref)^k\n";
  out += fmt::format("format: plumb_thermal\nversion: 1\nsource: {}\norder: {}\n",
                     quoted(cal.source), cal.order);
  out += fmt::format("t_ref_c: {}\nt_min_c: {}\nt_max_c: {}\nwindow_s: {}\n", num(cal.t_ref_c),
                     num(cal.t_min_c), num(cal.t_max_c), num(cal.window_s));
  out += fmt::format("windows: {}\nstill_windows: {}\n", cal.windows, cal.still_windows);
  sensor(out, "gyroscope", cal.gyro);
  sensor(out, "accelerometer", cal.accel);
  return out;
}

}  // namespace plumb::formats
