// A DataFlash log's message types counted (inspect), its parameters, and its IMU read whole
// (read_log).

#include "plumb/io/dataflash.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>

#include "io/dataflash/dataflash_samples.hpp"
#include "io/file_head.hpp"
#include "plumb/core/error.hpp"
#include "plumb/io/dataflash_reader.hpp"

namespace plumb::io {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Tally {
  std::size_t topic = 0;                    // into the topics list
  const DataflashFormat* format = nullptr;  // its first message's (kept by the reader)
  dataflash::Role role = dataflash::Role::kOther;
  std::uint64_t first = 0, last = 0;
  double tmin = kNaN, tmax = kNaN;
  bool timed = false;
};

// The firmware a MSG or VER message names ("ArduCopter V4.5.1 (...)").
std::string firmware_of(const DataflashMessage& m) {
  const std::string& n = m.format->name;
  const DataflashField* f = m.format->find(n == "VER" ? "FWS" : "Message");
  if ((n != "MSG" && n != "VER") || !f || f->numeric) return {};
  const std::string_view t = m.text(*f);
  return t.rfind("Ardu", 0) == 0 || n == "VER" ? std::string(t) : std::string();
}

// Every message type's messages counted; with `spans`, also their times and temperatures.
DataflashContents scan(const std::string& path, bool spans) {
  DataflashReader reader(path);
  dataflash::FieldCache cache;
  DataflashContents out;
  std::vector<Tally> tallies;
  std::map<std::pair<std::string, int>, std::size_t> index;  // (base, instance) -> tally
  std::map<std::string, double> params;
  bool time_ms = false, time_us = false;
  DataflashMessage m;
  while (reader.next(m)) {
    const dataflash::Fields& f = cache.of(m);
    const int inst = f.role == dataflash::Role::kOther ? 0 : f.instance(m);
    const auto key = std::pair{f.base, inst};
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, tallies.size()).first;
      tallies.push_back({out.topics.size(), m.format, f.role});
      DataflashTopic t;
      t.name = f.base;
      t.instance = inst;
      t.logged_as = m.format->name;
      t.stage = f.role == dataflash::Role::kOther ? AutopilotStage::kNotAutopilot
                                                  : AutopilotStage::kCorrected;
      out.topics.push_back(t);
    }
    Tally& tally = tallies[it->second];
    ++out.topics[tally.topic].messages;
    if (m.format->name == "PARM") {
      const DataflashField *name = m.format->find("Name"), *value = m.format->find("Value");
      if (name && value) params.emplace(std::string(m.text(*name)), m.number(*value));
    }
    if (!spans) continue;
    if (out.firmware.empty()) out.firmware = firmware_of(m);
    time_us = time_us || f.time_us;
    time_ms = time_ms || (!f.time_us && f.time_ms);
    std::uint64_t us = 0;
    if (f.time(m, us)) {
      if (!tally.timed || us < tally.first) tally.first = us;
      if (!tally.timed || us > tally.last) tally.last = us;
      tally.timed = true;
    }
    if (f.temp && f.role != dataflash::Role::kOther) {
      const double c = m.number(*f.temp);
      if (std::isfinite(c)) {
        tally.tmin = std::isnan(tally.tmin) ? c : std::min(tally.tmin, c);
        tally.tmax = std::isnan(tally.tmax) ? c : std::max(tally.tmax, c);
      }
    }
  }
  for (const Tally& t : tallies) {
    DataflashTopic& topic = out.topics[t.topic];
    topic.first_s = static_cast<double>(t.first) * 1e-6;
    topic.last_s = static_cast<double>(t.last) * 1e-6;
    if (topic.messages > 1 && t.last > t.first)
      topic.rate_hz =
          static_cast<double>(topic.messages - 1) * 1e6 / static_cast<double>(t.last - t.first);
    topic.temp_min_c = t.tmin;
    topic.temp_max_c = t.tmax;
    if (t.role != dataflash::Role::kOther)
      topic.units = dataflash::units_text(*t.format, t.role, false);
  }
  out.format = "ArduPilot DataFlash";
  if (time_us || time_ms)
    out.format += time_us && time_ms ? ", times in TimeUS and TimeMS"
                  : time_us          ? ", times in TimeUS"
                                     : ", times in TimeMS";
  out.parameters = params.size();
  out.unit_messages = reader.unit_messages();
  out.skipped = reader.skipped_summary();
  out.damage = reader.damage();
  return out;
}

}  // namespace

bool is_dataflash(const std::string& path) {
  // A message header (0xA3 0x95) and the FMT message's type, 128: a log opens with FMT.
  char head[3];
  return file_head(path, head, sizeof head) == std::string_view("\xA3\x95\x80", 3);
}

DataflashContents list_dataflash(const std::string& path) { return scan(path, true); }

namespace dataflash {
DataflashContents count_topics(const std::string& path) { return scan(path, false); }
}  // namespace dataflash

bool DataflashContents::has_sensor_data() const {
  return std::any_of(topics.begin(), topics.end(), [](const DataflashTopic& t) {
    return t.messages > 0 && t.stage != AutopilotStage::kNotAutopilot;
  });
}

