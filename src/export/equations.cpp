#include "plumb/export/equations.hpp"

#include <fmt/format.h>

#include <cmath>

namespace plumb::exporters {

std::vector<std::string> affine_equations(const Eigen::Matrix3d& A, const Eigen::Vector3d& c,
                                          const std::string& out_prefix,
                                          const std::string& in_prefix, int decimals) {
  std::vector<std::string> out;
  for (int r = 0; r < 3; ++r) {
    int d = decimals;
    if (d < 0) {
      const double big = A.row(r).cwiseAbs().maxCoeff();
      d = (big >= 0.1 || !(big > 0)) ? 4 : 3 + static_cast<int>(std::ceil(-std::log10(big)));
    }
    std::string eq = fmt::format("{}{} =", out_prefix, "xyz"[r]);
    bool first = true;
    for (int k = 0; k < 3; ++k) {
      const double a = A(r, k);
      if (std::round(a * std::pow(10.0, d)) == 0) continue;
      eq += first ? fmt::format(" {:.{}f}*{}{}", a, d, in_prefix, "xyz"[k])
                  : fmt::format(" {} {:.{}f}*{}{}", a < 0 ? '-' : '+', std::abs(a), d, in_prefix,
                                "xyz"[k]);
      first = false;
    }
    eq += first ? fmt::format(" {:.{}f}", c[r], d)
                : fmt::format(" {} {:.{}f}", c[r] < 0 ? '-' : '+', std::abs(c[r]), d);
    out.push_back(eq);
  }
  return out;
}

std::vector<std::string> accel_equations(const models::AccelModel& m, int decimals) {
  const Eigen::Matrix3d A = m.matrix();
  return affine_equations(A, -A * m.bias, "ACC_f", "acc_n", decimals);
}

std::vector<std::string> gyro_equations(const models::GyroModel& m, int decimals,
                                        double accel_to_mps2) {
  auto eqs = affine_equations(m.matrix, -m.matrix * m.bias, "GYR_f", "gyr_n", decimals);
  if (!m.g_sensitive()) return eqs;
  // − G·a with a = accel_to_mps2·ACC_f, in the precision of the row's rate terms.
  const Eigen::Matrix3d B = -accel_to_mps2 * m.g_sensitivity;
  for (int r = 0; r < 3; ++r) {
    const double big = B.row(r).cwiseAbs().maxCoeff();
    const int d = decimals >= 0        ? decimals
                  : !(big > 0)         ? 4
                                       : std::max(4, 3 + static_cast<int>(std::ceil(-std::log10(big))));
    for (int k = 0; k < 3; ++k) {
      const double b = B(r, k);
      if (std::round(b * std::pow(10.0, d)) == 0) continue;
      eqs[r] += fmt::format(" {} {:.{}f}*ACC_f{}", b < 0 ? '-' : '+', std::abs(b), d, "xyz"[k]);
    }
  }
  return eqs;
}

}  // namespace plumb::exporters
