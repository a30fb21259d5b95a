// Which of a ULog's messages carry the IMU, and their samples (see docs/drone_logs.md for
// which PX4 message stands before and which after its calibration).

#include "io/ulog/ulog_samples.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "io/autopilot_topics.hpp"
#include "plumb/core/error.hpp"

namespace plumb::io::ulog {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// sensor_combined's accelerometer_timestamp_relative when the accelerometer is invalid.
constexpr double kRelativeInvalid = 2147483647.0;

using autopilot::count;
using autopilot::densest;
using autopilot::find;
using autopilot::Named;
using autopilot::topic_list;

// "sensor_accel:1" -> {sensor_accel, 1}; "sensor_combined" -> {sensor_combined, -1}.
Named parse_named(const std::string& text, const std::string& path) {
  return autopilot::parse_named(text, path, "topic", "a multi_id");
}

void set_source(AutopilotSource& s, std::string message, AutopilotStage stage, const UlogTopic* t) {
  s.message = std::move(message);
  s.stage = stage;
  s.device_id = t ? t->device_id : 0;
}

void choose_named_imu(Choice& ch, const UlogContents& c, const Named& n, const std::string& path,
                      const std::string& asked) {
  const UlogTopic* t = find(c, n.name, n.instance < 0 ? 0 : n.instance);
  if (!t) t = n.instance < 0 ? find(c, n.name, -1) : nullptr;
  if (!t)
    throw InputError(
        fmt::format("{}: no topic '{}'; its sensor topics: {}", path, asked, topic_list(c)));
  ch.imu_instance = t->instance;
  const std::string inst = fmt::format(":{}", t->instance);
  if (n.name == "sensor_accel" || n.name == "sensor_gyro") {
    ch.imu = ImuKind::kRaw;
    ch.raw_accel = n.name == "sensor_accel" || find(c, "sensor_accel", t->instance);
    ch.raw_gyro = n.name == "sensor_gyro" || find(c, "sensor_gyro", t->instance);
    std::string msg = ch.raw_accel && ch.raw_gyro
                          ? fmt::format("sensor_accel{0} + sensor_gyro{0}", inst)
                          : n.name + inst;
    set_source(ch.imu_source, msg, AutopilotStage::kRaw, t);
  } else if (n.name == "sensor_combined") {
    ch.imu = ImuKind::kCombined;
    set_source(ch.imu_source, "sensor_combined", AutopilotStage::kCorrected, t);
  } else if (n.name == "vehicle_imu") {
    ch.imu = ImuKind::kVehicleImu;
    set_source(ch.imu_source, "vehicle_imu" + inst, AutopilotStage::kCorrected, t);
  } else {
    throw InputError(fmt::format(
        "{}: topic '{}' is not one plumb reads the IMU from (sensor_accel, sensor_gyro, "
        "sensor_combined, vehicle_imu; an instance as ':1')",
        path, asked));
  }
  ch.decisions.push_back(
      fmt::format("IMU: {} as asked ({} messages)", ch.imu_source.message, t->messages));
}

// Raw when it is at least as dense as the corrected messages: it is what a calibration
// wants, and PX4 logs it sparsely unless told to.
void choose_default_imu(Choice& ch, const UlogContents& c) {
  std::uint64_t n_raw = 0, n_comb = count(c, "sensor_combined", -1), n_vimu = 0;
  const int raw = densest(c, "sensor_accel", n_raw, "sensor_gyro");
  const int vimu = densest(c, "vehicle_imu", n_vimu);
  if (raw >= 0 && n_raw > 0 && n_raw >= n_comb && n_raw >= n_vimu) {
    ch.imu = ImuKind::kRaw;
    ch.imu_instance = raw;
    ch.raw_accel = ch.raw_gyro = true;
    set_source(ch.imu_source, fmt::format("sensor_accel:{0} + sensor_gyro:{0}", raw),
               AutopilotStage::kRaw, find(c, "sensor_accel", raw));
  } else if (n_comb > 0 && n_comb >= n_vimu) {
    ch.imu = ImuKind::kCombined;
    set_source(ch.imu_source, "sensor_combined", AutopilotStage::kCorrected,
               find(c, "sensor_combined", -1));
  } else if (vimu >= 0 && n_vimu > 0) {
    ch.imu = ImuKind::kVehicleImu;
    ch.imu_instance = vimu;
    set_source(ch.imu_source, fmt::format("vehicle_imu:{}", vimu), AutopilotStage::kCorrected,
               find(c, "vehicle_imu", vimu));
  } else {
    return;
  }
  const std::uint64_t n = ch.imu == ImuKind::kRaw        ? n_raw
                          : ch.imu == ImuKind::kCombined ? n_comb
                                                         : n_vimu;
  std::string why = fmt::format("IMU: {} ({} messages, the densest", ch.imu_source.message, n);
  if (ch.imu != ImuKind::kRaw && n_raw > 0)
    why += fmt::format(
        "; the raw sensor_accel/sensor_gyro hold {} at most: name one with "
        "--topic sensor_accel:N to read it",
        n_raw);
  ch.decisions.push_back(why + ")");
}

void choose_mag(Choice& ch, const UlogContents& c, const ReadOptions& o, const std::string& path) {
  std::uint64_t n_raw = 0, n_veh = 0;
  int raw = densest(c, "sensor_mag", n_raw);
  int veh = densest(c, "vehicle_magnetometer", n_veh);
  if (!o.mag_topic.empty()) {
    const Named n = parse_named(o.mag_topic, path);
    if (n.name != "sensor_mag" && n.name != "vehicle_magnetometer")
      throw InputError(
          fmt::format("{}: magnetometer topic '{}' is not sensor_mag or vehicle_magnetometer", path,
                      o.mag_topic));
    const UlogTopic* t = find(c, n.name, n.instance);
    if (!t)
      throw InputError(fmt::format("{}: no topic '{}'; its sensor topics: {}", path, o.mag_topic,
                                   topic_list(c)));
    (n.name == "sensor_mag" ? raw : veh) = t->instance;
    (n.name == "sensor_mag" ? n_raw : n_veh) = t->messages;
    if (n.name == "sensor_mag")
      n_veh = 0;
    else
      n_raw = 0;
  }
  if (n_raw == 0 && n_veh == 0) return;
  ch.mag = true;
  ch.mag_raw = n_raw >= n_veh;
  ch.mag_instance = ch.mag_raw ? raw : veh;
  const std::string name = ch.mag_raw ? "sensor_mag" : "vehicle_magnetometer";
  set_source(ch.mag_source, fmt::format("{}:{}", name, ch.mag_instance),
             ch.mag_raw ? AutopilotStage::kRaw : AutopilotStage::kCorrected,
             find(c, name, ch.mag_instance));
  ch.decisions.push_back(fmt::format("magnetometer: {} ({} messages, {}{})", ch.mag_source.message,
                                     std::max(n_raw, n_veh),
                                     o.mag_topic.empty() ? "the densest" : "as asked",
                                     ch.mag_raw ? "" : "; gauss after PX4's calibration"));
}

}  // namespace

