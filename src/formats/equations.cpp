#include "plumb/formats/equations.hpp"

#include <fmt/format.h>

#include <cmath>

namespace plumb::formats {

namespace {

// One row's terms Σ a_k·in_k (+ Σ b_k·extra_k) + c, zeros at the row's precision left out.
std::string equation_row(const Eigen::RowVector3d& a, const std::string& in_prefix,
                         const Eigen::RowVector3d* b, const std::string& extra_prefix, double c,
                         int d) {
  std::string eq;
  bool first = true;
  auto term = [&](double v, const std::string& var) {
    if (std::round(v * std::pow(10.0, d)) == 0) return;
    eq += first ? fmt::format(" {:.{}f}*{}", v, d, var)
                : fmt::format(" {} {:.{}f}*{}", v < 0 ? '-' : '+', std::abs(v), d, var);
    first = false;
  };
  for (int k = 0; k < 3; ++k) term(a[k], in_prefix + "xyz"[k]);
  if (b)
    for (int k = 0; k < 3; ++k) term((*b)[k], extra_prefix + "xyz"[k]);
  eq += first ? fmt::format(" {:.{}f}", c, d)
              : fmt::format(" {} {:.{}f}", c < 0 ? '-' : '+', std::abs(c), d);
  return eq;
}

// Decimals for a row whose largest coefficient is `big`: 4 significant (4 for values near 1).
int row_decimals(double big, int decimals) {
  if (decimals >= 0) return decimals;
  return (big >= 0.1 || !(big > 0)) ? 4 : 3 + static_cast<int>(std::ceil(-std::log10(big)));
}

}  // namespace

std::vector<std::string> affine_equations(const Eigen::Matrix3d& A, const Eigen::Vector3d& c,
                                          const std::string& out_prefix,
                                          const std::string& in_prefix, int decimals) {
  std::vector<std::string> out;
  for (int r = 0; r < 3; ++r) {
    const int d = row_decimals(A.row(r).cwiseAbs().maxCoeff(), decimals);
    out.push_back(fmt::format("{}{} =", out_prefix, "xyz"[r]) +
                  equation_row(A.row(r), in_prefix, nullptr, "", c[r], d));
  }
  return out;
}

std::vector<std::string> accel_equations(const models::AccelModel& m, int decimals) {
  const Eigen::Matrix3d A = m.matrix();
  if (m.linear()) return affine_equations(A, -A * m.bias, "ACC_f", "acc_n", decimals);
  // Per axis the scaled reading acc_s (with the model's extra term), then T.
  using models::AccelModelKind;
  auto num = [](double v) { return fmt::format("{:.9g}", v); };
  auto signed_num = [&](double v) {
    return fmt::format("{} {}", v < 0 ? '-' : '+', num(std::abs(v)));
  };
  std::vector<std::string> out;
  for (int k = 0; k < 3; ++k) {
    const char a = "xyz"[k];
    if (m.kind == AccelModelKind::kTemperature) {
      const std::string dt = fmt::format("(temp {})", signed_num(-m.reference_temp_c));
      out.push_back(fmt::format("acc_s{} = {}*(1 {}*{})*(acc_n{} - ({} {}*{}))", a, num(m.scale[k]),
                                signed_num(m.scale_temp[k]), dt, a, num(m.bias[k]),
                                signed_num(m.bias_temp[k]), dt));
      continue;
    }
    out.push_back(
        fmt::format("acc_s{} = {}*(acc_n{} {})", a, num(m.scale[k]), a, signed_num(-m.bias[k])));
    if (m.kind == AccelModelKind::kQuadratic)
      out.push_back(
          fmt::format("acc_s{0} = acc_s{0} {1}*acc_s{0}*acc_s{0}", a, signed_num(m.quadratic[k])));
    if (m.kind == AccelModelKind::kAsymmetric)
      out.push_back(fmt::format("acc_s{0} = acc_s{0}*(1 {1}*tanh(acc_s{0}/{2}))", a,
                                signed_num(m.asymmetry[k]), num(m.asymmetry_width())));
  }
  const Eigen::Matrix3d T = m.T();
  auto t_rows = affine_equations(T, Eigen::Vector3d::Zero(), "ACC_f", "acc_s", decimals);
  for (auto& row : t_rows) {
    // The offset is zero: drop its " + 0.0000" (affine_equations always writes one).
    const auto pos = row.rfind(' ');
    const auto sign = row.rfind(' ', pos - 1);
    if (sign != std::string::npos && row.find('*') != std::string::npos) row.erase(sign);
    out.push_back(row);
  }
  return out;
}

std::vector<std::string> gyro_equations(const models::GyroModel& m, int decimals,
                                        double accel_to_mps2) {
  auto rows = gyro_equations_at_reference(m, decimals, accel_to_mps2);
  if (!m.temperature_compensated()) return rows;
  // The bias drift: − M·β·(temp − T₀) per row.
  const Eigen::Vector3d c = -m.matrix * m.bias_temp;
  for (int r = 0; r < 3; ++r)
    rows[static_cast<std::size_t>(r)] +=
        fmt::format(" {} {:.6g}*(temp {} {:.6g})", c[r] < 0 ? '-' : '+', std::abs(c[r]),
                    m.reference_temp_c < 0 ? '+' : '-', std::abs(m.reference_temp_c));
  return rows;
}

std::vector<std::string> gyro_equations_at_reference(const models::GyroModel& m, int decimals,
                                                     double accel_to_mps2) {
  if (!m.g_sensitive())
    return affine_equations(m.matrix, -m.matrix * m.bias, "GYR_f", "gyr_n", decimals);
  // − G·a with a = accel_to_mps2·ACC_f, the offset last as in the seed's form.
  const Eigen::Matrix3d B = -accel_to_mps2 * m.g_sensitivity;
  const Eigen::Vector3d c = -m.matrix * m.bias;
  std::vector<std::string> out;
  for (int r = 0; r < 3; ++r) {
    const int d = row_decimals(m.matrix.row(r).cwiseAbs().maxCoeff(), decimals);
    const int db = std::max(d, row_decimals(B.row(r).cwiseAbs().maxCoeff(), decimals));
    const Eigen::RowVector3d br = B.row(r);
    out.push_back(fmt::format("GYR_f{} =", "xyz"[r]) +
                  equation_row(m.matrix.row(r), "gyr_n", &br, "ACC_f", c[r], db));
  }
  return out;
}

}  // namespace plumb::formats
