// The option registry (plumb/options/option_registry.hpp): one declaration per name, defaults
// read from the settings structs, setters that reach their fields, aliases that resolve.
// Its agreement with the CLI's flags, Python's keywords, the stubs and the README is
// python/tests/test_registry.py's.

#include "plumb/options/option_registry.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "plumb/core/error.hpp"

namespace plumb::options {
namespace {

template <typename S>
std::set<std::string> names_of(const Registry<S>& r, std::set<std::string> seen = {}) {
  for (const auto& o : r.options) {
    EXPECT_TRUE(seen.insert(python_name(o.name)).second) << o.name << " declared twice";
    for (const auto& n : o.other_names)
      EXPECT_TRUE(seen.insert(python_name(n)).second) << n << " declared twice";
  }
  return seen;
}

TEST(OptionRegistry, NoNameDeclaredTwice) {
  // calibrate and noise each take the reading and per-sensor file options beside their own.
  const auto reading = names_of(split_registry(), names_of(read_registry()));
  names_of(calibrate_registry(), reading);
  names_of(noise_registry(), reading);
  names_of(thermal_registry(), reading);
}

// Every option: its default read back, set to it and read again, leaves it as it was; an
// option's help gives its unit in brackets; a choice's default is one of its choices.
template <typename S>
void check_options(const Registry<S>& r) {
  const S defaults{};
  for (const auto& o : r.options) {
    S s;
    o.set(s, o.get(defaults));
    EXPECT_EQ(o.get(s), o.get(defaults)) << o.name;
    if (!o.unit.empty()) EXPECT_NE(o.help.find("[" + o.unit + "]"), std::string::npos) << o.name;
    if (o.kind == Kind::kChoice) {
      const auto d = o.get(defaults);
      if (const auto* c = std::get_if<std::string>(&d))
        EXPECT_FALSE(resolve_choice(o, *c).empty()) << o.name;
      for (const auto& [alias, choice] : o.aliases)
        EXPECT_EQ(resolve_choice(o, choice), choice) << o.name << ": " << alias;
    }
    EXPECT_FALSE(o.help.empty()) << o.name;
  }
}

TEST(OptionRegistry, DefaultsRoundTrip) {
  check_options(calibrate_registry());
  check_options(read_registry());
  check_options(split_registry());
  check_options(noise_registry());
  check_options(thermal_registry());
}

TEST(OptionRegistry, DefaultsAreTheStructs) {
  const auto& c = calibrate_registry();
  const calib::CalibrationOptions o;
  EXPECT_EQ(c.find("window")->get({}), Value{o.accel.detector.window_s});
  EXPECT_EQ(c.find("min-pose")->get({}), Value{o.accel.detector.min_pose_s});
  EXPECT_EQ(c.find("field-norm")->get({}), Value{o.mag.field_norm});
  EXPECT_EQ(c.find("acc-model")->get({}), Value{std::string(models::to_string(o.accel.fit.model))});
  EXPECT_EQ(c.find("acc-data")->get({}), Value{std::string(calib::to_string(o.accel.data))});
  EXPECT_EQ(c.find("gyro-model")->get({}), Value{std::string("auto")});
  EXPECT_EQ(c.find("threshold")->get({}), Value{});  // unset: chosen by the sweep
  EXPECT_EQ(c.find("gravity")->get({}), Value{});    // 0: 1 g or 9.80665 m/s^2
  const auto& n = noise_registry();
  EXPECT_EQ(n.find("per-decade")->get({}),
            Value{static_cast<double>(noise::NoiseAnalysisOptions{}.allan.points_per_decade)});
  EXPECT_EQ(n.find("rostopic")->get({}), Value{formats::KalibrImuNoise{}.rostopic});
  EXPECT_EQ(read_registry().find("time")->get({}), Value{std::string("header")});
  const auto& t = thermal_registry();
  EXPECT_EQ(t.find("order")->get({}), Value{static_cast<double>(calib::ThermalFitOptions{}.order)});
  EXPECT_EQ(t.find("window")->get({}), Value{calib::ThermalFitOptions{}.window_s});
  ThermalSettings ts;
  set_text(ts, *t.find("gyro-id"), "2359308");
  EXPECT_EQ(ts.ids.gyro_device_id, 2359308u);
  EXPECT_THROW(set_text(ts, *t.find("order"), "4"), InputError);
}

TEST(OptionRegistry, SettersReachTheirFields) {
  CalibrateSettings s;
  const auto& c = calibrate_registry();
  set_text(s, *c.find("acc-model"), "seed9");  // the alias
  EXPECT_FALSE(s.calib.accel.choose_model);
  EXPECT_EQ(s.calib.accel.fit.model, models::AccelModelKind::kLinear);
  set_text(s, *c.find("acc_model"), "auto");  // Python's spelling finds the same option
  EXPECT_TRUE(s.calib.accel.choose_model);
  EXPECT_EQ(c.find("accel-model"), c.find("acc-model"));
  set_text(s, *c.find("window"), "2.5");
  EXPECT_EQ(s.calib.accel.detector.window_s, 2.5);
  c.find("no-gyro")->set(s, true);
  EXPECT_FALSE(s.calib.calibrate_gyro);
  EXPECT_THROW(set_text(s, *c.find("window"), "-1"), InputError);
  EXPECT_THROW(set_text(s, *c.find("acc-model"), "cubic"), InputError);
  EXPECT_THROW(set_text(s, *c.find("output-units"), "counts"), InputError);

  io::ReadOptions r;
  set_text(r, *read_registry().find("acc-units"), "m/s2");  // units are read leniently
  EXPECT_EQ(r.accel_units, AccelUnits::kMetersPerSecond2);
  set_text(r, *read_registry().find("columns"), "t,ax,ay,az");
  EXPECT_EQ(read_registry().find("columns")->get(r), Value{std::string("t,ax,ay,az")});
  read_registry().find("columns")->set(r, Value{});  // unset: the default again
  EXPECT_TRUE(r.columns.empty());
}

TEST(OptionRegistry, AnExplicitGyroModelKeepsTheStillBias) {
  CalibrateSettings s;
  const auto& c = calibrate_registry();
  set_text(s, *c.find("gyro-model"), "seed");  // matrix
  EXPECT_FALSE(resolved(s).gyro.choice.vary_bias);
  set_text(s, *c.find("gyro-bias"), "auto");
  EXPECT_TRUE(resolved(s).gyro.choice.vary_bias);
}

}  // namespace
}  // namespace plumb::options
