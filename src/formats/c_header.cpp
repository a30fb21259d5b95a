#include "plumb/formats/c_header.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <optional>

#include "plumb/core/error.hpp"
#include "plumb/formats/equations.hpp"

namespace plumb::formats {
namespace {

bool is_c_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (const char ch : s)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_')) return false;
  return true;
}

std::string upper(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return s;
}

// Text that is safe inside a /* */ comment.
std::string comment_safe(std::string s) {
  for (std::size_t p = s.find("*/"); p != std::string::npos; p = s.find("*/", p))
    s.replace(p, 2, "* /");
  return s;
}

/// One sensor's correction out = A·raw + c, with what the comment says about it.
struct Section {
  std::string sensor;  // "accelerometer"
  std::string name;    // "accel": plumb_accel_correct, PLUMB_ACCEL_*
  std::string input;   // "raw accelerometer reading [counts]"
  std::string output;  // "calibrated specific force [m/s^2] (...)"
  std::string input_units, output_units;
  std::vector<std::string> model;  // model lines for the comment
  std::vector<std::string> equations;
  Eigen::Matrix3d A;
  Eigen::Vector3d c;
  /// A g-sensitive gyroscope: out += B·acc, acc the calibrated accelerometer reading.
  std::optional<Eigen::Matrix3d> B;
  /// An extended accelerometer model: written as per-axis steps, not A and c.
  const models::AccelModel* accel = nullptr;
  bool takes_temp = false;  ///< the function takes the temperature [degC]
  /// A gyroscope bias that follows the temperature: out += c_per_k·(temp − ref_temp_c).
  Eigen::Vector3d c_per_k = Eigen::Vector3d::Zero();
  double ref_temp_c = 0.0;
};

// The body of an extended accelerometer model: y_k per axis with its extra term, then T·y.
std::string extended_accel_body(const models::AccelModel& m, CType t) {
  using models::AccelModelKind;
  const char* T = t == CType::kFloat ? "float" : "double";
  const char* tanh_fn = t == CType::kFloat ? "tanhf" : "tanh";
  auto L = [t](double v) { return c_literal(v, t); };
  std::string o;
  if (m.kind == AccelModelKind::kTemperature)
    o += fmt::format("  const {} dt = temp - {};\n", T, L(m.reference_temp_c));
  for (int k = 0; k < 3; ++k) {
    if (m.kind == AccelModelKind::kTemperature) {
      o += fmt::format("  const {} y{} = {}*({} + {}*dt)*(raw[{}] - ({} + {}*dt));\n", T, k,
                       L(m.scale[k]), L(1.0), L(m.scale_temp[k]), k, L(m.bias[k]),
                       L(m.bias_temp[k]));
      continue;
    }
    o += fmt::format("  const {} s{} = {}*(raw[{}] - {});\n", T, k, L(m.scale[k]), k, L(m.bias[k]));
    if (m.kind == AccelModelKind::kQuadratic)
      o += fmt::format("  const {} y{} = s{} + {}*s{}*s{};\n", T, k, k, L(m.quadratic[k]), k, k);
    else
      o += fmt::format("  const {} y{} = s{}*({} + {}*{}(s{}/{}));\n", T, k, k, L(1.0),
                       L(m.asymmetry[k]), tanh_fn, k, L(m.asymmetry_width()));
  }
  const Eigen::Vector3d n = m.nonorthogonality;
  o += "  out[0] = y0;\n";
  o += fmt::format("  out[1] = {}*y0 + y1;\n", L(n[0]));
  o += fmt::format("  out[2] = {}*y0 + {}*y1 + y2;\n", L(n[1]), L(n[2]));
  return o;
}

std::string initializer(const Eigen::Matrix3d& A, CType t) {
  std::string s = "{";
  for (int r = 0; r < 3; ++r)
    s += fmt::format("{}{{{}, {}, {}}}", r ? ", " : "", c_literal(A(r, 0), t),
                     c_literal(A(r, 1), t), c_literal(A(r, 2), t));
  return s + "}";
}

// The expanded row `a0*x + a1*y + a2*z (+ b0*ax + ...) + c` with exact zeros left out (T·S is
// lower triangular: its upper entries are exactly zero and cost nothing on a microcontroller).
std::string expanded_row(const Section& sec, int r, CType t) {
  static const char* const kVar[3] = {"x", "y", "z"};
  static const char* const kAcc[3] = {"ax", "ay", "az"};
  std::string s;
  auto term = [&](double a, const char* var) {
    if (a == 0.0) return;
    if (s.empty())
      s = fmt::format("{}*{}", c_literal(a, t), var);
    else
      s += fmt::format(" {} {}*{}", a < 0 ? '-' : '+', c_literal(std::abs(a), t), var);
  };
  for (int k = 0; k < 3; ++k) term(sec.A(r, k), kVar[k]);
  if (sec.B)
    for (int k = 0; k < 3; ++k) term((*sec.B)(r, k), kAcc[k]);
  const auto& c = sec.c;
  if (s.empty()) return c_literal(c[r], t);
  if (c[r] != 0.0) s += fmt::format(" {} {}", c[r] < 0 ? '-' : '+', c_literal(std::abs(c[r]), t));
  return s;
}

void check_finite(const Section& s, const std::string& source) {
  if (!s.A.allFinite() || !s.c.allFinite())
    throw InputError(
        fmt::format("{}: {}: parameters are not finite; nothing to export", source, s.sensor));
}

}  // namespace

