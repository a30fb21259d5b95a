// The C header export: the header compiles as C99 and as C++11 with -Werror -pedantic, gives
// the library's numbers to float precision, and the seed's published result gives the seed's
// coefficients.

#include "plumb/formats/c_header.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <sstream>
#include <vector>

#include "plumb/core/error.hpp"
#include "plumb/formats/equations.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/io/imu_log.hpp"
#include "support/test_support.hpp"

namespace plumb {
namespace {

using formats::c_header;
using formats::c_literal;
using formats::CType;
using test::run_cli;
using test::TempDir;

bool have_compiler(const std::string& name) {
  return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

/// The raw rows each sensor's function is applied to.
struct Rows {
  std::vector<Eigen::Vector3d> accel, gyro, mag;
};

/// Rows as the C program sees them: rounded to `t`, so the library is given the same inputs.
Eigen::Vector3d as_c(const Eigen::Vector3d& v, CType t) {
  if (t == CType::kDouble) return v;
  return v.cast<float>().cast<double>();
}

/// A C program (valid C99 and C++11) that includes `header`, applies the correction of every
/// sensor in `rows` and prints `<sensor> <row> <x> <y> <z>` per row, at full precision.
std::string program(const std::string& header, const std::string& prefix, CType t, const Rows& rows,
                    bool g_sensitive = false) {
  const std::string T = t == CType::kFloat ? "float" : "double";
  std::string p = "#include <stdio.h>\n#include \"" + header + "\"\n\n";
  struct S {
    const char* name;
    const std::vector<Eigen::Vector3d>* rows;
  };
  const S sensors[] = {{"accel", &rows.accel}, {"gyro", &rows.gyro}, {"mag", &rows.mag}};
  for (const auto& s : sensors) {
    if (s.rows->empty()) continue;
    p += "static const " + T + " " + s.name + "_rows[][3] = {\n";
    for (const auto& r : *s.rows)
      p += "  {" + c_literal(r[0], t) + ", " + c_literal(r[1], t) + ", " + c_literal(r[2], t) +
           "},\n";
    p += "};\n";
  }
  p += "\nint main(void) {\n  " + T + " out[3];\n  unsigned i;\n";
  for (const auto& s : sensors) {
    if (s.rows->empty()) continue;
    const std::string n = s.name;
    p += "  for (i = 0; i < sizeof " + n + "_rows / sizeof " + n + "_rows[0]; ++i) {\n";
    if (n == "gyro" && g_sensitive) {
      // A g-sensitive gyro takes the calibrated accelerometer reading of the same row.
      p += "    " + T + " acc[3];\n";
      p += "    " + prefix + "_accel_correct(accel_rows[i], acc);\n";
      p += "    " + prefix + "_gyro_correct(gyro_rows[i], acc, out);\n";
    } else {
      p += "    " + prefix + "_" + n + "_correct(" + n + "_rows[i], out);\n";
    }
    p += "    printf(\"" + n + " %u %.17g %.17g %.17g\\n\", i, (double)out[0], (double)out[1], " +
         "(double)out[2]);\n  }\n";
  }
  p += "  return 0;\n}\n";
  return p;
}

/// Compiles `source` (C or C++ by `compiler`) in `dir` with the strict flags and runs it;
/// the program's stdout, or nullopt after recording a failure with the compiler's messages.
std::optional<std::string> compile_and_run(const TempDir& dir, const std::string& compiler,
                                           const std::string& std_flag, const std::string& source) {
  const std::string exe = dir.path("prog_" + compiler), log = dir.path("build_" + compiler);
  const std::string cmd = compiler + " " + std_flag + " -Wall -Wextra -Werror -pedantic -I" +
                          dir.path("") + " " + source + " -o " + exe + " -lm >" + log + " 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    ADD_FAILURE() << cmd << "\n" << test::slurp(log);
    return std::nullopt;
  }
  const std::string out = dir.path("out_" + compiler);
  if (std::system((exe + " >" + out).c_str()) != 0) {
    ADD_FAILURE() << exe << " failed";
    return std::nullopt;
  }
  return test::slurp(out);
}

struct Affine {
  Eigen::Matrix3d A;
  Eigen::Vector3d c;
};

/// Compares the program's output with the library's apply(), relative to the size of the
/// terms summed (a float sum of terms of size s is good to about 1e-7·s, whatever the
/// result's size). Returns the largest relative difference.
double compare(const std::string& output, CType t, const Rows& rows,
               const models::ImuCalibration& cal, double tol) {
  double worst = 0;
  std::istringstream in(output);
  std::string sensor;
  std::size_t i = 0, lines = 0;
  Eigen::Vector3d got;
  while (in >> sensor >> i >> got[0] >> got[1] >> got[2]) {
    ++lines;
    Eigen::Vector3d raw, expected;
    Affine f;
    if (sensor == "accel") {
      raw = as_c(rows.accel.at(i), t);
      const auto& m = cal.accelerometer->model;
      expected = m.apply(raw, kNoTemperature);
      f = {m.matrix(), -m.matrix() * m.bias};
    } else if (sensor == "gyro") {
      raw = as_c(rows.gyro.at(i), t);
      const auto& m = cal.gyroscope->model;
      f = {m.matrix, -m.matrix * m.bias};
      if (m.g_sensitive()) {
        const auto& am = cal.accelerometer->model;
        const double to_mps2 = accel_factor(am.output_units, AccelUnits::kMetersPerSecond2);
        const Eigen::Vector3d a = am.apply(as_c(rows.accel.at(i), t), kNoTemperature);
        expected = m.apply(raw, a * to_mps2, kNoTemperature);
        f.c += (m.g_sensitivity * to_mps2).cwiseAbs() * a.cwiseAbs();  // in the tolerance
      } else {
        expected = m.apply(raw, Eigen::Vector3d::Zero(), kNoTemperature);
      }
    } else {
      raw = as_c(rows.mag.at(i), t);
      const auto& m = cal.magnetometer->model;
      expected = m.apply(raw);
      f = {m.matrix, -m.matrix * m.offset};
    }
    const Eigen::Vector3d scale = f.A.cwiseAbs() * raw.cwiseAbs() + f.c.cwiseAbs();
    for (int k = 0; k < 3; ++k) {
      const double rel = std::abs(got[k] - expected[k]) / scale[k];
      worst = std::max(worst, rel);
      EXPECT_LE(rel, tol) << sensor << " row " << i << " axis " << k << ": C " << got[k]
                          << ", library " << expected[k];
    }
  }
  EXPECT_EQ(lines, rows.accel.size() + rows.gyro.size() + rows.mag.size()) << output;
  return worst;
}

/// Writes the header and the test program into `dir`, builds and runs it as C and as C++,
/// and compares with the library. Skips (saying so) when there is no compiler.
void round_trip(const TempDir& dir, const std::string& header_text, CType t, const Rows& rows,
                const models::ImuCalibration& cal, double tol, const std::string& label) {
  dir.write("plumb_calibration.h", header_text);
  const std::string prog = program("plumb_calibration.h", "plumb", t, rows,
                                   cal.gyroscope && cal.gyroscope->model.g_sensitive());
  const std::string c_src = dir.write("prog.c", prog), cxx_src = dir.write("prog.cpp", prog);
  bool any = false;
  if (have_compiler("cc")) {
    any = true;
    if (auto out = compile_and_run(dir, "cc", "-std=c99", c_src))
      std::printf("[ %s ] C99:   max relative difference to the library %.3g\n", label.c_str(),
                  compare(*out, t, rows, cal, tol));
  }
  if (have_compiler("c++")) {
    any = true;
    if (auto out = compile_and_run(dir, "c++", "-std=c++11", cxx_src))
      std::printf("[ %s ] C++11: max relative difference to the library %.3g\n", label.c_str(),
                  compare(*out, t, rows, cal, tol));
  }
  if (!any) PLUMB_SKIP_UNLESS_CI("skipped: no C compiler (cc) or C++ compiler (c++) on the PATH");
}

TEST(CHeaderExport, RoundTripCalibrateExportCompileMatchesApplyToFloatPrecision) {
  TempDir dir;
  const std::string rec = dir.path("rec.csv"), cal_path = dir.path("calib.yaml");
  ASSERT_EQ(run_cli("simulate -q -o " + rec + " --seed 11").exit_code, 0);
  const auto cr = run_cli("calibrate -q " + rec + " -o " + cal_path);
  ASSERT_EQ(cr.exit_code, 0) << cr.err;
  const auto ex = run_cli("export " + cal_path + " --format c -o " + dir.path("header.h"));
  ASSERT_EQ(ex.exit_code, 0) << ex.err;
  const auto cal = io::read_calibration(cal_path);
  ASSERT_TRUE(cal.accelerometer && cal.gyroscope);
  // The simulated raw counts, still and turning: every 97th row.
  const auto log = io::read_log(rec);
  Rows rows;
  for (std::size_t i = 0; i < log.size(); i += 97) {
    rows.accel.push_back(log.accel_raw[i]);
    rows.gyro.push_back(log.gyro_raw[i]);
  }
  ASSERT_GT(rows.accel.size(), 50u);
  round_trip(dir, test::slurp(dir.path("header.h")), CType::kFloat, rows, cal, 1e-6,
             "counts, float");
}

/// Every sensor, physical units, a rotated gyroscope and a magnetometer aligned to the
/// accelerometer: float to float precision, double to double precision.
models::ImuCalibration three_sensors() {
  models::ImuCalibration f;
  models::AccelModel a;
  a.input_units = AccelUnits::kG;
  a.output_units = AccelUnits::kMetersPerSecond2;
  a.bias << 0.012, -0.034, 0.021;
  a.scale = Eigen::Vector3d(1.0064, 0.9969, 0.9937) * kStandardGravity;
  a.nonorthogonality << -0.0156, 0.0531, 0.0034;
  f.accelerometer = models::AccelBlock{a, std::nullopt, std::nullopt};
  models::GyroModel g;
  g.input_units = GyroUnits::kDegPerSecond;
  g.output_units = GyroUnits::kRadPerSecond;
  g.bias << 1.2, -0.4, 0.6;
  g.matrix << 1.012, 0.004, -0.011, -0.006, 0.991, 0.008, 0.015, -0.003, 1.005;
  g.matrix /= kDegPerRad;
  f.gyroscope = models::GyroBlock{g, std::nullopt, std::nullopt};
  models::MagModel m;
  m.input_units = MagUnits::kCounts;
  m.offset << 120, -340, 55;
  m.matrix << 2.1e-3, 4e-5, -1e-5, 3e-5, 1.9e-3, 2e-5, -2e-5, 1e-5, 2.0e-3;
  m.aligned_to_accelerometer = true;
  f.magnetometer = models::MagBlock{m, std::nullopt, std::nullopt, std::nullopt};
  return f;
}

Rows some_rows(int n) {
  Rows r;
  for (int i = 0; i < n; ++i) {
    const double s = std::sin(0.37 * i), c = std::cos(0.91 * i);
    r.accel.push_back(Eigen::Vector3d(s, c, 0.5 * s * c) * 1.3);
    r.gyro.push_back(Eigen::Vector3d(120 * c, -250 * s, 33.3 * s * c));
    r.mag.push_back(Eigen::Vector3d(400 * s + 120, -350 * c - 340, 420 * s * c + 55));
  }
  return r;
}

TEST(CHeaderExport, AllSensorsCompileAndMatchInFloatAndDouble) {
  const auto cal = three_sensors();
  const Rows rows = some_rows(64);
  {
    TempDir dir;
    round_trip(dir, c_header(cal, CType::kFloat), CType::kFloat, rows, cal, 1e-6,
               "3 sensors, float");
  }
  {
    TempDir dir;
    round_trip(dir, c_header(cal, CType::kDouble), CType::kDouble, rows, cal, 1e-14,
               "3 sensors, double");
  }
}

TEST(CHeaderExport, GSensitiveGyroTakesTheCalibratedAccelerationAndMatches) {
  auto cal = three_sensors();
  cal.gyroscope->model.g_sensitivity << 1.6e-5, 6.1e-5, 1.36e-4, -2.65e-4, 1.7e-5, 1.74e-4,
      -1.40e-4, -1.67e-4, 4.9e-5;
  const Rows rows = some_rows(64);
  const std::string h = c_header(cal, CType::kDouble);
  EXPECT_NE(h.find("plumb_gyro_correct(const double raw[3], const double acc[3], double out[3])"),
            std::string::npos);
  EXPECT_NE(h.find("PLUMB_GYRO_G_SENSITIVITY"), std::string::npos);
  TempDir dir;
  round_trip(dir, h, CType::kDouble, rows, cal, 1e-14, "g-sensitive gyro, double");
}

TEST(GyroEquations, GSensitiveTermsComeBeforeTheOffsetInTheAccelerometersUnits) {
  models::GyroModel m;
  m.matrix = Eigen::Matrix3d::Identity();
  m.bias << 0.5, 0, 0;
  m.g_sensitivity << 0, 0.002, 0, 0, 0, 0, 0, 0, 0;  // rad/s per m/s^2
  // The accelerometer outputs g: the coefficient on ACC_fy is G·9.80665.
  const auto eq = formats::gyro_equations(m, 4, kStandardGravity);
  ASSERT_EQ(eq.size(), 3u);
  EXPECT_EQ(eq[0], "GYR_fx = 1.0000*gyr_nx - 0.0196*ACC_fy - 0.5000");
  EXPECT_EQ(eq[1], "GYR_fy = 1.0000*gyr_ny + 0.0000");
}

TEST(CHeaderExport, HeaderSaysUnitsDirectionAndModel) {
  const std::string h = c_header(three_sensors(), CType::kFloat, "plumb", "calib.yaml");
  for (const char* want :
       {"#ifndef PLUMB_CALIBRATION_H", "extern \"C\"", "calib.yaml",
        "static inline void plumb_accel_correct(const float raw[3], float out[3])",
        "static inline void plumb_gyro_correct(const float raw[3], float out[3])",
        "static inline void plumb_mag_correct(const float raw[3], float out[3])",
        "input:  raw accelerometer reading [g]", "output: calibrated specific force [m/s^2]",
        "input:  raw angular rate [deg/s]", "calibrated angular rate [rad/s]",
        "a = T*S*(a_raw - b)", "w = M*(w_raw - b_g)", "m = R_a_m*A*(m_raw - h)",
        "maps a RAW reading", "It does not run the", "#define PLUMB_ACCEL_INPUT_UNITS \"g\"",
        "#define PLUMB_GYRO_MATRIX {{", "GYR_fx = ", "MAG_fz = "})
    EXPECT_NE(h.find(want), std::string::npos) << "missing: " << want << "\n" << h;
  EXPECT_EQ(h.find("double"), std::string::npos) << "a float header computes in float";
}

TEST(CHeaderExport, SeedResultGivesTheSeedCoefficients) {
  // The seed's published accelerometer result (DEVELOPERS.md), input and output in g, written
  // by hand: model keys only, no fit block.
  TempDir dir;
  const std::string path = dir.write("seed.yaml",
                                     "format: plumb-calibration/1\n"
                                     "accelerometer:\n"
                                     "  input_units: g\n"
                                     "  output_units: g\n"
                                     "  bias: [0.0009, -0.0052, 0.0136]\n"
                                     "  scale: [1.0064, 0.9969, 0.9937]\n"
                                     "  nonorthogonality: [-0.0156, 0.0531, 0.0034]\n");
  const auto cal = io::read_calibration(path);
  ASSERT_TRUE(cal.accelerometer);
  EXPECT_FALSE(cal.accelerometer->fit);
  const std::string h = c_header(cal, CType::kFloat, "plumb", path);
  // The 4-decimal lines for people: 1.0064, -0.0157, 0.9969, 0.0534, 0.0034, 0.9937.
  for (const char* line :
       {" *     ACC_fx = 1.0064*acc_nx - 0.0009\n",
        " *     ACC_fy = -0.0157*acc_nx + 0.9969*acc_ny + 0.0052\n",
        " *     ACC_fz = 0.0534*acc_nx + 0.0034*acc_ny + 0.9937*acc_nz - 0.0135\n"})
    EXPECT_NE(h.find(line), std::string::npos) << "missing:\n" << line << "in\n" << h;
  // The code: the same coefficients at full float precision, the bias folded into the offset.
  const Eigen::Matrix3d A = cal.accelerometer->model.matrix();
  const Eigen::Vector3d c = -A * cal.accelerometer->model.bias;
  const std::string r0 = "  out[0] = " + c_literal(A(0, 0), CType::kFloat) + "*x - " +
                         c_literal(-c[0], CType::kFloat) + ";\n";
  const std::string r1 = "  out[1] = " + c_literal(A(1, 0), CType::kFloat) + "*x + " +
                         c_literal(A(1, 1), CType::kFloat) + "*y + " +
                         c_literal(c[1], CType::kFloat) + ";\n";
  const std::string r2 = "  out[2] = " + c_literal(A(2, 0), CType::kFloat) + "*x + " +
                         c_literal(A(2, 1), CType::kFloat) + "*y + " +
                         c_literal(A(2, 2), CType::kFloat) + "*z - " +
                         c_literal(-c[2], CType::kFloat) + ";\n";
  for (const auto& r : {r0, r1, r2}) EXPECT_NE(h.find(r), std::string::npos) << r << "in\n" << h;
  EXPECT_EQ(c_literal(A(1, 0), CType::kFloat), "-0.0156998392f");
  const double seed[6] = {1.0064, -0.0157, 0.9969, 0.0534, 0.0034, 0.9937};
  const double full[6] = {A(0, 0), A(1, 0), A(1, 1), A(2, 0), A(2, 1), A(2, 2)};
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(full[i], seed[i], 0.5e-4) << i;
    // The literal reads back as the float nearest the exact product (full precision).
    const std::string lit = c_literal(full[i], CType::kFloat);
    EXPECT_EQ(std::strtof(lit.c_str(), nullptr), static_cast<float>(full[i])) << lit;
  }
  std::printf(
      "[ seed ] %s\n",
      h.substr(h.find("  out[0]"), h.find("}\n", h.find("  out[0]")) - h.find("  out[0]")).c_str());
  // The command line gives the same text.
  const auto r = run_cli("export " + path + " --format c");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, h);
  // And the header compiles and applies.
  Rows rows;
  rows.accel = {{0, 0, 1}, {1, 0, 0}, {-0.5, 0.7, 0.5}};
  round_trip(dir, h, CType::kFloat, rows, cal, 1e-6, "seed, float");
}

