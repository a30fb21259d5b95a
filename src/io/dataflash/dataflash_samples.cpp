// Which of a DataFlash log's messages carry the IMU, and their samples (see docs/drone_logs.md
// for why every one of them stands after ArduPilot's calibration).

#include "io/dataflash/dataflash_samples.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "io/autopilot_topics.hpp"
#include "plumb/core/error.hpp"

namespace plumb::io::dataflash {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// "IMU2" -> {"IMU", 1}; "ACC1" -> {"ACC", 0}; "IMU" -> {"IMU", 0}. Older logs number the
// instances in the name: IMU, IMU2, IMU3 and MAG, MAG2, MAG3 from 1; ACC1..3 and GYR1..3.
Role role_of(const std::string& name, std::string& base, int& instance) {
  base = name;
  instance = 0;
  for (const auto& [prefix, role] : {std::pair{"IMU", Role::kImu}, std::pair{"ACC", Role::kAcc},
                                     std::pair{"GYR", Role::kGyr}, std::pair{"MAG", Role::kMag}}) {
    const std::string p = prefix;
    if (name.rfind(p, 0) != 0) continue;
    if (name.size() == p.size()) {
      base = p;
      return role;
    }
    if (name.size() != p.size() + 1 || name.back() < '1' || name.back() > '9') continue;
    base = p;
    // ACC1 and GYR1 are the first instance; IMU2 and MAG2 the second.
    instance = name.back() - '1';
    return role;
  }
  return Role::kOther;
}

// The magnetometer field's factor to gauss: FMTU's multiplier where it states the unit as
// Gauss, else the milligauss ArduPilot has always logged.
double to_gauss(const DataflashField& f) {
  if (f.unit == "Gauss" && std::isfinite(f.multiplier))
    return f.multiplier == 0.0 ? 1.0 : f.multiplier;
  return 1e-3;
}

using autopilot::count;
using autopilot::densest;
using autopilot::find;
using autopilot::Named;
using autopilot::topic_list;

// "IMU:1" -> {IMU, 1}; "ACC" -> {ACC, -1}.
Named parse_named(const std::string& text, const std::string& path) {
  return autopilot::parse_named(text, path, "message", "a number");
}

void set_source(AutopilotSource& s, std::string message) {
  s.message = std::move(message);
  s.stage = AutopilotStage::kCorrected;
  s.device_id = 0;
}

void choose_named_imu(Choice& ch, const DataflashContents& c, const Named& n,
                      const std::string& path, const std::string& asked) {
  if (n.name != "IMU" && n.name != "ACC" && n.name != "GYR")
    throw InputError(fmt::format(
        "{}: message '{}' is not one plumb reads the IMU from (IMU, ACC, GYR; an instance as "
        "':1')",
        path, asked));
  const DataflashTopic* t = find(c, n.name, n.instance < 0 ? 0 : n.instance);
  if (!t && n.instance < 0) t = find(c, n.name, -1);
  if (!t)
    throw InputError(
        fmt::format("{}: no message '{}'; its sensor messages: {}", path, asked, topic_list(c)));
  ch.imu_instance = t->instance;
  if (n.name == "IMU") {
    ch.imu = ImuKind::kImu;
    set_source(ch.imu_source, fmt::format("IMU:{}", t->instance));
  } else {
    ch.imu = ImuKind::kPair;
    ch.acc = n.name == "ACC" || find(c, "ACC", t->instance);
    ch.gyr = n.name == "GYR" || find(c, "GYR", t->instance);
    set_source(ch.imu_source, ch.acc && ch.gyr ? fmt::format("ACC:{0} + GYR:{0}", t->instance)
                                               : fmt::format("{}:{}", n.name, t->instance));
  }
  ch.decisions.push_back(
      fmt::format("IMU: {} as asked ({} messages)", ch.imu_source.message, t->messages));
}

// ACC/GYR when they are at least as dense as IMU: they are the samples before ArduPilot's
// low-pass filter, at the sensor's rate.
void choose_default_imu(Choice& ch, const DataflashContents& c) {
  std::uint64_t n_pair = 0, n_imu = 0;
  const int pair = densest(c, "ACC", n_pair, "GYR");
  const int imu = densest(c, "IMU", n_imu);
  if (pair >= 0 && n_pair > 0 && n_pair >= n_imu) {
    ch.imu = ImuKind::kPair;
    ch.imu_instance = pair;
    ch.acc = ch.gyr = true;
    set_source(ch.imu_source, fmt::format("ACC:{0} + GYR:{0}", pair));
  } else if (imu >= 0 && n_imu > 0) {
    ch.imu = ImuKind::kImu;
    ch.imu_instance = imu;
    set_source(ch.imu_source, fmt::format("IMU:{}", imu));
  } else {
    return;
  }
  std::string why = fmt::format("IMU: {} ({} messages, the densest", ch.imu_source.message,
                                ch.imu == ImuKind::kPair ? n_pair : n_imu);
  if (ch.imu == ImuKind::kImu && n_pair > 0)
    why += fmt::format("; the ACC/GYR pairs hold {}: name them with --topic ACC:N", n_pair);
  ch.decisions.push_back(why + ")");
}

void choose_mag(Choice& ch, const DataflashContents& c, const ReadOptions& o,
                const std::string& path) {
  std::uint64_t n = 0;
  int inst = densest(c, "MAG", n);
  if (!o.mag_topic.empty()) {
    const Named named = parse_named(o.mag_topic, path);
    const DataflashTopic* t = named.name == "MAG" ? find(c, "MAG", named.instance) : nullptr;
    if (named.name != "MAG")
      throw InputError(
          fmt::format("{}: magnetometer message '{}' is not MAG (MAG:N)", path, o.mag_topic));
    if (!t)
      throw InputError(fmt::format("{}: no message '{}'; its sensor messages: {}", path,
                                   o.mag_topic, topic_list(c)));
    inst = t->instance;
    n = t->messages;
  }
  if (n == 0) return;
  ch.mag = true;
  ch.mag_instance = inst;
  set_source(ch.mag_source, fmt::format("MAG:{}", inst));
  ch.decisions.push_back(
      fmt::format("magnetometer: {} ({} messages, {}; milligauss as ArduPilot "
                  "logs it, read as gauss)",
                  ch.mag_source.message, n, o.mag_topic.empty() ? "the densest" : "as asked"));
}

}  // namespace