std::map<std::string, double> dataflash_parameters(const std::string& path) {
  DataflashReader reader(path);
  std::map<std::string, double> out;
  DataflashMessage m;
  while (reader.next(m)) {
    if (m.format->name != "PARM") continue;
    const DataflashField *name = m.format->find("Name"), *value = m.format->find("Value");
    if (name && value) out.emplace(std::string(m.text(*name)), m.number(*value));
  }
  return out;
}

namespace {

// What a log read from a DataFlash file says about how it was read.
void describe(ImuLog& log, const dataflash::SampleStream& s, const DataflashContents& c) {
  const DataflashReader& r = s.reader();
  log.decisions.push_back(fmt::format("{}: {}", r.path(), c.format));
  for (const auto& d : s.choice().decisions) log.decisions.push_back(d);
  for (const auto& n : s.notes()) log.decisions.push_back(n);
  if (!r.skipped_summary().empty()) log.warnings.push_back(r.skipped_summary());
  if (!r.damage().empty()) log.warnings.push_back(r.damage());
}

// Appends one IMU sample; false (counted) when its time is not after the previous one's.
struct Appender {
  ImuLog& log;
  const dataflash::Choice& ch;
  std::uint64_t origin = 0, last = 0, out_of_order = 0;
  bool started = false, temps = true;

  void imu(const dataflash::ImuSample& s) {
    if (started && s.t_us <= last) {
      ++out_of_order;
      return;
    }
    if (!started) origin = s.t_us;
    started = true;
    last = s.t_us;
    log.t_s.push_back(static_cast<double>(s.t_us - origin) * 1e-6);
    const bool pair = ch.imu == dataflash::ImuKind::kPair;
    if (!pair || ch.acc) log.accel_raw.push_back(s.a);
    if (!pair || ch.gyr) log.gyro_raw.push_back(s.w);
    temps = temps && std::isfinite(s.temp_c);
    if (temps) log.temp_c.push_back(s.temp_c);
  }
};

}  // namespace

ImuLog read_dataflash(const std::string& path, const ReadOptions& options) {
  require_valid(options, "read options");
  const DataflashContents contents = dataflash::count_topics(path);
  dataflash::SampleStream stream(path, dataflash::choose(contents, options, path));
  const dataflash::Choice& ch = stream.choice();
  ImuLog log;
  log.source = path;
  log.imu_source = ch.imu_source;
  log.mag_source = ch.mag_source;
  Appender add{log, ch};
  for (const auto& t : contents.topics)
    if (t.stage != AutopilotStage::kNotAutopilot && t.instance == ch.imu_instance &&
        ch.imu_source.message.rfind(t.name, 0) == 0) {
      log.t_s.reserve(t.messages);
      log.accel_raw.reserve(t.messages);
      log.gyro_raw.reserve(t.messages);
      log.temp_c.reserve(t.messages);
      break;
    }
  dataflash::ImuSample imu;
  dataflash::MagSample mag;
  std::vector<std::uint64_t> mag_us;
  std::uint64_t mag_out_of_order = 0;
  for (;;) {
    const auto got = stream.next(imu, mag);
    if (got == dataflash::SampleStream::Got::kEnd) break;
    if (got == dataflash::SampleStream::Got::kImu) {
      add.imu(imu);
      continue;
    }
    if (!mag_us.empty() && mag.t_us <= mag_us.back()) {
      ++mag_out_of_order;
      continue;
    }
    mag_us.push_back(mag.t_us);
    log.mag_raw.push_back(mag.m);
  }
  if (!add.temps) log.temp_c.clear();
  if (!add.started && mag_us.empty())
    throw InputError(fmt::format(
        "{}: the {} messages hold no samples", path,
        ch.imu != dataflash::ImuKind::kNone ? ch.imu_source.message : ch.mag_source.message));
  std::uint64_t origin = add.origin;
  if (!add.started) origin = mag_us.front();
  for (auto t : mag_us)
    log.mag_t_s.push_back((static_cast<double>(t) - static_cast<double>(origin)) * 1e-6);
  describe(log, stream, contents);
  if (add.started)
    log.decisions.push_back(fmt::format("time: sample times, from {:.6f} s on the log's clock",
                                        static_cast<double>(origin) * 1e-6));
  if (add.out_of_order + mag_out_of_order > 0)
    log.warnings.push_back(
        fmt::format("{}: {} samples whose time was not after the previous one's were left out",
                    path, add.out_of_order + mag_out_of_order));
  if (ch.imu != dataflash::ImuKind::kNone && !add.temps)
    log.decisions.push_back(fmt::format("temperature: {} holds none", ch.imu_source.message));
  log.accel_units = options.accel_units.value_or(AccelUnits::kMetersPerSecond2);
  log.gyro_units = options.gyro_units.value_or(GyroUnits::kRadPerSecond);
  log.mag_units = options.mag_units.value_or(MagUnits::kGauss);
  if (log.t_s.size() > 1)
    log.rate_hz = static_cast<double>(log.t_s.size() - 1) / (log.t_s.back() - log.t_s.front());
  else if (log.mag_t_s.size() > 1)
    log.rate_hz =
        static_cast<double>(log.mag_t_s.size() - 1) / (log.mag_t_s.back() - log.mag_t_s.front());
  return log;
}

}  // namespace plumb::io