std::string c_literal(double v, CType type) {
  PLUMB_ENSURE(std::isfinite(v), "c_literal of a non-finite number");
  char buf[64];
  if (type == CType::kFloat)
    // Printing the float itself (not the double) with 9 digits reads back to that float.
    std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(static_cast<float>(v)));
  else
    std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";  // "1f" is not a C literal
  if (type == CType::kFloat) s += "f";
  return s;
}

namespace {

// The sections, one per sensor the calibration holds, in the order accelerometer, gyroscope,
// magnetometer: the comment and the functions follow this order.
Section accel_section(const models::AccelModel& m) {
  Section s;
  s.sensor = "accelerometer";
  s.name = "accel";
  s.input_units = std::string(to_string(m.input_units));
  s.output_units = std::string(to_string(m.output_units));
  s.input = fmt::format("raw accelerometer reading [{}]", s.input_units);
  s.output = fmt::format("calibrated specific force [{}] (at rest +|g| on an axis pointing up)",
                         s.output_units);
  s.model = {
      "a = T*S*(a_raw - b)   (seed eq. 3.1, 3.3; T unit lower-triangular, S diagonal)",
      fmt::format("b = ({:.6g}, {:.6g}, {:.6g}) [{}], S = diag({:.6g}, {:.6g}, {:.6g})", m.bias[0],
                  m.bias[1], m.bias[2], s.input_units, m.scale[0], m.scale[1], m.scale[2]),
      fmt::format("T below the diagonal: t_yx {:.6g}, t_zx {:.6g}, t_zy {:.6g}",
                  m.nonorthogonality[0], m.nonorthogonality[1], m.nonorthogonality[2]),
      "expanded: out = A*raw + c with A = T*S, c = -T*S*b"};
  s.A = m.matrix();
  s.c = -s.A * m.bias;
  s.equations = accel_equations(m);
  if (!m.linear()) {
    s.accel = &m;
    s.takes_temp = m.needs_temperature();
    using models::AccelModelKind;
    s.model = {fmt::format("the {} model: y_k = S_k*(a_raw_k - b_k) per axis, then a = T*y'",
                           models::to_string(m.kind)),
               m.kind == AccelModelKind::kQuadratic ? "y'_k = y_k + q_k*y_k^2"
               : m.kind == AccelModelKind::kAsymmetric
                   ? "y'_k = y_k*(1 + alpha_k*tanh(y_k/width)) (tanh from <math.h>: link -lm)"
                   : "b and S linear in temp - T0: b + beta*dt, S*(1 + kappa*dt); temp in degC"};
  }
  return s;
}

Section gyro_section(const models::ImuCalibration& file, const std::string& src) {
  const auto& m = file.gyroscope->model;
  Section s;
  if (m.temperature_compensated()) {
    s.takes_temp = true;
    s.c_per_k = -m.matrix * m.bias_temp;
    s.ref_temp_c = m.reference_temp_c;
  }
  s.sensor = "gyroscope";
  s.name = "gyro";
  s.input_units = std::string(to_string(m.input_units));
  s.output_units = std::string(to_string(m.output_units));
  s.input = fmt::format("raw angular rate [{}]", s.input_units);
  s.output =
      fmt::format("calibrated angular rate [{}], in the accelerometer frame", s.output_units);
  s.model = {"w = M*(w_raw - b_g)   (seed eq. 3.2; M = R*T_g*S_g: misalignment to the",
             "                       accelerometer frame, non-orthogonality, scales)",
             fmt::format("b_g = ({:.6g}, {:.6g}, {:.6g}) [{}]", m.bias[0], m.bias[1], m.bias[2],
                         s.input_units),
             "expanded: out = A*raw + c with A = M, c = -M*b_g"};
  s.A = m.matrix;
  s.c = -m.matrix * m.bias;
  double to_mps2 = 1.0;
  if (m.g_sensitive()) {
    if (!file.accelerometer)
      throw InputError(fmt::format(
          "{}: the gyroscope is g-sensitive but the calibration has no accelerometer block "
          "to give the specific force",
          src));
    to_mps2 = accel_factor(file.accelerometer->model.output_units, AccelUnits::kMetersPerSecond2);
    s.B = Eigen::Matrix3d(-to_mps2 * m.g_sensitivity);
    s.model[0] = "w = M*(w_raw - b_g) - G*a   (seed eq. 3.2; M = R*T_g*S_g: misalignment to the";
    s.model.insert(s.model.begin() + 2,
                   fmt::format("                       accelerometer frame; G g-sensitivity, a "
                               "the calibrated accelerometer [{}])",
                               to_string(file.accelerometer->model.output_units)));
    s.model.back() = "expanded: out = A*raw + c + B*acc with A = M, c = -M*b_g, B = -G";
  }
  s.equations = gyro_equations(m, -1, to_mps2);
  if (s.takes_temp)
    s.model.push_back(
        fmt::format("the bias follows the temperature: out += c_t*(temp - {:.6g}), temp in degC",
                    s.ref_temp_c));
  return s;
}

Section mag_section(const models::MagModel& m) {
  Section s;
  s.sensor = "magnetometer";
  s.name = "mag";
  s.input_units = std::string(to_string(m.input_units));
  s.output_units = fmt::format("field units, |m| = {:.10g}", m.field_norm);
  s.input = fmt::format("raw magnetometer reading [{}]", s.input_units);
  s.output =
      fmt::format("calibrated magnetic field, |m| = {:.10g} ({}), in the {}", m.field_norm,
                  m.field_norm == 1.0 ? "a unit sphere" : "field units",
                  m.aligned_to_accelerometer ? "accelerometer frame" : "magnetometer's own frame");
  s.model = {m.aligned_to_accelerometer
                 ? "m = R_a_m*A*(m_raw - h)   (h hard iron, A soft iron, R_a_m into the "
                   "accelerometer frame)"
                 : "m = A*(m_raw - h)   (h hard iron, A soft iron, symmetric)",
             fmt::format("h = ({:.6g}, {:.6g}, {:.6g}) [{}]", m.offset[0], m.offset[1], m.offset[2],
                         s.input_units),
             "expanded: out = A*raw + c with A = matrix, c = -matrix*h"};
  s.A = m.matrix;
  s.c = -m.matrix * m.offset;
  s.equations = affine_equations(s.A, s.c, "MAG_f", "mag_n");
  return s;
}

// All sections, checked finite before any text is written: an export either is whole or fails.
std::vector<Section> sections_of(const models::ImuCalibration& file, const std::string& src) {
  std::vector<Section> sections;
  if (file.accelerometer) sections.push_back(accel_section(file.accelerometer->model));
  if (file.gyroscope) sections.push_back(gyro_section(file, src));
  if (file.magnetometer) sections.push_back(mag_section(file.magnetometer->model));
  PLUMB_ENSURE(!sections.empty(), "a calibration file holds at least one sensor");
  for (const auto& s : sections) {
    check_finite(s, src);
    if (s.B && !s.B->allFinite())
      throw InputError(
          fmt::format("{}: {}: g-sensitivity is not finite; nothing to export", src, s.sensor));
  }
  return sections;
}

// The opening comment: where the header came from, how to call it, and each sensor's model.
std::string header_comment(const models::ImuCalibration& file, const std::vector<Section>& sections,
                           const std::string& prefix, const char* T, const std::string& src) {
  std::string o;
  o += fmt::format("/* {}_calibration.h: IMU correction for firmware.\n", prefix);
  o += fmt::format(" * Generated by plumb {} (C header, {} arithmetic) from\n", PLUMB_VERSION, T);
  o += fmt::format(" * {}. Do not edit; export again.\n", comment_safe(src));
  if (!file.generator.empty())
    o += fmt::format(" * The calibration was written by: {}.\n", comment_safe(file.generator));
  o += " *\n";
  o += " * Self-contained C99 (also C++11): no library, no allocation, no state. Each\n";
  o += fmt::format(
      " * {}_<sensor>_correct(raw, out) maps a RAW reading, as the sensor reports it in\n", prefix);
  o += " * the input units, to the CALIBRATED one in the output units. It does not run the\n";
  o += fmt::format(" * other way. out may be the same array as raw. Arithmetic in {}.\n", T);
  for (const auto& s : sections) {
    o += " *\n";
    o += fmt::format(" * {}: {}_{}_correct()\n", s.sensor, prefix, s.name);
    o += fmt::format(" *   input:  {}\n", s.input);
    o += fmt::format(" *   output: {}\n", s.output);
    o += fmt::format(" *   model:  {}\n", s.model[0]);
    for (std::size_t i = 1; i < s.model.size(); ++i)
      o += fmt::format(" *           {}\n", s.model[i]);
    o += " *   rounded to 4 significant decimals, for people (the code keeps full precision):\n";
    for (const auto& e : s.equations) o += fmt::format(" *     {}\n", e);
  }
  o += " */\n";
  return o;
}

// An extended accelerometer model: no matrix and offset to give, the function is the model.
std::string extended_function(const Section& s, const std::string& prefix, const std::string& N,
                              CType type) {
  const char* T = type == CType::kFloat ? "float" : "double";
  const std::string temp_arg = s.takes_temp ? fmt::format("{} temp, ", T) : std::string();
  std::string o;
  o += fmt::format("/* {}: the {} model (see above) */\n", s.sensor,
                   models::to_string(s.accel->kind));
  o += fmt::format("#define {}_PRESENT 1\n", N);
  o += fmt::format("#define {}_MODEL \"{}\"\n", N, models::to_string(s.accel->kind));
  o += fmt::format("#define {}_INPUT_UNITS \"{}\"\n", N, s.input_units);
  o += fmt::format("#define {}_OUTPUT_UNITS \"{}\"\n\n", N, s.output_units);
  o += fmt::format("/* {}{} -> {} */\n", s.input, s.takes_temp ? " and temperature [degC]" : "",
                   s.output);
  o += fmt::format("static inline void {}_{}_correct(const {} raw[3], {}{} out[3]) {{\n", prefix,
                   s.name, T, temp_arg, T);
  o += extended_accel_body(*s.accel, type);
  o += "}\n\n";
  return o;
}

// An affine section's macros (matrix, offset, g-sensitivity) and the opening of its function.
std::string affine_macros_and_signature(const Section& s, const std::string& prefix,
                                        const std::string& N, CType type) {
  const char* T = type == CType::kFloat ? "float" : "double";
  const std::string temp_arg = s.takes_temp ? fmt::format("{} temp, ", T) : std::string();
  std::string o;
  o += fmt::format("/* {}: out = {}_MATRIX * raw + {}_OFFSET */\n", s.sensor, N, N);
  o += fmt::format("#define {}_PRESENT 1\n", N);
  o += fmt::format("#define {}_INPUT_UNITS \"{}\"\n", N, s.input_units);
  o += fmt::format("#define {}_OUTPUT_UNITS \"{}\"\n", N, s.output_units);
  o += fmt::format("/* {} {}_matrix[3][3] = {}_MATRIX; (row-major, output per input unit) */\n", T,
                   prefix + "_" + s.name, N);
  o += fmt::format("#define {}_MATRIX {}\n", N, initializer(s.A, type));
  o += fmt::format("/* offset c = -matrix * bias [{}] */\n", s.output_units);
  o += fmt::format("#define {}_OFFSET {{{}, {}, {}}}\n\n", N, c_literal(s.c[0], type),
                   c_literal(s.c[1], type), c_literal(s.c[2], type));
  if (s.B) {
    o += fmt::format(
        "/* g-sensitivity: out += {}_G_SENSITIVITY * acc, acc as {}_accel_correct "
        "gives it */\n",
        N, prefix);
    o += fmt::format("#define {}_G_SENSITIVITY {}\n\n", N, initializer(*s.B, type));
    o += fmt::format(
        "/* {} and the calibrated accelerometer reading of the same instant -> {} "
        "*/\n",
        s.input, s.output);
    o += fmt::format(
        "static inline void {}_{}_correct(const {} raw[3], const {} acc[3], {}{} out[3]) {{\n",
        prefix, s.name, T, T, temp_arg, T);
  } else {
    o += fmt::format("/* {}{} -> {} */\n", s.input, s.takes_temp ? " and temperature [degC]" : "",
                     s.output);
    o += fmt::format("static inline void {}_{}_correct(const {} raw[3], {}{} out[3]) {{\n", prefix,
                     s.name, T, temp_arg, T);
  }
  return o;
}

// An affine section's function body: the inputs it reads, then one expanded row per output.
std::string affine_body(const Section& s, CType type) {
  const char* T = type == CType::kFloat ? "float" : "double";
  std::string o;
  // Copy first so that out may alias raw; only the inputs some row uses (no unused
  // variables under -Wall -Werror, though a valid calibration uses all three).
  std::string decl;
  for (int k = 0; k < 3; ++k)
    if (!s.A.col(k).isZero(0.0))
      decl += fmt::format("{}{} = raw[{}]", decl.empty() ? "" : ", ", "xyz"[k], k);
  if (s.B)
    for (int k = 0; k < 3; ++k)
      if (!s.B->col(k).isZero(0.0))
        decl += fmt::format("{}a{} = acc[{}]", decl.empty() ? "" : ", ", "xyz"[k], k);
  if (!decl.empty())
    o += fmt::format("  const {} {};\n", T, decl);
  else
    o += "  (void)raw;\n";
  if (s.B && s.B->isZero(0.0)) o += "  (void)acc;\n";
  if (s.takes_temp) {
    o += "  /* the bias drifts with the temperature: its term is last in each row */\n";
    o += fmt::format("  const {} dt = temp - {};\n", T, c_literal(s.ref_temp_c, type));
  }
  for (int r = 0; r < 3; ++r) {
    std::string row = expanded_row(s, r, type);
    if (s.takes_temp && s.c_per_k[r] != 0.0)
      row += fmt::format(" {} {}*dt", s.c_per_k[r] < 0 ? '-' : '+',
                         c_literal(std::abs(s.c_per_k[r]), type));
    o += fmt::format("  out[{}] = {};\n", r, row);
  }
  o += "}\n\n";
  return o;
}

// One sensor's macros and its inline correction function.
std::string section_code(const Section& s, const std::string& prefix, const std::string& P,
                         CType type) {
  const std::string N = P + "_" + upper(s.name);
  if (s.accel) return extended_function(s, prefix, N, type);
  return affine_macros_and_signature(s, prefix, N, type) + affine_body(s, type);
}

}  // namespace

std::string c_header(const models::ImuCalibration& file, CType type, const std::string& prefix,
                     const std::string& source) {
  if (!is_c_identifier(prefix))
    throw InputError(
        fmt::format("prefix '{}' is not a C identifier (letters, digits, '_')", prefix));
  const std::string src = source.empty() ? "a plumb calibration" : source;
  const std::vector<Section> sections = sections_of(file, src);

  const std::string P = upper(prefix);
  const char* T = type == CType::kFloat ? "float" : "double";
  const std::string guard = P + "_CALIBRATION_H";
  std::string o = header_comment(file, sections, prefix, T, src);
  o += fmt::format("#ifndef {}\n#define {}\n\n", guard, guard);
  const bool needs_math = std::any_of(sections.begin(), sections.end(), [](const Section& s) {
    return s.accel && s.accel->kind == models::AccelModelKind::kAsymmetric;
  });
  if (needs_math) o += "#include <math.h>\n\n";
  o += "#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n";
  for (const auto& s : sections) o += section_code(s, prefix, P, type);
  o += "#ifdef __cplusplus\n}  /* extern \"C\" */\n#endif\n\n";
  o += fmt::format("#endif /* {} */\n", guard);
  return o;
}

}  // namespace plumb::formats
