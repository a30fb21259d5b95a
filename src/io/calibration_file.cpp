#include "plumb/io/calibration_file.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "plumb/core/error.hpp"
#include "plumb/io/text_file.hpp"
#include "yaml_checks.hpp"

namespace plumb::io {
namespace {

std::string vec(const Eigen::Vector3d& v) { return fmt::format("[{}, {}, {}]", v[0], v[1], v[2]); }
std::string mat(const Eigen::Matrix3d& m) {
  return fmt::format("[{}, {}, {}]", vec(m.row(0).transpose()), vec(m.row(1).transpose()),
                     vec(m.row(2).transpose()));
}

[[noreturn]] void bad(const std::string& source, const std::string& what) {
  throw InputError(fmt::format("{}: {}", source, what));
}

// A calibration file is a few nested mappings; yaml-cpp's recursive-descent parser would run
// out of stack on a hostile file nested thousands deep, so such files are refused before
// it sees them. Counted: flow brackets outside quotes and comments, block sequence entries
// opened on one line ("- - - x"), and indentation.
constexpr std::size_t kMaxBytes = kMaxSmallFileBytes;
constexpr int kMaxDepth = 64;

void check_shape(const std::string& text, const std::string& source) {
  if (text.size() > kMaxBytes)
    bad(source, fmt::format("larger than {} bytes: not a plumb calibration file", kMaxBytes));
  int depth = 0, line = 1;
  std::size_t i = 0;
  const std::size_t n = text.size();
  auto too_deep = [&] {
    bad(source, fmt::format("line {}: nested deeper than {} levels: not a plumb calibration file",
                            line, kMaxDepth));
  };
  // A quote opens a quoted scalar only where a scalar starts (not the one in "don't").
  auto starts_scalar = [&](std::size_t at) {
    while (at > 0 && (text[at - 1] == ' ' || text[at - 1] == '\t')) --at;
    if (at == 0 || text[at - 1] == '\n') return true;
    const char p = text[at - 1];
    return p == ':' || p == '[' || p == '{' || p == ',' || p == '-' || p == '?';
  };
  while (i < n) {
    // At a line start: indentation and "- " entries.
    std::size_t col = 0;
    while (i < n && (text[i] == ' ' || text[i] == '\t')) ++i, ++col;
    int entries = 0;
    while (i + 1 < n && (text[i] == '-' || text[i] == '?') && (text[i + 1] == ' ')) {
      ++entries;
      i += 2;
      while (i < n && text[i] == ' ') ++i;
    }
    if (col > 4 * kMaxDepth || entries > kMaxDepth) too_deep();
    for (; i < n && text[i] != '\n'; ++i) {
      const char c = text[i];
      if (c == '#' && (i == 0 || text[i - 1] == ' ' || text[i - 1] == '\t')) {
        while (i < n && text[i] != '\n') ++i;
        break;
      }
      if ((c == '"' || c == '\'') && starts_scalar(i)) {
        for (++i; i < n && text[i] != c; ++i) {
          if (text[i] == '\\' && c == '"') ++i;
          if (i < n && text[i] == '\n') ++line;
        }
        if (i >= n) break;
      } else if (c == '[' || c == '{') {
        if (++depth > kMaxDepth) too_deep();
      } else if ((c == ']' || c == '}') && depth > 0) {
        --depth;
      }
    }
    ++i;
    ++line;
  }
}

void expect_map(const YAML::Node& node, const std::string& where, const std::string& source) {
  if (!node.IsMap())
    bad(source,
        fmt::format("{}: expected a mapping of keys (line {})", where, node.Mark().line + 1));
}

// A scalar's text; a list or mapping where text belongs is an error naming the key.
std::string text_of(const YAML::Node& n, const std::string& where, const std::string& source) {
  if (!n.IsScalar())
    bad(source, fmt::format("{}: expected a single value (line {})", where, n.Mark().line + 1));
  return n.Scalar();
}

void check_keys(const YAML::Node& node, const std::string& where,
                const std::set<std::string>& allowed, const std::string& source) {
  expect_map(node, where, source);
  for (const auto& kv : node) {
    const auto key = text_of(kv.first, where + " key", source);
    if (!allowed.contains(key))
      bad(source,
          fmt::format("{}: unknown key '{}' (known: {})", where, key, fmt::join(allowed, ", ")));
  }
}

YAML::Node need(const YAML::Node& node, const std::string& key, const std::string& where,
                const std::string& source) {
  const YAML::Node n = node[key];
  if (!n) bad(source, fmt::format("{}: missing key '{}'", where, key));
  return n;
}

double number(const YAML::Node& n, const std::string& where, const std::string& source) {
  double v = 0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    bad(source, fmt::format("{}: expected a number (line {})", where, n.Mark().line + 1));
  }
  // yaml-cpp reads .nan and .inf; no parameter or figure of a calibration is either.
  if (!std::isfinite(v))
    bad(source, fmt::format("{}: expected a finite number (line {})", where, n.Mark().line + 1));
  return v;
}

// A count (poses, samples): a whole number from 0 to 1e15, so the conversion is exact.
std::size_t count(const YAML::Node& n, const std::string& where, const std::string& source) {
  const double v = number(n, where, source);
  if (!(v >= 0 && v <= 1e15 && v == std::floor(v)))
    bad(source, fmt::format("{}: expected a whole number of 0 or more (line {})", where,
                            n.Mark().line + 1));
  return static_cast<std::size_t>(v);
}

Eigen::Vector3d vector3(const YAML::Node& n, const std::string& where, const std::string& source) {
  if (!n.IsSequence() || n.size() != 3)
    bad(source,
        fmt::format("{}: expected a list of 3 numbers (line {})", where, n.Mark().line + 1));
  return {number(n[0], where, source), number(n[1], where, source), number(n[2], where, source)};
}

Eigen::Matrix3d matrix3(const YAML::Node& n, const std::string& where, const std::string& source) {
  if (!n.IsSequence() || n.size() != 3)
    bad(source,
        fmt::format("{}: expected 3 rows of 3 numbers (line {})", where, n.Mark().line + 1));
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) m.row(r) = vector3(n[r], where, source).transpose();
  return m;
}

