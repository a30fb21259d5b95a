// A ULog's subscriptions counted (inspect), and its IMU read whole (read_log).

#include "plumb/io/ulog.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>

#include "io/file_head.hpp"
#include "io/ulog/ulog_samples.hpp"
#include "plumb/core/error.hpp"
#include "plumb/io/ulog_reader.hpp"

namespace plumb::io {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// PX4's sensor messages: the drivers publish sensor_accel, sensor_gyro and sensor_mag in the
// board frame before the calibration (offsets, scales, thermal correction, rotation);
// vehicle_imu (and sensor_combined made from it) and vehicle_magnetometer carry them after.
AutopilotStage stage_of(const std::string& name) {
  if (name == "sensor_accel" || name == "sensor_gyro" || name == "sensor_mag" ||
      name == "sensor_accel_fifo" || name == "sensor_gyro_fifo")
    return AutopilotStage::kRaw;
  if (name == "sensor_combined" || name == "vehicle_imu" || name == "vehicle_magnetometer" ||
      name == "vehicle_acceleration" || name == "vehicle_angular_velocity")
    return AutopilotStage::kCorrected;
  return AutopilotStage::kNotAutopilot;
}

struct Tally {
  std::uint64_t n = 0, first = 0, last = 0;
  double tmin = kNaN, tmax = kNaN;
  const UlogField *temp = nullptr, *device = nullptr, *stamp = nullptr;
  bool looked = false;
};

}  // namespace

bool is_ulog(const std::string& path) {
  char head[7];
  return file_head(path, head, sizeof head) == std::string_view("ULog\x01\x12\x35", 7);
}

namespace {

// Every subscription's messages counted; with `spans`, also their times and temperatures
// (inspect), without only the counts and device ids the choice of messages needs.
UlogContents scan(const std::string& path, bool spans) {
  UlogReader reader(path);
  std::vector<Tally> tallies;  // by msg_id
  std::vector<UlogTopic> topics;
  std::vector<std::uint16_t> order;
  UlogData d;
  while (reader.next(d)) {
    const UlogSubscription& s = *d.subscription;
    if (tallies.size() <= s.msg_id) {
      tallies.resize(s.msg_id + 1u);
      topics.resize(s.msg_id + 1u);
    }
    Tally& t = tallies[s.msg_id];
    UlogTopic& topic = topics[s.msg_id];
    if (!t.looked || topic.name != s.name || topic.instance != s.multi_id) {
      if (!t.looked) order.push_back(s.msg_id);
      t = Tally{};
      t.looked = true;
      t.temp = s.format->find("temperature");
      t.stamp = s.format->find("timestamp");
      t.device = s.format->find("device_id");
      if (!t.device) t.device = s.format->find("accel_device_id");
      topic.name = s.name;
      topic.instance = s.multi_id;
      topic.stage = stage_of(s.name);
      topic.device_id = t.device ? static_cast<std::uint32_t>(d.integer(*t.device)) : 0;
    }
    ++t.n;
    if (!spans) continue;
    const std::uint64_t ts = t.stamp ? d.integer(*t.stamp) : 0;
    if (t.n == 1 || ts < t.first) t.first = ts;
    if (t.n == 1 || ts > t.last) t.last = ts;
    if (t.temp) {
      const double c = d.number(*t.temp);
      if (std::isfinite(c)) {
        t.tmin = std::isnan(t.tmin) ? c : std::min(t.tmin, c);
        t.tmax = std::isnan(t.tmax) ? c : std::max(t.tmax, c);
      }
    }
  }
  UlogContents out;
  out.format = fmt::format("ULog version {}", reader.version());
  if (!reader.appended_offsets().empty())
    out.format += fmt::format(", data appended at {} points", reader.appended_offsets().size());
  for (auto id : order) {
    UlogTopic t = topics[id];
    const Tally& c = tallies[id];
    t.messages = c.n;
    t.first_s = static_cast<double>(c.first) * 1e-6;
    t.last_s = static_cast<double>(c.last) * 1e-6;
    if (c.n > 1 && c.last > c.first)
      t.rate_hz = static_cast<double>(c.n - 1) * 1e6 / static_cast<double>(c.last - c.first);
    t.temp_min_c = c.tmin;
    t.temp_max_c = c.tmax;
    out.topics.push_back(t);
  }
  // Subscriptions without a message are listed too.
  for (const auto& [id, s] : reader.subscriptions())
    if (id >= tallies.size() || !tallies[id].looked) {
      UlogTopic t{s.name, s.multi_id};
      t.stage = stage_of(s.name);
      t.temp_min_c = t.temp_max_c = kNaN;
      out.topics.push_back(t);
    }
  out.info = reader.info();
  out.parameters = reader.parameters().size();
  out.default_parameters = reader.default_parameters().size();
  out.logged_strings = reader.logged_strings();
  out.tagged_strings = reader.tagged_strings();
  out.dropouts = reader.dropouts();
  out.dropout_ms = reader.dropout_ms();
  out.cut_at_append = reader.cut_at_append();
  out.damage = reader.damage();
  return out;
}

}  // namespace

std::map<std::string, double> ulog_parameters(const std::string& path) {
  const UlogReader reader(path);
  std::map<std::string, double> out;
  for (const auto& [name, p] : reader.parameters()) out[name] = p.value;
  return out;
}

