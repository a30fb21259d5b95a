#pragma once
/// @file
/// The options of `plumb calibrate`, of reading a log and of `plumb noise`, each declared
/// once: its name, the field it sets, its kind, unit, choices and help. The front ends are
/// generated from these tables: the CLI's flags (apps/plumb, CLI11) and Python's keyword
/// arguments and docstrings (python/src), so a name, a default or a choice cannot differ
/// between them. Defaults are read from a default-constructed settings struct, never written
/// here.
///
///     options::CalibrateSettings s;
///     const auto& reg = options::calibrate_registry();
///     options::set_text(s, *reg.find("acc-model"), "seed9");   // an alias: linear
///     calib::CalibrationOptions o = options::resolved(s);

#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "plumb/calib/pipeline.hpp"
#include "plumb/calib/thermal_fit.hpp"
#include "plumb/formats/kalibr.hpp"
#include "plumb/formats/thermal_params.hpp"
#include "plumb/history/repeatability.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/io/log_reader.hpp"
#include "plumb/noise/noise_analysis.hpp"
#include "plumb/report/calibration_summary.hpp"

namespace plumb::options {

/// What an option takes.
enum class Kind {
  kFlag,     ///< present or not (Python: a bool)
  kNumber,   ///< a real number
  kInteger,  ///< a whole number
  kText,     ///< free text
  kPath,     ///< a file name
  kChoice,   ///< one of `choices` (or an alias of one), exactly
  kUnits,    ///< a unit, read leniently (`m/s2`, `mps2`, `m/s^2`); `choices` lists the usual
};

/// "flag", "number", "integer", "text", "path", "choice", "units".
std::string_view to_string(Kind k);

/// A value as a front end passes it: unset (the field's "none"/"auto"/empty), a flag, a
/// number (integers too) or text (choices, units, paths).
using Value = std::variant<std::monostate, bool, double, std::string>;

/// A check on a number before it is set (the CLI's validators; Python raises InputError).
enum class Check {
  kNone,
  kPositive,     ///< > 0
  kNonNegative,  ///< >= 0
  kRange,        ///< lo <= x <= hi
};

/// One option, bound to a field of `Settings`.
template <typename Settings>
struct Option {
  std::string name;   ///< the CLI flag without "--" (Python: with '_' for '-'), e.g. "acc-model"
  char short_name{};  ///< the CLI's one-letter flag ('q' for -q), 0 for none
  std::string group;  ///< where the front ends place it, e.g. "accel", "layout"
  Kind kind = Kind::kText;
  std::string unit;  ///< of a number, as the help writes it in brackets, e.g. "s"; else empty
  std::string help;  ///< one line, as the CLI prints it
  std::vector<std::string> choices;  ///< kChoice: the accepted values; kUnits: the usual ones
  /// kChoice: other spellings accepted for a choice (alias, choice), e.g. {"seed9", "linear"};
  /// not listed as choices.
  std::vector<std::pair<std::string, std::string>> aliases;
  /// Other names of the option a front end accepts besides `name` (Python keywords such as
  /// accel_model for acc_model); the CLI does not show them.
  std::vector<std::string> other_names;
  /// kUnits and kText parsed by `set`: what a bad value should have been ("g or m/s^2").
  std::string expected;
  Check check = Check::kNone;
  double lo = 0, hi = 0;  ///< kRange bounds
  /// The field's value, unset (std::monostate) when it means "none", "auto" or "detect".
  std::function<Value(const Settings&)> get;
  /// Sets the field from a value of the option's kind (kChoice: a choice, never an alias);
  /// unset restores the default. Throws InputError saying what was expected.
  std::function<void(Settings&, const Value&)> set;
};

/// The options of one front-end function, in the order the front ends show them.
template <typename Settings>
struct Registry {
  std::vector<Option<Settings>> options;

  /// The option called `name` (its CLI spelling, its Python spelling or another name);
  /// nullptr if none.
  [[nodiscard]] const Option<Settings>* find(std::string_view name) const {
    for (const auto& o : options) {
      if (same_name(o.name, name)) return &o;
      for (const auto& n : o.other_names)
        if (same_name(n, name)) return &o;
    }
    return nullptr;
  }
  /// The options of `group`, in order.
  [[nodiscard]] std::vector<const Option<Settings>*> group(std::string_view g) const {
    std::vector<const Option<Settings>*> out;
    for (const auto& o : options)
      if (o.group == g) out.push_back(&o);
    return out;
  }

 private:
  // '-' and '_' are one character: the CLI's spelling and Python's name one option.
  static bool same_name(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const char x = a[i] == '_' ? '-' : a[i], y = b[i] == '_' ? '-' : b[i];
      if (x != y) return false;
    }
    return true;
  }
};