template <typename Units, typename Parse>
Units units(const YAML::Node& node, const std::string& key, const std::string& where,
            const std::string& source, Parse parse) {
  const auto text = text_of(need(node, key, where, source), where + "." + key, source);
  auto u = parse(text);
  if (!u) bad(source, fmt::format("{}.{}: unknown units '{}'", where, key, text));
  return *u;
}

// The extended model's keys: which belong to which model.
struct ExtraKey {
  const char* key;
  models::AccelModelKind kind;
};
constexpr ExtraKey kAccelExtraKeys[] = {
    {"quadratic", models::AccelModelKind::kQuadratic},
    {"asymmetry", models::AccelModelKind::kAsymmetric},
    {"asymmetry_width", models::AccelModelKind::kAsymmetric},
    {"reference_temperature", models::AccelModelKind::kTemperature},
    {"bias_temperature", models::AccelModelKind::kTemperature},
    {"scale_temperature", models::AccelModelKind::kTemperature}};

// The extra parameter vectors' keys in AccelModel::extra_params() order.
std::vector<const char*> extra_vector_keys(models::AccelModelKind kind) {
  switch (kind) {
    case models::AccelModelKind::kQuadratic:
      return {"quadratic"};
    case models::AccelModelKind::kAsymmetric:
      return {"asymmetry"};
    case models::AccelModelKind::kTemperature:
      return {"bias_temperature", "scale_temperature"};
    case models::AccelModelKind::kLinear:
      break;
  }
  return {};
}

Eigen::VectorXd extra_vectors(const YAML::Node& n, models::AccelModelKind kind,
                              const std::string& w, const std::string& source) {
  const auto keys = extra_vector_keys(kind);
  Eigen::VectorXd e(3 * static_cast<Eigen::Index>(keys.size()));
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const Eigen::Vector3d v = vector3(need(n, keys[i], w, source), w + "." + keys[i], source);
    e.segment<3>(3 * static_cast<Eigen::Index>(i)) = v;
  }
  return e;
}

const char* accel_model_comment(models::AccelModelKind kind) {
  switch (kind) {
    case models::AccelModelKind::kLinear:
      return "calibrated = T*S*(raw - bias), T unit lower-triangular";
    case models::AccelModelKind::kQuadratic:
      return "calibrated = T*(y + q*y^2), y = S*(raw - bias) per axis";
    case models::AccelModelKind::kAsymmetric:
      return "calibrated = T*y*(1 + alpha*tanh(y/width)), y = S*(raw - bias) per axis";
    case models::AccelModelKind::kTemperature:
      return "calibrated = T*S(temp)*(raw - bias(temp)), both linear in temp - ref";
  }
  return "";
}