int Fields::instance(const DataflashMessage& m) const {
  if (!inst) return name_instance;
  const double v = m.number(*inst);
  return v >= 0 && v < 256 ? static_cast<int>(v) : -1;  // -1: no instance plumb reads
}

bool Fields::time(const DataflashMessage& m, std::uint64_t& us) const {
  if (sample_us) {
    us = m.integer(*sample_us);
    if (us != 0) return true;
  }
  if (time_us) {
    us = m.integer(*time_us);
    return true;
  }
  if (time_ms) {
    us = m.integer(*time_ms) * 1000;
    return true;
  }
  return false;
}

const Fields& FieldCache::of(const DataflashMessage& m) {
  auto& slot = by_type_[m.format->type];
  if (slot && slot->format == m.format) return *slot;
  slot = std::make_unique<Fields>();
  Fields& f = *slot;
  const DataflashFormat& fmt = *m.format;
  f.format = &fmt;
  f.role = role_of(fmt.name, f.base, f.name_instance);
  f.inst = fmt.find("I");
  if (f.role == Role::kOther) f.inst = nullptr;
  f.time_us = fmt.find("TimeUS");
  f.time_ms = fmt.find("TimeMS");
  f.sample_us = fmt.find("SampleUS");
  f.temp = fmt.find("T");
  if (!f.temp) f.temp = fmt.find("Temp");
  for (int k = 0; k < 3; ++k) {
    const char axis = static_cast<char>('X' + k);
    f.acc[k] = fmt.find(std::string("Acc") + axis);
    f.gyr[k] = fmt.find(std::string("Gyr") + axis);
    f.mag[k] = fmt.find(std::string("Mag") + axis);
  }
  // A time stored as something other than an unsigned integer is no time plumb can use.
  for (auto* t : {&f.time_us, &f.time_ms, &f.sample_us})
    if (*t && std::string_view("BHIQiq").find((*t)->code) == std::string_view::npos) *t = nullptr;
  return f;
}

Choice choose(const DataflashContents& c, const ReadOptions& o, const std::string& path) {
  Choice ch;
  if (!o.topic.empty())
    choose_named_imu(ch, c, parse_named(o.topic, path), path, o.topic);
  else
    choose_default_imu(ch, c);
  choose_mag(ch, c, o, path);
  if (ch.imu == ImuKind::kNone && !ch.mag)
    throw InputError(fmt::format(
        "{}: no IMU or magnetometer messages (IMU, ACC, GYR, MAG); its sensor messages: {}", path,
        topic_list(c)));
  if (ch.imu != ImuKind::kNone)
    ch.decisions.push_back(fmt::format("IMU readings {}", to_string(ch.imu_source.stage)));
  return ch;
}

