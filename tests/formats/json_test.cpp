// JSON export: the calibration file's keys and structure, every number at full precision,
// checked by parsing the text back with a small JSON reader.

#include "plumb/formats/json.hpp"

#include <gtest/gtest.h>

#include <cctype>
#include <cstdlib>
#include <limits>
#include <map>
#include <sstream>

#include "support/test_support.hpp"

namespace plumb {
namespace {

/// A minimal JSON reader: flattens a document into "path" -> scalar text, e.g.
/// "accelerometer.bias[1]" -> "-0.0052", strings unquoted. Fails the test on bad syntax.
class Flattener {
 public:
  explicit Flattener(const std::string& text) : s_(text) {}
  std::map<std::string, std::string> run() {
    value("");
    ws();
    EXPECT_EQ(i_, s_.size()) << "trailing text at " << i_;
    return out_;
  }

 private:
  void ws() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool eat(char c) {
    ws();
    if (i_ < s_.size() && s_[i_] == c) return ++i_, true;
    return false;
  }
  std::string string() {
    EXPECT_TRUE(eat('"')) << "expected a string at " << i_;
    std::string v;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\\') ++i_;
      v += s_[i_++];
    }
    ++i_;
    return v;
  }
  void value(const std::string& path) {
    ws();
    if (eat('{')) {
      if (eat('}')) return;
      do {
        const std::string key = string();
        EXPECT_TRUE(eat(':')) << "expected ':' at " << i_;
        value(path.empty() ? key : path + "." + key);
      } while (eat(','));
      EXPECT_TRUE(eat('}')) << "expected '}' at " << i_;
    } else if (eat('[')) {
      int n = 0;
      if (eat(']')) return;
      do value(path + "[" + std::to_string(n++) + "]");
      while (eat(','));
      EXPECT_TRUE(eat(']')) << "expected ']' at " << i_;
    } else if (i_ < s_.size() && s_[i_] == '"') {
      out_[path] = string();
    } else {
      const std::size_t b = i_;
      while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '-' ||
                                s_[i_] == '+' || s_[i_] == '.'))
        ++i_;
      EXPECT_GT(i_, b) << "expected a value at " << i_;
      out_[path] = s_.substr(b, i_ - b);
    }
  }
  const std::string& s_;
  std::size_t i_ = 0;
  std::map<std::string, std::string> out_;
};

double num(const std::map<std::string, std::string>& j, const std::string& key) {
  const auto it = j.find(key);
  if (it == j.end()) {
    ADD_FAILURE() << "no key " << key;
    return 0;
  }
  return std::strtod(it->second.c_str(), nullptr);
}

models::ImuCalibration example() {
  models::ImuCalibration f;
  f.generator = "plumb 0.1.0 \"test\"";
  models::AccelModel a;
  a.input_units = AccelUnits::kCounts;
  a.output_units = AccelUnits::kMetersPerSecond2;
  a.bias << 15.123456789012345, -85.5, 223.0 / 3.0;
  a.scale << 1.0064 / 16384, 0.9969 / 16384, 0.9937 / 16384;
  a.nonorthogonality << -0.0156, 0.0531, 1.0 / 3.0 * 0.01;
  models::AccelBlock ab{a, std::nullopt, std::nullopt};
  models::AccelModel::Params sig;
  sig << 1, 2, 3, 1e-7, 2e-7, 3e-7, 1e-4, 2e-4, 3e-4;
  ab.sigma = sig;
  ab.fit = models::AccelFitInfo{
      38, 0.037249, 0.001006, "sphere fit", 9.81744, 10, AccelUnits::kMetersPerSecond2};
  f.accelerometer = ab;
  models::GyroModel g;
  g.input_units = GyroUnits::kCounts;
  g.output_units = GyroUnits::kRadPerSecond;
  g.bias << 32777.2134, 32459.8745, 32511.8397;
  g.matrix << 0.0002094, 0.0000019, 0.0000021, 0.0000011, 0.0002098, -0.0000067, 0.0000033,
      -0.0000050, 0.0002097;
  f.gyroscope = models::GyroBlock{g, std::nullopt, models::GyroFitInfo{37, 3.3096, 0.53}};
  models::MagModel m;
  m.offset << 1, 2, 3;
  m.field_norm = 48.2;
  m.input_units = MagUnits::kMicroTesla;
  models::MagSigma ms;
  ms.offset << 0.25, 0.5, 0.125;
  ms.matrix << 1e-3, 2e-4, 3e-4, 2e-4, 1.5e-3, 1e-4, 3e-4, 1e-4, 2e-3;
  f.magnetometer = models::MagBlock{m, 64.1, std::nullopt, ms};
  return f;
}