models::AccelBlock parse_accel(const YAML::Node& n, const std::string& source) {
  const std::string w = "accelerometer";
  std::set<std::string> keys = {"model",  "input_units", "output_units",
                                "bias",   "scale",       "nonorthogonality",
                                "matrix", "sigma",       "fit"};
  for (const auto& k : kAccelExtraKeys) keys.emplace(k.key);
  check_keys(n, w, keys, source);
  models::AccelBlock b;
  if (n["model"]) {
    const auto text = text_of(n["model"], w + ".model", source);
    const auto kind = models::parse_accel_model_kind(text);
    if (!kind)
      bad(source, fmt::format("{}.model: '{}' is not known to this version (known: linear, "
                              "quadratic, asymmetric, temperature)",
                              w, text));
    b.model.kind = *kind;
  }
  for (const auto& k : kAccelExtraKeys)
    if (n[k.key] && k.kind != b.model.kind)
      bad(source, fmt::format("{}.{}: belongs to model {}, but the model is {}", w, k.key,
                              models::to_string(k.kind), models::to_string(b.model.kind)));
  b.model.input_units = units<AccelUnits>(n, "input_units", w, source, parse_accel_units);
  b.model.output_units = units<AccelUnits>(n, "output_units", w, source, parse_accel_units);
  b.model.bias = vector3(need(n, "bias", w, source), w + ".bias", source);
  if (n["scale"]) {
    b.model.scale = vector3(n["scale"], w + ".scale", source);
    b.model.nonorthogonality = n["nonorthogonality"]
                                   ? vector3(n["nonorthogonality"], w + ".nonorthogonality", source)
                                   : Eigen::Vector3d::Zero();
    if (n["matrix"]) {
      const Eigen::Matrix3d m = matrix3(n["matrix"], w + ".matrix", source);
      if ((m - b.model.matrix()).norm() > 1e-6 * m.norm())
        bad(source, fmt::format("{}: 'matrix' is not T*S of 'scale' and 'nonorthogonality'", w));
    }
  } else if (n["matrix"]) {
    const Eigen::Matrix3d m = matrix3(n["matrix"], w + ".matrix", source);
    if (std::abs(m(0, 1)) + std::abs(m(0, 2)) + std::abs(m(1, 2)) > 1e-12 * m.norm())
      bad(source, fmt::format("{}.matrix: must be lower triangular (T*S) for the linear model", w));
    b.model.scale = m.diagonal();
    b.model.nonorthogonality << m(1, 0) / m(0, 0), m(2, 0) / m(0, 0), m(2, 1) / m(1, 1);
  } else {
    bad(source, fmt::format("{}: missing key 'scale' (or 'matrix')", w));
  }
  if (!b.model.linear()) {
    b.model.set_extra_params(extra_vectors(n, b.model.kind, w, source));
    if (b.model.needs_temperature())
      b.model.reference_temp_c =
          number(need(n, "reference_temperature", w, source), w + ".reference_temperature", source);
    if (n["asymmetry_width"]) {
      const double width = number(n["asymmetry_width"], w + ".asymmetry_width", source);
      if (std::abs(width - b.model.asymmetry_width()) > 1e-9 * b.model.asymmetry_width())
        bad(source,
            fmt::format("{}.asymmetry_width: {:g} is not this version's width {:g} {} "
                        "(0.02 g)",
                        w, width, b.model.asymmetry_width(), to_string(b.model.output_units)));
    }
  }
  if (n["sigma"]) {
    const auto& s = n["sigma"];
    std::set<std::string> sigma_keys = {"bias", "scale", "nonorthogonality"};
    for (const char* k : extra_vector_keys(b.model.kind)) sigma_keys.emplace(k);
    check_keys(s, w + ".sigma", sigma_keys, source);
    // Read before the comma initializer: one that a throw leaves half-filled asserts
    // (found by fuzzing with Eigen's assertions on).
    const Eigen::Vector3d sb =
        vector3(need(s, "bias", w + ".sigma", source), w + ".sigma.bias", source);
    const Eigen::Vector3d ss =
        vector3(need(s, "scale", w + ".sigma", source), w + ".sigma.scale", source);
    const Eigen::Vector3d sn = vector3(need(s, "nonorthogonality", w + ".sigma", source),
                                       w + ".sigma.nonorthogonality", source);
    models::AccelModel::Params p;
    p << sb, ss, sn;
    b.sigma = p;
    if (!b.model.linear()) b.extra_sigma = extra_vectors(s, b.model.kind, w + ".sigma", source);
  }
  if (n["fit"]) {
    const auto& f = n["fit"];
    const std::string fw = w + ".fit";
    check_keys(f, fw,
               {"poses", "rmse_before", "rmse_after", "units", "before_model", "gravity",
                "threshold_factor", "rmse_held_out", "data", "quasi_static_windows"},
               source);
    models::AccelFitInfo fi;
    fi.poses = count(need(f, "poses", fw, source), fw + ".poses", source);
    fi.rmse_before = number(need(f, "rmse_before", fw, source), fw + ".rmse_before", source);
    fi.rmse_after = number(need(f, "rmse_after", fw, source), fw + ".rmse_after", source);
    fi.units = units<AccelUnits>(f, "units", fw, source, parse_accel_units);
    if (f["before_model"])
      fi.before_model = text_of(f["before_model"], fw + ".before_model", source);
    if (f["gravity"]) fi.gravity = number(f["gravity"], fw + ".gravity", source);
    if (f["threshold_factor"])
      fi.threshold_factor = number(f["threshold_factor"], fw + ".threshold_factor", source);
    if (f["rmse_held_out"])
      fi.rmse_held_out = number(f["rmse_held_out"], fw + ".rmse_held_out", source);
    if (f["data"]) fi.data = text_of(f["data"], fw + ".data", source);
    if (f["quasi_static_windows"])
      fi.quasi_static = count(f["quasi_static_windows"], fw + ".quasi_static_windows", source);
    b.fit = fi;
  }
  if (!(b.model.scale.minCoeff() > 0))
    bad(source, fmt::format("{}.scale: scale factors must be positive", w));
  return b;
}