SampleStream::SampleStream(const std::string& path, Choice choice)
    : reader_(path), choice_(std::move(choice)) {}

std::string units_text(const DataflashFormat& f, Role role, bool with_temp) {
  std::vector<std::string> parts;
  auto add = [&](const char* name) {
    const DataflashField* x = f.find(name);
    if (!x || x->unit.empty()) return;
    const double m = x->multiplier;
    parts.push_back(std::isfinite(m) && m != 0 && m != 1
                        ? fmt::format("{} {} x {:g}", x->name, x->unit, m)
                        : fmt::format("{} {}", x->name, x->unit));
  };
  if (role == Role::kImu || role == Role::kGyr) add("GyrX");
  if (role == Role::kImu || role == Role::kAcc) add("AccX");
  if (role == Role::kMag) add("MagX");
  if (with_temp) {
    add("T");
    add("Temp");
  }
  return fmt::format("{}", fmt::join(parts, ", "));
}

bool SampleStream::take(const DataflashMessage& m, const Fields& f, ImuSample& imu, MagSample& mag,
                        Got& got) {
  if (f.role == Role::kOther) return false;
  const int inst = f.instance(m);
  const bool imu_msg = f.role == Role::kImu && choice_.imu == ImuKind::kImu;
  const bool pair_msg = choice_.imu == ImuKind::kPair && ((f.role == Role::kAcc && choice_.acc) ||
                                                          (f.role == Role::kGyr && choice_.gyr));
  const bool mag_msg = f.role == Role::kMag && choice_.mag && inst == choice_.mag_instance;
  if (!mag_msg && (!(imu_msg || pair_msg) || inst != choice_.imu_instance)) return false;
  if (std::find(read_.begin(), read_.end(), std::pair{f.format, f.role}) == read_.end())
    note_units(f);
  std::uint64_t t = 0;
  if (!f.time(m, t)) {
    ++untimed_;
    return false;
  }
  auto v3 = [&](const std::array<const DataflashField*, 3>& x, double k) {
    return Eigen::Vector3d(x[0] ? m.number(*x[0]) * k : kNaN, x[1] ? m.number(*x[1]) * k : kNaN,
                           x[2] ? m.number(*x[2]) * k : kNaN);
  };
  if (mag_msg) {
    mag.t_us = t;
    mag.m = v3(f.mag, f.mag[0] ? to_gauss(*f.mag[0]) : 1e-3);
    got = Got::kMag;
    return true;
  }
  ImuSample s;
  s.t_us = t;
  s.index = m.index;
  s.temp_c = f.temp ? m.number(*f.temp) : kNaN;
  if (f.role == Role::kImu) {
    s.a = v3(f.acc, 1.0);
    s.w = v3(f.gyr, 1.0);
    imu = s;
    got = Got::kImu;
    return true;
  }
  (f.role == Role::kAcc ? s.a : s.w) = v3(f.role == Role::kAcc ? f.acc : f.gyr, 1.0);
  if (!(choice_.acc && choice_.gyr)) {
    imu = s;
    got = Got::kImu;
    return true;
  }
  if (!pairer_.add(s, f.role == Role::kAcc, imu)) return false;
  got = Got::kImu;
  return true;
}

SampleStream::Got SampleStream::next(ImuSample& imu, MagSample& mag) {
  DataflashMessage m;
  Got got = Got::kEnd;
  while (reader_.next(m))
    if (take(m, cache_.of(m), imu, mag, got)) return got;
  pairer_.finish();
  return Got::kEnd;
}

std::vector<std::string> SampleStream::notes() const {
  std::vector<std::string> out;
  for (const auto& [format, role] : read_) {
    const std::string u = units_text(*format, role, true);
    if (!u.empty()) out.push_back(fmt::format("{} units (FMTU): {}", format->name, u));
  }
  if (pairer_.unpaired() > 0)
    out.push_back(
        fmt::format("{} ACC/GYR samples had no partner of the same sample time and were left out",
                    pairer_.unpaired()));
  if (untimed_ > 0)
    out.push_back(
        fmt::format("{} sensor messages without a TimeUS or TimeMS were left out", untimed_));
  return out;
}

}  // namespace plumb::io::dataflash