/// The name as a Python keyword: "acc-model" -> "acc_model".
std::string python_name(std::string_view name);

/// kChoice: the choice `text` names (itself or through an alias), empty if none.
template <typename Settings>
std::string resolve_choice(const Option<Settings>& o, std::string_view text) {
  for (const auto& c : o.choices)
    if (c == text) return c;
  for (const auto& [alias, c] : o.aliases)
    if (alias == text) return c;
  return {};
}

/// Why `v` fails `o`'s check, empty when it passes ("must be positive, not 0").
std::string check_message(Check check, double lo, double hi, double v);

/// Sets `o` from command-line text: a number parsed, a choice resolved through its aliases,
/// "true"/"false" for a flag. Throws InputError with what was expected (without the name;
/// the front end adds its own).
template <typename Settings>
void set_text(Settings& s, const Option<Settings>& o, const std::string& text);

/// The default of `o` as text ("1", "linear", "/imu0"), empty when unset: a
/// default-constructed Settings' value.
template <typename Settings>
std::string default_text(const Option<Settings>& o);

/// A value as text ("1", "0.25", "linear"), empty when unset; numbers as iostream's default
/// (six significant digits, so "1", "0.1", "1e-06").
std::string value_text(const Value& v);

// ---- plumb calibrate ----

/// What `plumb calibrate` and plumb.calibrate take besides the log.
struct CalibrateSettings {
  calib::CalibrationOptions calib;
  report::SummaryOptions summary;
  /// --accel-from: a calibration file whose accelerometer model is used instead of a fit
  /// (each front end reads it; Python also takes a Calibration object).
  std::string accel_from;
  bool gyro_bias_given = false;  ///< --gyro-bias was given (see resolved())
};

/// The pipeline's options from `s`: an explicit --gyro-model other than auto without
/// --gyro-bias keeps the still start's bias (the model as before the choice existed).
calib::CalibrationOptions resolved(const CalibrateSettings& s);

/// Groups: "accel", "summary", "gyro", "mag" (the CLI puts its own flags between them).
const Registry<CalibrateSettings>& calibrate_registry();

// ---- the live view ----
/// What `plumb record --view` and `plumb view` take for the page's server.
struct ViewSettings {
  bool enabled = false;  ///< --view was given
  std::string address;   ///< its ADDR:PORT; empty: 127.0.0.1 and a free port
  bool any = false;      ///< --view-any: an address other machines reach is allowed
};
/// Group "view": view (ADDR:PORT, the value optional), view-any.
const Registry<ViewSettings>& view_registry();

// ---- reading a log ----

/// Groups: "layout" (columns, rate, time units), "units" (sensor units, bad rows), "bag".
const Registry<io::ReadOptions>& read_registry();

/// One file per sensor: --accel, --gyro, --mag (group "split").
const Registry<io::SplitPaths>& split_registry();

// ---- plumb noise ----

/// What `plumb noise` and plumb.noise take besides the log and its reading options.
struct NoiseSettings {
  /// Its `read` is not set here: the reading options are read_registry()'s.
  noise::NoiseAnalysisOptions analysis;
  std::string rostopic = formats::KalibrImuNoise{}.rostopic;  ///< the topic written to imu.yaml
  /// --calibration: a calibration file turning raw counts into physical units (each front
  /// end reads it; Python also takes a Calibration object).
  std::string calibration;
};

/// Group "noise".
const Registry<NoiseSettings>& noise_registry();

// ---- plumb export (autopilot parameters) ----

/// What `plumb export -f px4 | ardupilot` takes besides the calibration.
struct ExportSettings {
  int instance = 0;  ///< the autopilot's calibration slot (PX4 CAL_ACC0..3, ArduPilot 1..3)
  /// Device ids when the calibration file records none (0: not given).
  double device_id = 0, gyro_device_id = 0, mag_device_id = 0;
  /// --log: the ULog whose parameters hold the calibration PX4 applied to corrected readings.
  std::string log;
};

/// Group "autopilot".
const Registry<ExportSettings>& export_registry();

// ---- plumb history ----

/// Group "history": the repeatability and drift thresholds of `plumb history` and
/// plumb.Store's repeatability and drift.
const Registry<history::HistoryOptions>& history_registry();

// ---- plumb thermal ----

/// What `plumb thermal` takes besides the log, its reading options and its output files.
struct ThermalSettings {
  calib::ThermalFitOptions fit;
  /// The sensors' device ids for PX4's TC_*_ID; 0: the log's (a ULog's sensor_accel and
  /// sensor_gyro), else refused when PX4's file is asked for.
  formats::ThermalExportOptions ids;
};

/// Group "thermal".
const Registry<ThermalSettings>& thermal_registry();

}  // namespace plumb::options