UlogContents list_ulog(const std::string& path) { return scan(path, true); }

namespace ulog {
UlogContents count_topics(const std::string& path) { return scan(path, false); }
}  // namespace ulog

bool UlogContents::has_sensor_data() const {
  return std::any_of(topics.begin(), topics.end(), [](const UlogTopic& t) {
    return t.messages > 0 && t.stage != AutopilotStage::kNotAutopilot;
  });
}

namespace {

// What a log read from a ULog says about how it was read.
void describe(ImuLog& log, const ulog::SampleStream& s, const UlogContents& c) {
  const UlogReader& r = s.reader();
  const auto sys = r.info().find("sys_name");
  log.decisions.push_back(fmt::format("{}: {}{}", r.path(), c.format,
                                      sys == r.info().end() ? "" : " from " + sys->second));
  for (const auto& d : s.choice().decisions) log.decisions.push_back(d);
  for (const auto& n : s.notes()) log.decisions.push_back(n);
  if (c.dropouts > 0)
    log.warnings.push_back(fmt::format("{}: the logger dropped data {} times ({} ms in all)",
                                       r.path(), c.dropouts, c.dropout_ms));
  if (!r.damage().empty()) log.warnings.push_back(r.damage());
}

}  // namespace

ImuLog read_ulog(const std::string& path, const ReadOptions& options) {
  require_valid(options, "read options");
  const UlogContents contents = scan(path, false);
  ulog::SampleStream stream(path, ulog::choose(contents, options, path));
  const ulog::Choice& ch = stream.choice();
  ImuLog log;
  log.source = path;
  log.imu_source = ch.imu_source;
  log.mag_source = ch.mag_source;
  ulog::ImuSample imu;
  ulog::MagSample mag;
  std::uint64_t origin = 0, last = 0, mag_last = 0, out_of_order = 0;
  bool started = false, mag_started = false, temps = true;
  std::vector<std::uint64_t> mag_us;
  // Room for the chosen topic's messages, from the count (a raw pair holds at most as many).
  for (const auto& t : contents.topics)
    if (t.stage != AutopilotStage::kNotAutopilot && t.instance == ch.imu_instance &&
        ch.imu_source.message.rfind(t.name, 0) == 0) {
      log.t_s.reserve(t.messages);
      log.accel_raw.reserve(t.messages);
      log.gyro_raw.reserve(t.messages);
      log.temp_c.reserve(t.messages);
      break;
    }
  for (;;) {
    const auto got = stream.next(imu, mag);
    if (got == ulog::SampleStream::Got::kEnd) break;
    if (got == ulog::SampleStream::Got::kMag) {
      if (mag_started && mag.t_us <= mag_last) {
        ++out_of_order;
        continue;
      }
      mag_started = true;
      mag_last = mag.t_us;
      mag_us.push_back(mag.t_us);
      log.mag_raw.push_back(mag.m);
      continue;
    }
    if (started && imu.t_us <= last) {
      ++out_of_order;
      continue;
    }
    if (!started) origin = imu.t_us;
    started = true;
    last = imu.t_us;
    log.t_s.push_back(static_cast<double>(imu.t_us - origin) * 1e-6);
    if (ch.imu != ulog::ImuKind::kRaw || ch.raw_accel) log.accel_raw.push_back(imu.a);
    if (ch.imu != ulog::ImuKind::kRaw || ch.raw_gyro) log.gyro_raw.push_back(imu.w);
    temps = temps && std::isfinite(imu.temp_c);
    if (temps) log.temp_c.push_back(imu.temp_c);
  }
  if (!temps) log.temp_c.clear();
  if (!started && mag_us.empty())
    throw InputError(fmt::format(
        "{}: the {} topic holds no messages", path,
        ch.imu != ulog::ImuKind::kNone ? ch.imu_source.message : ch.mag_source.message));
  if (!started && !mag_us.empty()) origin = mag_us.front();
  for (auto t : mag_us)
    log.mag_t_s.push_back((static_cast<double>(t) - static_cast<double>(origin)) * 1e-6);
  describe(log, stream, contents);
  if (started)
    log.decisions.push_back(fmt::format("time: sample times, from {:.6f} s on the log's clock",
                                        static_cast<double>(origin) * 1e-6));
  if (out_of_order > 0)
    log.warnings.push_back(
        fmt::format("{}: {} samples whose time was not after the previous one's were left out",
                    path, out_of_order));
  log.accel_units = AccelUnits::kMetersPerSecond2;
  log.gyro_units = GyroUnits::kRadPerSecond;
  log.mag_units = MagUnits::kGauss;
  if (options.accel_units) log.accel_units = options.accel_units;
  if (options.gyro_units) log.gyro_units = options.gyro_units;
  if (options.mag_units) log.mag_units = options.mag_units;
  if (log.t_s.size() > 1)
    log.rate_hz = static_cast<double>(log.t_s.size() - 1) / (log.t_s.back() - log.t_s.front());
  else if (log.mag_t_s.size() > 1)
    log.rate_hz =
        static_cast<double>(log.mag_t_s.size() - 1) / (log.mag_t_s.back() - log.mag_t_s.front());
  return log;
}

}  // namespace plumb::io