Choice choose(const UlogContents& c, const ReadOptions& o, const std::string& path) {
  Choice ch;
  if (!o.topic.empty())
    choose_named_imu(ch, c, parse_named(o.topic, path), path, o.topic);
  else
    choose_default_imu(ch, c);
  choose_mag(ch, c, o, path);
  if (ch.imu == ImuKind::kNone && !ch.mag)
    throw InputError(fmt::format(
        "{}: no IMU or magnetometer messages (sensor_accel, sensor_gyro, sensor_combined, "
        "vehicle_imu, sensor_mag, vehicle_magnetometer); its sensor topics: {}",
        path, topic_list(c)));
  if (ch.imu != ImuKind::kNone)
    ch.decisions.push_back(fmt::format("IMU readings {}", to_string(ch.imu_source.stage)));
  return ch;
}

// The fields of one subscription that a sample is made of.
struct SampleStream::Fields {
  enum class Role { kSkip, kAccel, kGyro, kCombined, kVehicleImu, kMag } role = Role::kSkip;
  const UlogField* t = nullptr;  // timestamp_sample where present, else timestamp
  const UlogField *x = nullptr, *y = nullptr, *z = nullptr, *temp = nullptr;
  const UlogField *v1 = nullptr, *v2 = nullptr;    // arrays (gyro/accel, deltas, mag)
  const UlogField *dt1 = nullptr, *dt2 = nullptr;  // vehicle_imu's integration times
  const UlogField* rel = nullptr;                  // sensor_combined's accel offset
  std::string name;                                // the subscription these are of
  int instance = 0;
};

SampleStream::SampleStream(const std::string& path, Choice choice)
    : reader_(path), choice_(std::move(choice)) {}
SampleStream::~SampleStream() = default;

