#include "plumb/options/option_registry.hpp"

#include <fmt/format.h>

#include <cmath>
#include <sstream>
#include <type_traits>

#include "plumb/core/error.hpp"
#include "plumb/core/units.hpp"

namespace plumb::options {
namespace {

double number_of(const Value& v) {
  if (const auto* d = std::get_if<double>(&v)) return *d;
  throw InputError("expected a number");
}

bool flag_of(const Value& v) {
  if (const auto* b = std::get_if<bool>(&v)) return *b;
  throw InputError("expected true or false");
}

const std::string& text_of(const Value& v) {
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  throw InputError("expected text");
}

Value text_or_unset(const std::string& s) { return s.empty() ? Value{} : Value{s}; }

// A default-constructed Settings: what "unset" restores and where defaults are read.
template <typename S>
const S& defaults() {
  static const S d{};
  return d;
}

// The builders below bind an option to a field through `field`, a generic lambda returning
// a reference to it in a const or mutable Settings: one accessor for get and set, and unset
// restores the field of a default-constructed Settings.

template <typename S>
Option<S> base(std::string name, std::string group, Kind kind, std::string help) {
  Option<S> o;
  o.name = std::move(name);
  o.group = std::move(group);
  o.kind = kind;
  o.help = std::move(help);
  return o;
}

/// A double; with `zero_unset` its 0 means "automatic" and reads as unset.
template <typename S, typename F>
Option<S> number(std::string name, std::string group, std::string unit, std::string help, F field,
                 Check check, bool zero_unset = false) {
  auto o = base<S>(std::move(name), std::move(group), Kind::kNumber, std::move(help));
  o.unit = std::move(unit);
  o.check = check;
  o.get = [field, zero_unset](const S& s) -> Value {
    const double v = field(s);
    return zero_unset && v == 0 ? Value{} : Value{v};
  };
  o.set = [field](S& s, const Value& v) {
    field(s) = std::holds_alternative<std::monostate>(v) ? field(defaults<S>()) : number_of(v);
  };
  return o;
}

/// A std::optional<double>, unset when empty.
template <typename S, typename F>
Option<S> optional_number(std::string name, std::string group, std::string unit, std::string help,
                          F field, Check check) {
  auto o = base<S>(std::move(name), std::move(group), Kind::kNumber, std::move(help));
  o.unit = std::move(unit);
  o.check = check;
  o.get = [field](const S& s) -> Value { return field(s) ? Value{*field(s)} : Value{}; };
  o.set = [field](S& s, const Value& v) {
    if (std::holds_alternative<std::monostate>(v)) return field(s).reset();
    field(s) = number_of(v);
  };
  return o;
}

template <typename S, typename F>
Option<S> flag(std::string name, std::string group, std::string help, F field,
               bool inverted = false) {
  auto o = base<S>(std::move(name), std::move(group), Kind::kFlag, std::move(help));
  o.get = [field, inverted](const S& s) -> Value { return field(s) != inverted; };
  o.set = [field, inverted](S& s, const Value& v) {
    field(s) =
        std::holds_alternative<std::monostate>(v) ? field(defaults<S>()) : flag_of(v) != inverted;
  };
  return o;
}

template <typename S, typename F>
Option<S> text(std::string name, std::string group, Kind kind, std::string help, F field) {
  auto o = base<S>(std::move(name), std::move(group), kind, std::move(help));
  o.get = [field](const S& s) { return text_or_unset(field(s)); };
  o.set = [field](S& s, const Value& v) {
    field(s) = std::holds_alternative<std::monostate>(v) ? field(defaults<S>()) : text_of(v);
  };
  return o;
}

/// One of a fixed list of (name, value) into `field` (a plain enum).
template <typename S, typename F, typename E>
Option<S> choice(std::string name, std::string group, std::string help, F field,
                 std::vector<std::pair<std::string, E>> values) {
  auto o = base<S>(std::move(name), std::move(group), Kind::kChoice, std::move(help));
  for (const auto& [k, v] : values) o.choices.push_back(k);
  const std::string expected = fmt::format("expected one of {}", fmt::join(o.choices, ", "));
  o.get = [field, values](const S& s) -> Value {
    for (const auto& [k, v] : values)
      if (v == field(s)) return k;
    return {};
  };
  o.set = [field, values, expected](S& s, const Value& v) {
    if (std::holds_alternative<std::monostate>(v)) return void(field(s) = field(defaults<S>()));
    for (const auto& [k, e] : values)
      if (k == text_of(v)) return void(field(s) = e);
    throw InputError(expected);
  };
  return o;
}

/// A unit read leniently by `parse` into a std::optional field; `accept` may refuse some.
template <typename S, typename F, typename U>
Option<S> units(std::string name, std::string group, std::string help, F field,
                std::optional<U> (*parse)(std::string_view), std::vector<std::string> usual,
                std::string expected, bool (*accept)(U) = nullptr) {
  auto o = base<S>(std::move(name), std::move(group), Kind::kUnits, std::move(help));
  o.choices = std::move(usual);
  o.expected = expected;
  o.get = [field](const S& s) -> Value {
    return field(s) ? Value{std::string(to_string(*field(s)))} : Value{};
  };
  o.set = [field, parse, expected, accept](S& s, const Value& v) {
    if (std::holds_alternative<std::monostate>(v)) return field(s).reset();
    const auto u = parse(text_of(v));
    if (!u || (accept && !accept(*u))) throw InputError("expected " + expected);
    field(s) = *u;
  };
  return o;
}

// ---- plumb calibrate ----

using CS = CalibrateSettings;

std::vector<Option<CS>> accel_options() {
  std::vector<Option<CS>> v;
  v.push_back(units<CS>(
      "output-units", "accel",
      "Units of the calibrated acceleration: g or m/s^2 (default: input units, g for counts)",
      [](auto& s) -> auto& { return s.calib.accel.output_units; }, parse_accel_units,
      {"g", "m/s^2"}, "g or m/s^2", +[](AccelUnits u) { return u != AccelUnits::kCounts; }));
  v.push_back(number<CS>(
      "gravity", "accel", "", "|g| in the output units (default 1 g or 9.80665 m/s^2)",
      [](auto& s) -> auto& { return s.calib.accel.gravity; }, Check::kPositive, true));
  v.push_back(optional_number<CS>(
      "threshold", "accel", "",
      "Still threshold, x the still start's variance (default: chosen by a sweep)",
      [](auto& s) -> auto& { return s.calib.accel.threshold_factor; }, Check::kPositive));
  v.push_back(number<CS>(
      "window", "accel", "s", "Variance window [s]",
      [](auto& s) -> auto& { return s.calib.accel.detector.window_s; }, Check::kPositive));
  v.push_back(number<CS>(
      "min-pose", "accel", "s", "Shortest still pose kept [s]",
      [](auto& s) -> auto& { return s.calib.accel.detector.min_pose_s; }, Check::kPositive));
  v.push_back(number<CS>(
      "min-still-start", "accel", "s", "Shortest still start [s]",
      [](auto& s) -> auto& { return s.calib.accel.detector.min_still_start_s; }, Check::kPositive));
  return v;
}

Option<CS> accel_model_option() {
  auto o = base<CS>(
      "acc-model", "accel", Kind::kChoice,
      "Accelerometer model: linear (the 9-parameter model: bias, scale, non-orthogonality, "
      "T*S*(raw - b); 'seed9' is read as linear), "
      "quadratic, asymmetric, temperature (needs a temperature column), or auto (chosen by "
      "leave-one-pose-out cross-validation)");
  for (const auto k : {models::AccelModelKind::kLinear, models::AccelModelKind::kQuadratic,
                       models::AccelModelKind::kAsymmetric, models::AccelModelKind::kTemperature})
    o.choices.emplace_back(models::to_string(k));
  o.choices.emplace_back("auto");
  o.aliases = {{"seed9", "linear"}};  // the linear model's name in files before 0.2
  o.other_names = {"accel-model"};
  o.get = [](const CS& s) -> Value {
    const auto& a = s.calib.accel;
    return a.choose_model ? std::string("auto") : std::string(models::to_string(a.fit.model));
  };
  o.set = [](CS& s, const Value& v) {
    auto& a = s.calib.accel;
    if (std::holds_alternative<std::monostate>(v)) {
      a.choose_model = defaults<CS>().calib.accel.choose_model;
      a.fit.model = defaults<CS>().calib.accel.fit.model;
      return;
    }
    const std::string& c = text_of(v);
    a.choose_model = c == "auto";
    if (!a.choose_model) {
      const auto kind = models::parse_accel_model_kind(c);
      if (!kind)
        throw InputError("expected one of linear, quadratic, asymmetric, temperature, auto");
      a.fit.model = *kind;
    }
  };
  return o;
}

Option<CS> accel_data_option() {
  auto o = base<CS>(
      "acc-data", "accel", Kind::kChoice,
      "Accelerometer data: poses (still poses), tumble (the quasi-static samples of a slow "
      "motion, no still poses needed), both, or auto (poses, joined by the motion when it "
      "predicts held-out poses better; the tumble when there are no usable poses)");
  for (const auto d : {calib::AccelData::kPoses, calib::AccelData::kTumble, calib::AccelData::kBoth,
                       calib::AccelData::kAuto})
    o.choices.emplace_back(calib::to_string(d));
  o.other_names = {"accel-data"};
  o.get = [](const CS& s) -> Value { return std::string(calib::to_string(s.calib.accel.data)); };
  o.set = [](CS& s, const Value& v) {
    s.calib.accel.data = std::holds_alternative<std::monostate>(v)
                             ? defaults<CS>().calib.accel.data
                             : calib::parse_accel_data(text_of(v));
  };
  return o;
}

std::vector<Option<CS>> summary_options() {
  std::vector<Option<CS>> v;
  v.push_back(flag<CS>(
      "poses", "summary", "Print the residual of every pose",
      [](auto& s) -> auto& { return s.summary.show_poses; }));
  v.push_back(flag<CS>(
      "quiet", "summary", "Print only the summary",
      [](auto& s) -> auto& { return s.summary.quiet; }));
  v.back().short_name = 'q';
  return v;
}

// The gyroscope's bias and model as the names the user gives; the fields hold them as the
// choice's switches (GyroModelChoiceOptions).
std::string gyro_bias_name(const calib::GyroCalibrationOptions& g) {
  return g.choose_model && g.choice.vary_bias ? "auto"
         : g.fit_bias                         ? "fit"
         : g.bias_temperature                 ? "temperature"
                                              : "still";
}

std::string gyro_model_name(const calib::GyroCalibrationOptions& g) {
  return g.choose_model && g.choice.vary_g_sensitivity ? "auto"
         : g.g_sensitive                               ? "g-sensitive"
                                                       : "matrix";
}

std::vector<Option<CS>> gyro_options() {
  std::vector<Option<CS>> v;
  v.push_back(choice<CS>(
      "gyro-output-units", "gyro", "Units of the calibrated rate: rad/s or deg/s",
      [](auto& s) -> auto& { return s.calib.gyro.output_units; },
      std::vector<std::pair<std::string, GyroUnits>>{{"rad/s", GyroUnits::kRadPerSecond},
                                                     {"deg/s", GyroUnits::kDegPerSecond}}));
  auto bias = base<CS>(
      "gyro-bias", "gyro", Kind::kChoice,
      "Gyro bias: 'still' (mean of the still start), 'fit' (refined with the motions), "
      "'temperature' (linear in temperature, from the still start and poses; needs a "
      "temperature column) or 'auto' (still or fit, chosen by held-out motions; the default "
      "with --gyro-model auto, else still)");
  bias.choices = {"auto", "still", "fit", "temperature"};
  bias.get = [](const CS& s) -> Value { return gyro_bias_name(s.calib.gyro); };
  bias.set = [](CS& s, const Value& v) {
    const std::string c = std::holds_alternative<std::monostate>(v)
                              ? gyro_bias_name(defaults<CS>().calib.gyro)
                              : text_of(v);
    auto& g = s.calib.gyro;
    g.choice.vary_bias = c == "auto";
    g.fit_bias = c == "fit";
    g.bias_temperature = c == "temperature";
    s.gyro_bias_given = !std::holds_alternative<std::monostate>(v);
  };
  v.push_back(std::move(bias));
  auto model = base<CS>(
      "gyro-model", "gyro", Kind::kChoice,
      "Gyro model: 'matrix' (M*(raw - b): scales, non-orthogonality and misalignment in one "
      "3x3 matrix; 'seed' is read as matrix), 'g-sensitive' (also - G*a, G from the still "
      "poses' rates against gravity) or 'auto' (the one that predicts each motion best from "
      "the fit made without it; see docs/gyro_model_choice.md)");
  model.choices = {"auto", "matrix", "g-sensitive"};
  model.aliases = {{"seed", "matrix"}};  // the plain model's name before the choice existed
  model.get = [](const CS& s) -> Value { return gyro_model_name(s.calib.gyro); };
  model.set = [](CS& s, const Value& v) {
    const std::string c = std::holds_alternative<std::monostate>(v)
                              ? gyro_model_name(defaults<CS>().calib.gyro)
                              : text_of(v);
    s.calib.gyro.choice.vary_g_sensitivity = c == "auto";
    s.calib.gyro.g_sensitive = c == "g-sensitive";
  };
  v.push_back(std::move(model));
  v.push_back(flag<CS>(
      "motions", "gyro", "Print the residual of every motion",
      [](auto& s) -> auto& { return s.summary.show_motions; }));
  v.push_back(text<CS>(
      "accel-from", "gyro", Kind::kPath,
      "Use this accelerometer calibration instead of fitting one (plumb YAML or "
      "imu_tk .calib), e.g. to calibrate the gyroscope when the poses cannot "
      "pin the accelerometer",
      [](auto& s) -> auto& { return s.accel_from; }));
  v.push_back(flag<CS>(
      "no-accel", "gyro",
      "Do not calibrate the accelerometer (nor the gyroscope, which needs it): the magnetometer "
      "alone, in its own frame, e.g. from a tumble with no still poses",
      [](auto& s) -> auto& { return s.calib.calibrate_accel; }, true));
  v.push_back(flag<CS>(
      "no-gyro", "gyro",
      "Do not calibrate the gyroscope (the accelerometer and magnetometer alone)",
      [](auto& s) -> auto& { return s.calib.calibrate_gyro; }, true));
  return v;
}

std::vector<Option<CS>> mag_options() {
  using Loss = calib::MagCalibrationOptions::Loss;
  std::vector<Option<CS>> v;
  v.push_back(number<CS>(
      "field-norm", "mag", "",
      "Magnetometer: |calibrated field|, e.g. the local field strength in uT",
      [](auto& s) -> auto& { return s.calib.mag.field_norm; }, Check::kPositive));
  v.push_back(choice<CS>(
      "mag-robust", "mag", "Magnetometer: robust loss (huber, cauchy, none)",
      [](auto& s) -> auto& { return s.calib.mag.loss; },
      std::vector<std::pair<std::string, Loss>>{
          {"huber", Loss::kHuber}, {"cauchy", Loss::kCauchy}, {"none", Loss::kNone}}));
  v.push_back(number<CS>(
      "mag-robust-threshold", "mag", "",
      "Magnetometer: spike threshold, x the residuals' robust standard deviation",
      [](auto& s) -> auto& { return s.calib.mag.robust_threshold_sigmas; }, Check::kPositive));
  v.push_back(number<CS>(
      "mag-align-tolerance", "mag", "",
      "Magnetometer alignment without still poses: use samples with | |a| - g "
      "| below this fraction of g",
      [](auto& s) -> auto& { return s.calib.mag.align_gravity_tolerance; }, Check::kPositive));
  v.push_back(flag<CS>(
      "mag-no-align", "mag",
      "Keep the magnetometer in its own frame (no alignment to the accelerometer)",
      [](auto& s) -> auto& { return s.calib.align_mag; }, true));
  v.push_back(flag<CS>(
      "no-mag", "mag", "Do not calibrate the magnetometer",
      [](auto& s) -> auto& { return s.calib.calibrate_mag; }, true));
  return v;
}

// ---- reading ----

using RO = io::ReadOptions;

std::vector<Option<RO>> layout_options() {
  std::vector<Option<RO>> v;
  auto columns =
      base<RO>("columns", "layout", Kind::kText,
               "Column roles in file order, e.g. t,ax,ay,az,gx,gy,gz (- skips a column)");
  columns.get = [](const RO& r) -> Value {
    std::string s;
    for (const auto role : r.columns) {
      if (!s.empty()) s += ',';
      s += io::role_name(role);
    }
    return text_or_unset(s);
  };
  columns.set = [](RO& r, const Value& v) {
    r.columns = std::holds_alternative<std::monostate>(v) ? std::vector<io::Role>{}
                                                          : io::parse_columns(text_of(v));
  };
  v.push_back(std::move(columns));
  v.push_back(optional_number<RO>(
      "rate", "layout", "Hz", "Sampling rate [Hz] when the log has no timestamps",
      [](auto& r) -> auto& { return r.rate_hz; }, Check::kPositive));
  v.back().other_names = {"rate-hz"};
  auto time = choice<RO>(
      "time-units", "layout", "Timestamp units: s, ms, us, ns (default: detect)",
      [](auto& r) -> auto& { return r.time_units; },
      std::vector<std::pair<std::string, std::optional<TimeUnits>>>{
          {"s", TimeUnits::kSeconds},
          {"ms", TimeUnits::kMilliseconds},
          {"us", TimeUnits::kMicroseconds},
          {"ns", TimeUnits::kNanoseconds}});
  v.push_back(std::move(time));
  return v;
}

std::vector<Option<RO>> units_options() {
  std::vector<Option<RO>> v;
  v.push_back(units<RO>(
      "acc-units", "units", "Accelerometer units: g, m/s^2, counts (default: detect)",
      [](auto& r) -> auto& { return r.accel_units; }, parse_accel_units, {"g", "m/s^2", "counts"},
      "g, m/s^2 or counts"));
  v.back().other_names = {"accel-units"};
  v.push_back(units<RO>(
      "gyro-units", "units", "Gyroscope units: rad/s, deg/s, counts",
      [](auto& r) -> auto& { return r.gyro_units; }, parse_gyro_units, {"rad/s", "deg/s", "counts"},
      "rad/s, deg/s or counts"));
  v.push_back(units<RO>(
      "mag-units", "units", "Magnetometer units: gauss, uT, nT, counts",
      [](auto& r) -> auto& { return r.mag_units; }, parse_mag_units,
      {"gauss", "uT", "nT", "counts"}, "gauss, uT, nT or counts"));
  v.push_back(flag<RO>(
      "skip-bad-rows", "units", "Skip malformed rows with a counted warning",
      [](auto& r) -> auto& { return r.skip_bad_rows; }));
  return v;
}

std::vector<Option<RO>> bag_options() {
  std::vector<Option<RO>> v;
  v.push_back(text<RO>(
      "topic", "bag", Kind::kText,
      "Bags: the sensor_msgs/Imu topic (default: the only one in the file); ULog: "
      "sensor_accel:N (with sensor_gyro:N), sensor_combined or vehicle_imu:N (default: the "
      "densest, raw on a tie); DataFlash: IMU:N or ACC:N (with GYR:N) (default: the densest, "
      "ACC/GYR on a tie)",
      [](auto& r) -> auto& { return r.topic; }));
  v.push_back(text<RO>(
      "mag-topic", "bag", Kind::kText,
      "Bags: the sensor_msgs/MagneticField topic (default: the only one); ULog: sensor_mag:N "
      "or vehicle_magnetometer:N; DataFlash: MAG:N",
      [](auto& r) -> auto& { return r.mag_topic; }));
  v.push_back(text<RO>(
      "temp-topic", "bag", Kind::kText,
      "Bags: the sensor_msgs/Temperature topic (default: the only one)",
      [](auto& r) -> auto& { return r.temp_topic; }));
  v.push_back(choice<RO>(
      "time", "bag", "Bags: time samples by their header stamps or by the recorder's receive time",
      [](auto& r) -> auto& { return r.bag_time; },
      std::vector<std::pair<std::string, io::BagTime>>{{"header", io::BagTime::kHeader},
                                                       {"receive", io::BagTime::kReceive}}));
  return v;
}

// ---- noise ----

using NS = NoiseSettings;

std::vector<Option<NS>> noise_options() {
  std::vector<Option<NS>> v;
  v.push_back(text<NS>(
      "calibration", "noise", Kind::kPath,
      "Calibration file whose models turn raw counts into physical units",
      [](auto& s) -> auto& { return s.calibration; }));
  v.push_back(number<NS>(
      "acc-lsb-per-g", "noise", "counts/g",
      "Nominal accelerometer scale of raw counts [counts/g], e.g. 16384",
      [](auto& s) -> auto& { return s.analysis.accel_counts_per_g; }, Check::kPositive, true));
  v.back().other_names = {"accel-lsb-per-g"};
  v.push_back(number<NS>(
      "gyro-lsb-per-dps", "noise", "counts/(deg/s)",
      "Nominal gyroscope scale of raw counts [counts/(deg/s)], e.g. 131",
      [](auto& s) -> auto& { return s.analysis.gyro_counts_per_dps; }, Check::kPositive, true));
  v.push_back(text<NS>(
      "rostopic", "noise", Kind::kText, "rostopic written to imu.yaml",
      [](auto& s) -> auto& { return s.rostopic; }));
  v.push_back(flag<NS>(
      "split-gaps", "noise",
      "Cut the log at gaps in the timestamps and pool the pieces (default: refuse)",
      [](auto& s) -> auto& { return s.analysis.split_gaps; }));
  v.push_back(number<NS>(
      "max-gap", "noise", "s",
      "A step longer than this is a gap [s] (default: 25 mean steps, at least 0.25 s)",
      [](auto& s) -> auto& { return s.analysis.max_gap_s; }, Check::kPositive, true));
  auto per_decade = base<NS>("per-decade", "noise", Kind::kInteger, "Averaging times per decade");
  per_decade.check = Check::kRange;
  per_decade.lo = 1;
  per_decade.hi = 1000;
  per_decade.get = [](const NS& s) -> Value {
    return static_cast<double>(s.analysis.allan.points_per_decade);
  };
  per_decade.set = [](NS& s, const Value& v) {
    s.analysis.allan.points_per_decade = std::holds_alternative<std::monostate>(v)
                                             ? defaults<NS>().analysis.allan.points_per_decade
                                             : static_cast<int>(number_of(v));
  };
  v.push_back(std::move(per_decade));
  v.push_back(number<NS>(
      "max-tau", "noise", "", "Longest averaging time as a fraction of the record",
      [](auto& s) -> auto& { return s.analysis.allan.max_tau_fraction; }, Check::kRange));
  v.back().lo = 0.001;
  v.back().hi = 0.5;
  return v;
}

/// A whole number in a field of any integer type, within [lo, hi].
template <typename S, typename F>
Option<S> integer(std::string name, std::string group, std::string help, F field, double lo,
                  double hi) {
  auto o = base<S>(std::move(name), std::move(group), Kind::kInteger, std::move(help));
  o.check = Check::kRange;
  o.lo = lo;
  o.hi = hi;
  o.get = [field](const S& s) -> Value { return static_cast<double>(field(s)); };
  o.set = [field](S& s, const Value& v) {
    using T = std::remove_reference_t<decltype(field(s))>;
    field(s) = std::holds_alternative<std::monostate>(v) ? field(defaults<S>())
                                                         : static_cast<T>(number_of(v));
  };
  return o;
}

using TS = ThermalSettings;

std::vector<Option<TS>> thermal_options() {
  std::vector<Option<TS>> v;
  v.push_back(integer<TS>(
      "order", "thermal", "Order of the bias-versus-temperature polynomials (1..3)",
      [](auto& s) -> auto& { return s.fit.order; }, 1, 3));
  v.push_back(number<TS>(
      "window", "thermal", "s", "Shortest averaging window [s] (longer for logs over 150 windows)",
      [](auto& s) -> auto& { return s.fit.window_s; }, Check::kPositive));
  v.push_back(number<TS>(
      "min-span", "thermal", "K", "Narrowest temperature sweep fitted [K]",
      [](auto& s) -> auto& { return s.fit.min_span_k; }, Check::kPositive));
  v.push_back(integer<TS>(
      "accel-id", "thermal", "PX4's TC_A*_ID: the accelerometer's device id (0: the log's)",
      [](auto& s) -> auto& { return s.ids.accel_device_id; }, 0, 2147483647));
  v.push_back(integer<TS>(
      "gyro-id", "thermal", "PX4's TC_G*_ID: the gyroscope's device id (0: the log's)",
      [](auto& s) -> auto& { return s.ids.gyro_device_id; }, 0, 2147483647));
  v.push_back(integer<TS>(
      "sensor-index", "thermal",
      "The parameters' sensor index i: PX4's TC_A<i>, ArduPilot's TCAL<i+1>",
      [](auto& s) -> auto& { return s.ids.instance; }, 0, 2));
  return v;
}

template <typename S>
Registry<S> joined(std::initializer_list<std::vector<Option<S>>> parts) {
  Registry<S> r;
  for (const auto& p : parts) r.options.insert(r.options.end(), p.begin(), p.end());
  return r;
}

}  // namespace

std::string_view to_string(Kind k) {
  switch (k) {
    case Kind::kFlag:
      return "flag";
    case Kind::kNumber:
      return "number";
    case Kind::kInteger:
      return "integer";
    case Kind::kText:
      return "text";
    case Kind::kPath:
      return "path";
    case Kind::kChoice:
      return "choice";
    case Kind::kUnits:
      break;
  }
  return "units";
}

std::string python_name(std::string_view name) {
  std::string s(name);
  for (char& c : s)
    if (c == '-') c = '_';
  return s;
}

std::string check_message(Check check, double lo, double hi, double v) {
  const std::string shown = value_text(v);
  switch (check) {
    case Check::kNone:
      return {};
    case Check::kPositive:
      return v > 0 ? std::string() : "must be positive, not " + shown;
    case Check::kNonNegative:
      return v >= 0 ? std::string() : "must be zero or more, not " + shown;
    case Check::kRange:
      return v >= lo && v <= hi ? std::string()
                                : fmt::format("must be in [{} - {}], not {}", value_text(lo),
                                              value_text(hi), shown);
  }
  return {};
}

std::string value_text(const Value& v) {
  if (const auto* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  if (const auto* d = std::get_if<double>(&v)) {
    std::ostringstream os;  // the CLI's defaults were shown so (CLI11 streams them)
    os << *d;
    return os.str();
  }
  return {};
}

template <typename S>
void set_text(S& s, const Option<S>& o, const std::string& text) {
  switch (o.kind) {
    case Kind::kFlag:
      if (text != "true" && text != "false") throw InputError("expected true or false");
      return o.set(s, text == "true");
    case Kind::kNumber:
    case Kind::kInteger: {
      double v = 0;
      if (!io::parse_double(text, v)) throw InputError("expected a number, not '" + text + "'");
      if (const auto why = check_message(o.check, o.lo, o.hi, v); !why.empty())
        throw InputError(why);
      return o.set(s, v);
    }
    case Kind::kChoice: {
      const std::string c = resolve_choice(o, text);
      if (c.empty())
        throw InputError(fmt::format("{} not in {{{}}}", text, fmt::join(o.choices, ",")));
      return o.set(s, c);
    }
    case Kind::kText:
    case Kind::kPath:
    case Kind::kUnits:
      return o.set(s, text);
  }
}

template <typename S>
std::string default_text(const Option<S>& o) {
  return value_text(o.get(defaults<S>()));
}

template void set_text(CalibrateSettings&, const Option<CalibrateSettings>&, const std::string&);
template void set_text(io::ReadOptions&, const Option<io::ReadOptions>&, const std::string&);
template void set_text(io::SplitPaths&, const Option<io::SplitPaths>&, const std::string&);
template void set_text(NoiseSettings&, const Option<NoiseSettings>&, const std::string&);
template std::string default_text(const Option<CalibrateSettings>&);
template std::string default_text(const Option<io::ReadOptions>&);
template std::string default_text(const Option<io::SplitPaths>&);
template std::string default_text(const Option<NoiseSettings>&);
template void set_text(ViewSettings&, const Option<ViewSettings>&, const std::string&);
template std::string default_text(const Option<ViewSettings>&);
template void set_text(history::HistoryOptions&, const Option<history::HistoryOptions>&,
                       const std::string&);
template std::string default_text(const Option<history::HistoryOptions>&);
template void set_text(ExportSettings&, const Option<ExportSettings>&, const std::string&);
template std::string default_text(const Option<ExportSettings>&);
template void set_text(ThermalSettings&, const Option<ThermalSettings>&, const std::string&);
template std::string default_text(const Option<ThermalSettings>&);

calib::CalibrationOptions resolved(const CalibrateSettings& s) {
  calib::CalibrationOptions o = s.calib;
  if (!s.gyro_bias_given && !o.gyro.choice.vary_g_sensitivity) o.gyro.choice.vary_bias = false;
  return o;
}

const Registry<CalibrateSettings>& calibrate_registry() {
  static const Registry<CS> r = [] {
    auto accel = accel_options();
    accel.push_back(accel_model_option());
    accel.push_back(accel_data_option());
    return joined<CS>({accel, summary_options(), gyro_options(), mag_options()});
  }();
  return r;
}

const Registry<io::ReadOptions>& read_registry() {
  static const Registry<RO> r = joined<RO>({layout_options(), units_options(), bag_options()});
  return r;
}

const Registry<io::SplitPaths>& split_registry() {
  using SP = io::SplitPaths;
  static const Registry<SP> r = joined<SP>({{
      text<SP>(
          "accel", "split", Kind::kPath,
          "Accelerometer file (imu_tk style 't x y z'), instead of LOG",
          [](auto& p) -> auto& { return p.accel; }),
      text<SP>(
          "gyro", "split", Kind::kPath, "Gyroscope file (imu_tk style 't x y z'), instead of LOG",
          [](auto& p) -> auto& { return p.gyro; }),
      text<SP>(
          "mag", "split", Kind::kPath, "Magnetometer file, with its own timestamps or rate",
          [](auto& p) -> auto& { return p.mag; }),
  }});
  return r;
}

const Registry<NoiseSettings>& noise_registry() {
  static const Registry<NS> r = joined<NS>({noise_options()});
  return r;
}

namespace {

using ES = ExportSettings;

Option<ES> device_id_option(std::string name, std::string help, double ES::*field) {
  // A number, not kInteger: ids use all 32 bits, beyond an int.
  auto o = base<ES>(std::move(name), "autopilot", Kind::kNumber, std::move(help));
  o.check = Check::kRange;
  o.lo = 1;
  o.hi = 4294967295.0;
  o.get = [field](const ES& s) -> Value { return s.*field == 0 ? Value{} : Value{s.*field}; };
  o.set = [field](ES& s, const Value& v) {
    if (std::holds_alternative<std::monostate>(v)) return void(s.*field = 0.0);
    const double id = number_of(v);
    if (id != std::floor(id)) throw InputError("expected a whole number");
    s.*field = id;
  };
  return o;
}

std::vector<Option<ES>> export_options() {
  std::vector<Option<ES>> v;
  auto instance = base<ES>("instance", "autopilot", Kind::kInteger,
                           "Calibration slot to write: PX4 0..3 (CAL_ACC0..3), ArduPilot 0..2 "
                           "(INS_ACC, INS_ACC2, INS_ACC3)");
  instance.check = Check::kRange;
  instance.lo = 0;
  instance.hi = 3;
  instance.get = [](const ES& s) -> Value { return static_cast<double>(s.instance); };
  instance.set = [](ES& s, const Value& v) {
    s.instance = std::holds_alternative<std::monostate>(v) ? 0 : static_cast<int>(number_of(v));
  };
  v.push_back(std::move(instance));
  v.push_back(device_id_option(
      "device-id",
      "Device id of the accelerometer (and gyroscope) when the calibration file records none",
      &ES::device_id));
  v.push_back(device_id_option("gyro-device-id",
                               "Device id of the gyroscope when it is not the accelerometer's",
                               &ES::gyro_device_id));
  v.push_back(device_id_option(
      "mag-device-id", "Device id of the magnetometer when the calibration file records none",
      &ES::mag_device_id));
  v.push_back(text<ES>(
      "log", "autopilot", Kind::kPath,
      "The autopilot log calibrated, when it held corrected readings (PX4's sensor_combined, "
      "any ArduPilot IMU): its CAL_* or INS_*/COMPASS_* parameters are composed in",
      [](auto& s) -> auto& { return s.log; }));
  return v;
}

}  // namespace

const Registry<ES>& export_registry() {
  static const Registry<ES> r = joined<ES>({export_options()});
  return r;
}

namespace {

using HO = history::HistoryOptions;

std::vector<Option<HO>> history_options() {
  std::vector<Option<HO>> v;
  v.push_back(number<HO>(
      "alpha", "history", "1",
      "A group's sessions are inconsistent below this chi-square p-value [1]",
      [](auto& s) -> auto& { return s.alpha; }, Check::kPositive));
  v.push_back(number<HO>(
      "drift-alpha", "history", "1",
      "A session has drifted below this p-value of its Mahalanobis distance [1]",
      [](auto& s) -> auto& { return s.drift_alpha; }, Check::kPositive));
  v.push_back(number<HO>(
      "drift-z", "history", "sigma",
      "... or when a parameter moved by at least this many combined sigma [sigma]",
      [](auto& s) -> auto& { return s.drift_z; }, Check::kPositive));
  return v;
}

}  // namespace

const Registry<HO>& history_registry() {
  static const Registry<HO> r = joined<HO>({history_options()});
  return r;
}

const Registry<ThermalSettings>& thermal_registry() {
  static const Registry<TS> r = joined<TS>({thermal_options()});
  return r;
}

const Registry<ViewSettings>& view_registry() {
  using VS = ViewSettings;
  static const Registry<VS> r = [] {
    // --view's value is optional: given at all, the view is on; its text, when there is one,
    // the address.
    auto view = base<VS>("view", "view", Kind::kText,
                         "Serve a live page at ADDR:PORT (default 127.0.0.1 and a free port)");
    view.get = [](const VS& s) { return s.enabled ? Value{s.address} : Value{}; };
    view.set = [](VS& s, const Value& v) {
      s.enabled = !std::holds_alternative<std::monostate>(v);
      s.address = s.enabled ? text_of(v) : std::string();
    };
    return joined<VS>({{view, flag<VS>(
                                  "view-any", "view",
                                  "Allow --view an address that is not loopback (other "
                                  "machines can then see the page)",
                                  [](auto& s) -> auto& { return s.any; })}});
  }();
  return r;
}

}  // namespace plumb::options