models::GyroBlock parse_gyro(const YAML::Node& n, const std::string& source) {
  const std::string w = "gyroscope";
  check_keys(n, w,
             {"model", "input_units", "output_units", "bias", "matrix", "g_sensitivity", "sigma",
              "fit", "decomposition", "bias_temperature", "reference_temperature"},
             source);
  models::GyroBlock b;
  const std::string model = n["model"] ? n["model"].as<std::string>() : "matrix";
  if (model != "matrix" && model != "g-sensitive")
    bad(source,
        fmt::format("{}.model: unknown model '{}' (expected matrix or g-sensitive)", w, model));
  if ((model == "g-sensitive") != static_cast<bool>(n["g_sensitivity"]))
    bad(source, fmt::format("{}: model '{}' {} a g_sensitivity key", w, model,
                            model == "g-sensitive" ? "needs" : "does not take"));
  if (n["g_sensitivity"])
    b.model.g_sensitivity = matrix3(n["g_sensitivity"], w + ".g_sensitivity", source);
  b.model.input_units = units<GyroUnits>(n, "input_units", w, source, parse_gyro_units);
  b.model.output_units = units<GyroUnits>(n, "output_units", w, source, parse_gyro_units);
  b.model.bias = vector3(need(n, "bias", w, source), w + ".bias", source);
  b.model.matrix = matrix3(need(n, "matrix", w, source), w + ".matrix", source);
  if (std::abs(b.model.matrix.determinant()) < 1e-300)
    bad(source, fmt::format("{}.matrix: singular", w));
  if (static_cast<bool>(n["bias_temperature"]) != static_cast<bool>(n["reference_temperature"]))
    bad(source, fmt::format("{}: bias_temperature and reference_temperature go together", w));
  if (n["bias_temperature"]) {
    b.model.bias_temp = vector3(n["bias_temperature"], w + ".bias_temperature", source);
    b.model.reference_temp_c =
        number(n["reference_temperature"], w + ".reference_temperature", source);
  }
  if (n["sigma"]) {
    const auto& s = n["sigma"];
    check_keys(s, w + ".sigma", {"bias", "matrix", "g_sensitivity", "bias_temperature"}, source);
    if (s["bias_temperature"])
      b.bias_temp_sigma = vector3(s["bias_temperature"], w + ".sigma.bias_temperature", source);
    if (s["g_sensitivity"])
      b.g_sensitivity_sigma = matrix3(s["g_sensitivity"], w + ".sigma.g_sensitivity", source);
    models::GyroModel::Params p;
    p.head<3>() = vector3(need(s, "bias", w + ".sigma", source), w + ".sigma.bias", source);
    const Eigen::Matrix3d m =
        matrix3(need(s, "matrix", w + ".sigma", source), w + ".sigma.matrix", source);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) p[3 + 3 * r + c] = m(r, c);
    b.sigma = p;
  }
  if (n["fit"]) {
    const auto& f = n["fit"];
    const std::string fw = w + ".fit";
    check_keys(f, fw, {"motions", "residual_before_deg", "residual_after_deg"}, source);
    models::GyroFitInfo fi;
    fi.motions = count(need(f, "motions", fw, source), fw + ".motions", source);
    fi.residual_before_deg =
        number(need(f, "residual_before_deg", fw, source), fw + ".residual_before_deg", source);
    fi.residual_after_deg =
        number(need(f, "residual_after_deg", fw, source), fw + ".residual_after_deg", source);
    b.fit = fi;
  }
  return b;
}