const SampleStream::Fields* SampleStream::fields_of(const UlogData& d) {
  const UlogSubscription& s = *d.subscription;
  if (fields_.size() <= s.msg_id) fields_.resize(s.msg_id + 1u);
  auto& slot = fields_[s.msg_id];
  if (slot && slot->name == s.name && slot->instance == s.multi_id) return slot.get();
  slot = std::make_unique<Fields>();
  Fields& f = *slot;
  f.name = s.name;
  f.instance = s.multi_id;
  using R = Fields::Role;
  const UlogFormat& fmt = *s.format;
  const int inst = s.multi_id;
  const bool raw_imu = choice_.imu == ImuKind::kRaw && inst == choice_.imu_instance;
  if (s.name == "sensor_accel" && raw_imu && choice_.raw_accel) f.role = R::kAccel;
  if (s.name == "sensor_gyro" && raw_imu && choice_.raw_gyro) f.role = R::kGyro;
  if (s.name == "sensor_combined" && choice_.imu == ImuKind::kCombined) f.role = R::kCombined;
  if (s.name == "vehicle_imu" && choice_.imu == ImuKind::kVehicleImu &&
      inst == choice_.imu_instance)
    f.role = R::kVehicleImu;
  if (choice_.mag && inst == choice_.mag_instance &&
      s.name == (choice_.mag_raw ? "sensor_mag" : "vehicle_magnetometer"))
    f.role = R::kMag;
  f.t = fmt.find("timestamp_sample");
  if (!f.t || f.role == R::kCombined) f.t = fmt.find("timestamp");
  f.x = fmt.find("x");
  f.y = fmt.find("y");
  f.z = fmt.find("z");
  f.temp = fmt.find("temperature");
  if (f.role == R::kCombined) {
    f.v1 = fmt.find("gyro_rad");
    f.v2 = fmt.find("accelerometer_m_s2");
    f.rel = fmt.find("accelerometer_timestamp_relative");
  } else if (f.role == R::kVehicleImu) {
    f.v1 = fmt.find("delta_angle");
    f.v2 = fmt.find("delta_velocity");
    f.dt1 = fmt.find("delta_angle_dt");
    f.dt2 = fmt.find("delta_velocity_dt");
  } else if (f.role == R::kMag && !choice_.mag_raw) {
    f.v1 = fmt.find("magnetometer_ga");
  }
  const bool xyz = f.x && f.y && f.z;
  if (f.role == R::kSkip) return slot.get();
  const bool ok =
      f.t &&
      (((f.role == R::kAccel || f.role == R::kGyro || (f.role == R::kMag && choice_.mag_raw)) &&
        xyz) ||
       (f.role == R::kCombined && f.v1 && f.v2 && f.v1->array >= 3 && f.v2->array >= 3) ||
       (f.role == R::kVehicleImu && f.v1 && f.v2 && f.dt1 && f.dt2 && f.v1->array >= 3 &&
        f.v2->array >= 3) ||
       (f.role == R::kMag && f.v1 && f.v1->array >= 3));
  if (!ok)
    throw InputError(
        fmt::format("{}: topic '{}' lacks the fields plumb reads from it "
                    "(timestamp, x/y/z or the arrays PX4 defines)",
                    reader_.path(), s.name));
  return slot.get();
}

bool SampleStream::take(const UlogData& d, const Fields& f, ImuSample& imu, MagSample& mag,
                        Got& got) {
  using R = Fields::Role;
  auto v3 = [&](const UlogField* a) {
    return Eigen::Vector3d(d.number(*a, 0), d.number(*a, 1), d.number(*a, 2));
  };
  switch (f.role) {
    case R::kSkip:
      return false;
    case R::kAccel:
    case R::kGyro: {
      ImuSample s;
      s.t_us = d.integer(*f.t);
      s.index = d.index;
      s.temp_c = f.temp ? d.number(*f.temp) : kNaN;
      const Eigen::Vector3d v(d.number(*f.x), d.number(*f.y), d.number(*f.z));
      (f.role == R::kAccel ? s.a : s.w) = v;
      const bool both = choice_.raw_accel && choice_.raw_gyro;
      if (!both) {
        imu = s;
        got = Got::kImu;
        return true;
      }
      if (pairer_.add(s, f.role == R::kAccel, imu)) {
        got = Got::kImu;
        return true;
      }
      return false;
    }
    case R::kCombined: {
      const double rel = f.rel ? d.number(*f.rel) : 0.0;
      if (rel == kRelativeInvalid) {
        ++invalid_accel_;
        return false;
      }
      imu.t_us = d.integer(*f.t);
      imu.w = v3(f.v1);
      imu.a = v3(f.v2);
      imu.temp_c = kNaN;
      imu.index = d.index;
      got = Got::kImu;
      return true;
    }
    case R::kVehicleImu: {
      const double dt_w = d.number(*f.dt1) * 1e-6, dt_a = d.number(*f.dt2) * 1e-6;
      if (!(dt_w > 0) || !(dt_a > 0)) {
        ++invalid_accel_;
        return false;
      }
      imu.t_us = d.integer(*f.t);
      imu.w = v3(f.v1) / dt_w;
      imu.a = v3(f.v2) / dt_a;
      imu.temp_c = kNaN;
      imu.index = d.index;
      got = Got::kImu;
      return true;
    }
    case R::kMag:
      mag.t_us = d.integer(*f.t);
      mag.m = choice_.mag_raw ? Eigen::Vector3d(d.number(*f.x), d.number(*f.y), d.number(*f.z))
                              : v3(f.v1);
      got = Got::kMag;
      return true;
  }
  return false;
}

SampleStream::Got SampleStream::next(ImuSample& imu, MagSample& mag) {
  UlogData d;
  Got got = Got::kEnd;
  while (reader_.next(d)) {
    const Fields* f = fields_of(d);
    if (take(d, *f, imu, mag, got)) return got;
  }
  pairer_.finish();
  return Got::kEnd;
}

std::vector<std::string> SampleStream::notes() const {
  std::vector<std::string> out;
  if (pairer_.unpaired() > 0)
    out.push_back(fmt::format(
        "{} sensor_accel/sensor_gyro samples had no partner of the same sample time and were "
        "left out",
        pairer_.unpaired()));
  if (invalid_accel_ > 0)
    out.push_back(
        fmt::format("{} IMU messages marked invalid (no accelerometer, or a zero "
                    "integration time) were left out",
                    invalid_accel_));
  return out;
}

}  // namespace plumb::io::ulog