TEST(CHeaderExport, LiteralsReadBackAndAreAlwaysCLiterals) {
  EXPECT_EQ(c_literal(1.0, CType::kFloat), "1.0f");
  EXPECT_EQ(c_literal(-2.0, CType::kDouble), "-2.0");
  EXPECT_EQ(c_literal(0.1, CType::kDouble), "0.10000000000000001");
  EXPECT_EQ(c_literal(0.1, CType::kFloat), "0.100000001f");
  EXPECT_EQ(c_literal(1e-5, CType::kFloat), "9.99999975e-06f");
  EXPECT_EQ(c_literal(1e20, CType::kDouble), "1e+20");
  for (double v : {1.0 / 3.0, -6.1426e-5, 9.80665, 1e-30, 123456789.0}) {
    EXPECT_EQ(std::strtod(c_literal(v, CType::kDouble).c_str(), nullptr), v);
    EXPECT_EQ(std::strtof(c_literal(v, CType::kFloat).c_str(), nullptr), static_cast<float>(v));
  }
}

TEST(CHeaderExport, PrefixNamesEverythingAndMustBeAnIdentifier) {
  const auto cal = three_sensors();
  const std::string h = c_header(cal, CType::kDouble, "imu0");
  EXPECT_NE(h.find("#ifndef IMU0_CALIBRATION_H"), std::string::npos);
  EXPECT_NE(h.find("static inline void imu0_gyro_correct(const double raw[3], double out[3])"),
            std::string::npos);
  EXPECT_NE(h.find("#define IMU0_MAG_OFFSET {"), std::string::npos);
  EXPECT_THROW(c_header(cal, CType::kFloat, "9lives"), InputError);
  EXPECT_THROW(c_header(cal, CType::kFloat, "my-imu"), InputError);
  EXPECT_THROW(c_header(cal, CType::kFloat, ""), InputError);
}

}  // namespace
}  // namespace plumb