models::MagBlock parse_mag(const YAML::Node& n, const std::string& source) {
  const std::string w = "magnetometer";
  check_keys(n, w,
             {"input_units", "offset", "matrix", "field_norm", "aligned_to_accelerometer",
              "dip_deg", "sigma", "fit"},
             source);
  models::MagBlock b;
  b.model.input_units = units<MagUnits>(n, "input_units", w, source, parse_mag_units);
  b.model.offset = vector3(need(n, "offset", w, source), w + ".offset", source);
  b.model.matrix = matrix3(need(n, "matrix", w, source), w + ".matrix", source);
  b.model.field_norm = number(need(n, "field_norm", w, source), w + ".field_norm", source);
  if (!(b.model.field_norm > 0)) bad(source, fmt::format("{}.field_norm: must be positive", w));
  const YAML::Node al = need(n, "aligned_to_accelerometer", w, source);
  try {
    b.model.aligned_to_accelerometer = al.as<bool>();
  } catch (const YAML::Exception&) {
    bad(source, fmt::format("{}.aligned_to_accelerometer: expected true or false (line {})", w,
                            al.Mark().line + 1));
  }
  if (std::abs(b.model.matrix.determinant()) < 1e-300)
    bad(source, fmt::format("{}.matrix: singular", w));
  const Eigen::Matrix3d& m = b.model.matrix;
  if (!b.model.aligned_to_accelerometer && (m - m.transpose()).norm() > 1e-6 * m.norm())
    bad(source,
        fmt::format("{}.matrix: must be symmetric when aligned_to_accelerometer is false", w));
  if (n["dip_deg"]) b.dip_deg = number(n["dip_deg"], w + ".dip_deg", source);
  if (n["sigma"]) {
    const auto& s = n["sigma"];
    const std::string sw = w + ".sigma";
    check_keys(s, sw, {"offset", "matrix", "rotation_deg", "dip_deg"}, source);
    models::MagSigma sg;
    sg.offset = vector3(need(s, "offset", sw, source), sw + ".offset", source);
    sg.matrix = matrix3(need(s, "matrix", sw, source), sw + ".matrix", source);
    if (s["rotation_deg"] || s["dip_deg"]) {
      if (!b.model.aligned_to_accelerometer)
        bad(source, fmt::format("{}: '{}' belongs to an aligned magnetometer only", sw,
                                s["rotation_deg"] ? "rotation_deg" : "dip_deg"));
    }
    if (s["rotation_deg"])
      sg.rotation_deg = vector3(s["rotation_deg"], sw + ".rotation_deg", source);
    if (s["dip_deg"]) sg.dip_deg = number(s["dip_deg"], sw + ".dip_deg", source);
    const bool negative = sg.offset.minCoeff() < 0 || sg.matrix.minCoeff() < 0 ||
                          (sg.rotation_deg && sg.rotation_deg->minCoeff() < 0) ||
                          (sg.dip_deg && *sg.dip_deg < 0);
    if (negative) bad(source, fmt::format("{}: a 1-sigma must not be negative", sw));
    b.sigma = sg;
  }
  if (n["fit"]) {
    const auto& f = n["fit"];
    const std::string fw = w + ".fit";
    check_keys(f, fw, {"samples", "rejected", "rmse_before", "rmse_after", "coverage"}, source);
    models::MagFitInfo fi;
    fi.samples = count(need(f, "samples", fw, source), fw + ".samples", source);
    fi.rejected = count(need(f, "rejected", fw, source), fw + ".rejected", source);
    fi.rmse_before = number(need(f, "rmse_before", fw, source), fw + ".rmse_before", source);
    fi.rmse_after = number(need(f, "rmse_after", fw, source), fw + ".rmse_after", source);
    fi.coverage = number(need(f, "coverage", fw, source), fw + ".coverage", source);
    b.fit = fi;
  }
  return b;
}