TEST(JsonExport, SameKeysAsTheYamlAtFullPrecision) {
  const auto f = example();
  const std::string text = formats::to_json(f);
  const auto j = Flattener(text).run();
  EXPECT_EQ(j.at("format"), "plumb-calibration/1");
  EXPECT_EQ(j.at("generator"), "plumb 0.1.0 \"test\"");
  const auto& a = f.accelerometer->model;
  EXPECT_EQ(j.at("accelerometer.model"), "linear");
  EXPECT_EQ(j.at("accelerometer.input_units"), "counts");
  EXPECT_EQ(j.at("accelerometer.output_units"), "m/s^2");
  for (int i = 0; i < 3; ++i) {
    const std::string k = "[" + std::to_string(i) + "]";
    // Exact: the text reads back bit for bit.
    EXPECT_EQ(num(j, "accelerometer.bias" + k), a.bias[i]);
    EXPECT_EQ(num(j, "accelerometer.scale" + k), a.scale[i]);
    EXPECT_EQ(num(j, "accelerometer.nonorthogonality" + k), a.nonorthogonality[i]);
    EXPECT_EQ(num(j, "accelerometer.sigma.scale" + k), (*f.accelerometer->sigma)[3 + i]);
    EXPECT_EQ(num(j, "gyroscope.bias" + k), f.gyroscope->model.bias[i]);
    EXPECT_EQ(num(j, "magnetometer.offset" + k), f.magnetometer->model.offset[i]);
    EXPECT_EQ(num(j, "magnetometer.sigma.offset" + k), f.magnetometer->sigma->offset[i]);
    for (int c = 0; c < 3; ++c) {
      const std::string kc = k + "[" + std::to_string(c) + "]";
      EXPECT_EQ(num(j, "accelerometer.matrix" + kc), a.matrix()(i, c));
      EXPECT_EQ(num(j, "gyroscope.matrix" + kc), f.gyroscope->model.matrix(i, c));
      EXPECT_EQ(num(j, "magnetometer.matrix" + kc), f.magnetometer->model.matrix(i, c));
      EXPECT_EQ(num(j, "magnetometer.sigma.matrix" + kc), f.magnetometer->sigma->matrix(i, c));
    }
  }
  EXPECT_EQ(num(j, "accelerometer.fit.poses"), 38);
  EXPECT_EQ(num(j, "accelerometer.fit.gravity"), 9.81744);
  EXPECT_EQ(j.at("accelerometer.fit.before_model"), "sphere fit");
  EXPECT_EQ(num(j, "gyroscope.fit.residual_after_deg"), 0.53);
  EXPECT_TRUE(j.count("gyroscope.decomposition.misalignment_euler_zyx_deg[2]"));
  EXPECT_EQ(j.at("gyroscope.model"), "matrix");
  EXPECT_EQ(j.at("magnetometer.aligned_to_accelerometer"), "false");
  EXPECT_EQ(num(j, "magnetometer.field_norm"), 48.2);
  EXPECT_EQ(num(j, "magnetometer.dip_deg"), 64.1);
  EXPECT_EQ(j.at("magnetometer.input_units"), "uT");
  EXPECT_FALSE(j.count("gyroscope.sigma.bias[0]"));
  EXPECT_FALSE(j.count("magnetometer.sigma.rotation_deg[0]"));  // not aligned
  // Every key of the YAML file, at the same place in the structure.
  std::istringstream yaml(io::to_yaml(f));
  std::string line, section;
  int keys = 0;
  while (std::getline(yaml, line)) {
    const bool nested = line.rfind("  ", 0) == 0;
    const std::string key = line.substr(nested ? 2 : 0, line.find(':') - (nested ? 2 : 0));
    const std::string path = nested ? section + "." + key : key;
    if (!nested) section = key;
    const auto it = j.lower_bound(path);
    EXPECT_TRUE(it != j.end() && it->first.rfind(path, 0) == 0) << "JSON lacks " << path;
    ++keys;
  }
  EXPECT_GT(keys, 20);
  EXPECT_EQ(text.back(), '\n');
}

TEST(JsonExport, SensorsAbsentAreLeftOutAndNonFiniteIsNull) {
  models::ImuCalibration f;
  models::AccelModel a;
  a.bias[1] = std::numeric_limits<double>::quiet_NaN();
  f.accelerometer = models::AccelBlock{a, std::nullopt, std::nullopt};
  const auto j = Flattener(formats::to_json(f)).run();
  EXPECT_FALSE(j.count("gyroscope.model"));
  EXPECT_FALSE(j.count("magnetometer.input_units"));
  EXPECT_FALSE(j.count("generator"));
  EXPECT_EQ(j.at("accelerometer.bias[1]"), "null");
  EXPECT_EQ(j.at("accelerometer.input_units"), "g");
}

}  // namespace
}  // namespace plumb