namespace plumb::formats {
namespace {

// The extended accelerometer models and a gyroscope bias that follows the
// temperature, compiled as C99 and C++11 with -Werror and compared with the library.
TEST(CHeaderExport, ExtendedModelsAndTemperatureCompileAndMatch) {
  if (!have_compiler("cc")) PLUMB_SKIP_UNLESS_CI("skipped: no C compiler (cc) on the PATH");
  const Rows rows = some_rows(32);
  for (auto kind : {models::AccelModelKind::kQuadratic, models::AccelModelKind::kAsymmetric,
                    models::AccelModelKind::kTemperature}) {
    models::ImuCalibration cal = three_sensors();
    cal.magnetometer.reset();
    auto& m = cal.accelerometer->model;
    m.kind = kind;
    m.quadratic << 0.003, -0.002, 0.004;
    m.asymmetry << 0.002, -0.003, 0.0015;
    m.reference_temp_c = 30.0;
    m.bias_temp = 1e-3 * m.bias.cwiseAbs() + Eigen::Vector3d::Constant(0.01);
    m.scale_temp << 2e-4, -1.5e-4, 1e-4;
    auto& g = cal.gyroscope->model;
    g.reference_temp_c = 30.0;
    g.bias_temp = 1e-3 * g.bias.cwiseAbs() + Eigen::Vector3d::Constant(0.02);
    const std::string h = c_header(cal, CType::kDouble);
    EXPECT_NE(h.find(fmt::format("#define PLUMB_ACCEL_MODEL \"{}\"", models::to_string(kind))),
              std::string::npos);
    const bool temp_accel = kind == models::AccelModelKind::kTemperature;
    EXPECT_NE(h.find("plumb_gyro_correct(const double raw[3], double temp, double out[3])"),
              std::string::npos)
        << h;
    const double temp_c = 26.5;
    std::string p = "#include <stdio.h>\n#include \"plumb_calibration.h\"\n\nint main(void) {\n";
    p += "  double out[3];\n";
    for (std::size_t i = 0; i < rows.accel.size(); ++i) {
      const auto& a = rows.accel[i];
      const auto& w = rows.gyro[i];
      p += fmt::format("  {{ const double a[3] = {{{}, {}, {}}}, w[3] = {{{}, {}, {}}};\n",
                       c_literal(a[0], CType::kDouble), c_literal(a[1], CType::kDouble),
                       c_literal(a[2], CType::kDouble), c_literal(w[0], CType::kDouble),
                       c_literal(w[1], CType::kDouble), c_literal(w[2], CType::kDouble));
      p += fmt::format("    plumb_accel_correct(a, {}out);\n", temp_accel ? "26.5, " : "");
      p += fmt::format("    printf(\"accel {} %.17g %.17g %.17g\\n\", out[0], out[1], out[2]);\n",
                       i);
      p += "    plumb_gyro_correct(w, 26.5, out);\n";
      p += fmt::format("    printf(\"gyro {} %.17g %.17g %.17g\\n\", out[0], out[1], out[2]); }}\n",
                       i);
    }
    p += "  return 0;\n}\n";
    TempDir dir;
    dir.write("plumb_calibration.h", h);
    const std::string src = dir.write("prog.c", p);
    const auto out = compile_and_run(dir, "cc", "-std=c99", src);
    ASSERT_TRUE(out) << h;
    std::istringstream in(*out);
    std::string sensor;
    std::size_t i = 0, lines = 0;
    Eigen::Vector3d got;
    double worst = 0;
    while (in >> sensor >> i >> got[0] >> got[1] >> got[2]) {
      ++lines;
      const Eigen::Vector3d expected =
          sensor == "accel" ? m.apply(rows.accel.at(i), temp_c)
                            : g.apply(rows.gyro.at(i), Eigen::Vector3d::Zero(), temp_c);
      const double rel = (got - expected).norm() / std::max(1e-300, expected.norm());
      worst = std::max(worst, rel);
      EXPECT_LT(rel, 1e-12) << models::to_string(kind) << " " << sensor << " row " << i;
    }
    EXPECT_EQ(lines, 2 * rows.accel.size());
    std::printf("[ %s ] C99: max relative difference to the library %.3g\n",
                std::string(models::to_string(kind)).c_str(), worst);
  }
}

}  // namespace
}  // namespace plumb::formats