// The lines of the accelerometer's extended model beyond T, S and the bias.
std::string accel_model_terms_yaml(const models::AccelModel& m) {
  std::string out;
  switch (m.kind) {
    case models::AccelModelKind::kQuadratic:
      out += fmt::format("  quadratic: {}    # q, 1/output unit: y + q*y^2, y = S*(raw - bias)\n",
                         vec(m.quadratic));
      break;
    case models::AccelModelKind::kAsymmetric:
      out += fmt::format(
          "  asymmetry: {}    # alpha: scale S*(1+alpha) above zero, S*(1-alpha) below\n",
          vec(m.asymmetry));
      out += fmt::format("  asymmetry_width: {}    # output units: y*(1 + alpha*tanh(y/width))\n",
                         m.asymmetry_width());
      break;
    case models::AccelModelKind::kTemperature:
      out += fmt::format("  reference_temperature: {}    # degC\n", m.reference_temp_c);
      out +=
          fmt::format("  bias_temperature: {}    # input units per K: bias + this*(temp - ref)\n",
                      vec(m.bias_temp));
      out += fmt::format("  scale_temperature: {}    # 1/K: S*(1 + this*(temp - ref))\n",
                         vec(m.scale_temp));
      break;
    case models::AccelModelKind::kLinear:
      break;
  }
  return out;
}

std::string accel_yaml(const models::AccelBlock& a) {
  const auto& m = a.model;
  std::string out;
  out += "accelerometer:\n";
  out +=
      fmt::format("  model: {}    # {}\n", models::to_string(m.kind), accel_model_comment(m.kind));
  out += fmt::format(
      "  input_units: {}           # units of the raw readings the parameters apply to\n",
      to_string(m.input_units));
  out += fmt::format("  output_units: {}\n", to_string(m.output_units));
  out += fmt::format("  bias: {}    # input units\n", vec(m.bias));
  out += fmt::format("  scale: {}    # S, output units per input unit\n", vec(m.scale));
  out += fmt::format("  nonorthogonality: {}    # t_yx, t_zx, t_zy: T below the diagonal\n",
                     vec(m.nonorthogonality));
  out += fmt::format("  matrix: {}    # T*S: calibrated = matrix (raw - bias)\n", mat(m.matrix()));
  out += accel_model_terms_yaml(m);
  if (a.sigma) {
    const auto& s = *a.sigma;
    std::string extra;
    if (a.extra_sigma && !m.linear()) {
      const auto keys = extra_vector_keys(m.kind);
      for (std::size_t i = 0;
           i < keys.size() && a.extra_sigma->size() >= 3 * static_cast<Eigen::Index>(i + 1); ++i)
        extra += fmt::format(", {}: {}", keys[i],
                             vec(a.extra_sigma->segment<3>(3 * static_cast<Eigen::Index>(i))));
    }
    out += fmt::format(
        "  sigma: {{bias: {}, scale: {}, nonorthogonality: {}{}}}    # 1-sigma, same order and "
        "units\n",
        vec(s.segment<3>(0)), vec(s.segment<3>(3)), vec(s.segment<3>(6)), extra);
  }
  if (a.fit) {
    const auto& f = *a.fit;
    out += fmt::format(
        "  fit: {{poses: {}, rmse_before: {}, rmse_after: {}, units: {}, before_model: "
        "{}, gravity: {}, threshold_factor: {}{}{}}}\n",
        f.poses, f.rmse_before, f.rmse_after, to_string(f.units),
        f.before_model.empty() ? "identity" : f.before_model, f.gravity, f.threshold_factor,
        f.rmse_held_out ? fmt::format(", rmse_held_out: {}", *f.rmse_held_out) : "",
        f.data.empty() ? std::string()
        : f.quasi_static > 0
            ? fmt::format(", data: {}, quasi_static_windows: {}", f.data, f.quasi_static)
            : fmt::format(", data: {}", f.data));
  }
  return out;
}

std::string gyro_yaml(const models::GyroBlock& g) {
  const auto& m = g.model;
  std::string out;
  out += "gyroscope:\n";
  if (m.g_sensitive())
    out +=
        "  model: g-sensitive          # calibrated = matrix*(raw - bias) - g_sensitivity*a, "
        "a the calibrated\n"
        "                              # acceleration in m/s^2; in the accelerometer frame\n";
  else
    out +=
        "  model: matrix               # calibrated = matrix*(raw - bias), in the accelerometer "
        "frame\n";
  out += fmt::format("  input_units: {}\n", to_string(m.input_units));
  out += fmt::format("  output_units: {}\n", to_string(m.output_units));
  out += fmt::format("  bias: {}    # input units\n", vec(m.bias));
  out += fmt::format("  matrix: {}    # output units per input unit\n", mat(m.matrix));
  if (m.g_sensitive())
    out += fmt::format("  g_sensitivity: {}    # output units per m/s^2\n", mat(m.g_sensitivity));
  if (m.temperature_compensated()) {
    out += fmt::format("  reference_temperature: {}    # degC\n", m.reference_temp_c);
    out += fmt::format(
        "  bias_temperature: {}    # input units per K: the bias at T is bias + this*(T - ref)\n",
        vec(m.bias_temp));
  }
  const auto d = m.decompose();
  out += fmt::format(
      "  decomposition: {{misalignment_euler_zyx_deg: {}, nonorthogonality: {}, scale: {}}}    "
      "# matrix = R(euler)*T*S\n",
      vec(d.euler_zyx_rad * kDegPerRad), vec(d.nonorthogonality), vec(d.scale));
  if (g.sigma) {
    const auto& s = *g.sigma;
    Eigen::Matrix3d sm;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) sm(r, c) = s[3 + 3 * r + c];
    out +=
        fmt::format("  sigma: {{bias: {}, matrix: {}{}}}    # 1-sigma\n", vec(s.head<3>()), mat(sm),
                    (g.g_sensitivity_sigma && m.g_sensitive()
                         ? ", g_sensitivity: " + mat(*g.g_sensitivity_sigma)
                         : std::string()) +
                        (g.bias_temp_sigma && m.temperature_compensated()
                             ? ", bias_temperature: " + vec(*g.bias_temp_sigma)
                             : std::string()));
  }
  if (g.fit)
    out += fmt::format("  fit: {{motions: {}, residual_before_deg: {}, residual_after_deg: {}}}\n",
                       g.fit->motions, g.fit->residual_before_deg, g.fit->residual_after_deg);
  return out;
}

std::string mag_yaml(const models::MagBlock& g) {
  const auto& m = g.model;
  std::string out;
  out += "magnetometer:                  # calibrated = matrix*(raw - offset)\n";
  out += fmt::format(
      "  input_units: {}           # units of the raw readings the parameters apply to\n",
      to_string(m.input_units));
  out += fmt::format("  offset: {}    # h (hard iron), input units\n", vec(m.offset));
  out += fmt::format("  matrix: {}    # {}\n", mat(m.matrix),
                     m.aligned_to_accelerometer
                         ? "R_a_m*A: soft iron, then into the accelerometer frame"
                         : "A (soft iron), symmetric");
  out += fmt::format("  field_norm: {}    # |calibrated field|\n", m.field_norm);
  out += fmt::format("  aligned_to_accelerometer: {}\n",
                     m.aligned_to_accelerometer ? "true" : "false");
  if (g.dip_deg)
    out += fmt::format("  dip_deg: {}    # inclination below the horizon\n", *g.dip_deg);
  if (g.sigma) {
    const auto& s = *g.sigma;
    std::string extra;
    if (s.rotation_deg) extra += ", rotation_deg: " + vec(*s.rotation_deg);
    if (s.dip_deg) extra += fmt::format(", dip_deg: {}", *s.dip_deg);
    out +=
        fmt::format("  sigma: {{offset: {}, matrix: {}{}}}    # 1-sigma, same order and units{}\n",
                    vec(s.offset), mat(s.matrix), extra,
                    s.rotation_deg ? "; rotation about the accelerometer's x, y, z" : "");
  }
  if (g.fit)
    out += fmt::format(
        "  fit: {{samples: {}, rejected: {}, rmse_before: {}, rmse_after: {}, coverage: "
        "{}}}    # rmse in percent of the field\n",
        g.fit->samples, g.fit->rejected, g.fit->rmse_before, g.fit->rmse_after, g.fit->coverage);
  return out;
}

models::LogSource parse_log_source(const YAML::Node& n, const std::string& where,
                                   const std::string& source) {
  check_keys(n, where, {"message", "stage", "device_id"}, source);
  models::LogSource s;
  s.message = text_of(need(n, "message", where, source), where + ".message", source);
  const auto stage = text_of(need(n, "stage", where, source), where + ".stage", source);
  if (stage != "raw" && stage != "corrected")
    bad(source, fmt::format("{}.stage: expected raw or corrected, not '{}'", where, stage));
  s.corrected = stage == "corrected";
  const std::size_t id = count(need(n, "device_id", where, source), where + ".device_id", source);
  if (id > 0xffffffffu)
    bad(source, fmt::format("{}.device_id: {} does not fit 32 bits", where, id));
  s.device_id = static_cast<std::uint32_t>(id);
  return s;
}

}  // namespace

std::string to_yaml(const models::ImuCalibration& file) {
  std::string out;
  out += fmt::format("format: {}\n", kCalibrationFormat);
  if (!file.generator.empty()) out += fmt::format("generator: {}\n", file.generator);
  if (file.accelerometer) out += accel_yaml(*file.accelerometer);
  if (file.gyroscope) out += gyro_yaml(*file.gyroscope);
  if (file.magnetometer) out += mag_yaml(*file.magnetometer);
  if (file.imu_source || file.mag_source) {
    out +=
        "log:    # the autopilot log's messages read; corrected: after the autopilot's own "
        "calibration\n";
    for (const auto& [key, src] :
         {std::pair{"imu", &file.imu_source}, std::pair{"mag", &file.mag_source}})
      if (*src)
        out += fmt::format("  {}: {{message: \"{}\", stage: {}, device_id: {}}}\n", key,
                           (*src)->message, (*src)->corrected ? "corrected" : "raw",
                           (*src)->device_id);
  }
  return out;
}

models::ImuCalibration parse_calibration(const std::string& text, const std::string& source) {
  check_shape(text, source);
  detail::refuse_aliases(text, source);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    bad(source, fmt::format("line {}: not valid YAML: {}", e.mark.line + 1, e.msg));
  }
  if (!root.IsMap()) bad(source, "not a plumb calibration file (expected a YAML mapping)");
  detail::refuse_duplicate_keys(root, source);
  models::ImuCalibration f;
  // Every value is checked for its kind before it is converted; the catch is the last guard,
  // so no YAML exception ever leaves the reader as anything but a one-line InputError.
  try {
    const YAML::Node fmtn = root["format"];
    if (!fmtn) bad(source, fmt::format("missing key 'format' (expected '{}')", kCalibrationFormat));
    const auto version = text_of(fmtn, "format", source);
    if (version != kCalibrationFormat)
      bad(source,
          fmt::format("format '{}' is not supported (expected '{}')", version, kCalibrationFormat));
    check_keys(
        root, "top level",
        {"format", "generator", "accelerometer", "gyroscope", "magnetometer", "noise", "log"},
        source);
    if (root["log"]) {
      check_keys(root["log"], "log", {"imu", "mag"}, source);
      if (root["log"]["imu"])
        f.imu_source = parse_log_source(root["log"]["imu"], "log.imu", source);
      if (root["log"]["mag"])
        f.mag_source = parse_log_source(root["log"]["mag"], "log.mag", source);
    }
    if (root["generator"]) f.generator = text_of(root["generator"], "generator", source);
    if (root["accelerometer"]) f.accelerometer = parse_accel(root["accelerometer"], source);
    if (root["gyroscope"]) f.gyroscope = parse_gyro(root["gyroscope"], source);
    if (root["magnetometer"]) f.magnetometer = parse_mag(root["magnetometer"], source);
  } catch (const YAML::Exception& e) {
    bad(source, fmt::format("line {}: {}", e.mark.line + 1, e.msg));
  }
  if (!f.accelerometer && !f.gyroscope && !f.magnetometer)
    bad(source, "no sensor block (accelerometer, gyroscope, magnetometer)");
  return f;
}

models::ImuCalibration read_calibration(const std::string& path) {
  return parse_calibration(read_text_file(path, kMaxBytes, "a plumb calibration file"), path);
}

void write_calibration(const models::ImuCalibration& calibration, const std::string& path,
                       const std::vector<std::string>& inputs) {
  write_file_atomic(path, to_yaml(calibration), inputs);
}

}  // namespace plumb::io
