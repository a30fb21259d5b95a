// plumb inspect: what plumb reads in a log, and the still intervals it finds.

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "plumb/detect/poses.hpp"
#include "plumb/io/bag.hpp"
#include "plumb/io/dataflash.hpp"
#include "plumb/io/ulog.hpp"

namespace plumb::cli {
namespace {

struct InspectArgs {
  LogArgs log;
  detect::PoseDetectionOptions detection;
};

// A bag's topics: name, type, messages, rate and receive-time span.
void print_topics(const io::BagContents& c) {
  fmt::print("bag: {}\n", c.format);
  fmt::print("  {:<40} {:<36} {:>9} {:>10} {:>22}\n", "topic", "type", "messages", "rate [Hz]",
             "time span [s]");
  for (const auto& t : c.topics)
    fmt::print(
        "  {:<40} {:<36} {:>9} {:>10.2f} {:>22}\n", t.name, t.type, t.messages, t.rate_hz,
        t.messages == 0 ? std::string("-") : fmt::format("{:.3f} - {:.3f}", t.first_s, t.last_s));
  if (!c.damage.empty()) fmt::print("  warning: {}\n", c.damage);
}

std::string temp_range(const io::UlogTopic& t) {
  if (std::isnan(t.temp_min_c)) return "-";
  return fmt::format("{:.1f} - {:.1f}", t.temp_min_c, t.temp_max_c);
}

// A ULog's sensor subscriptions (and how many others): instance, device id, messages, rate,
// time span, temperature range and the stage against PX4's calibration.
void print_ulog(const io::UlogContents& c) {
  fmt::print("ulog: {}\n", c.format);
  for (const char* key : {"sys_name", "ver_hw", "ver_sw_release", "sys_uuid"})
    if (auto it = c.info.find(key); it != c.info.end()) fmt::print("  {}: {}\n", key, it->second);
  fmt::print("  {:<22} {:>4} {:>10} {:>9} {:>10} {:>22} {:>14}  {}\n", "message", "inst",
             "device id", "messages", "rate [Hz]", "time span [s]", "temp [degC]",
             "against PX4's calibration");
  std::size_t others = 0;
  for (const auto& t : c.topics) {
    if (t.stage == io::AutopilotStage::kNotAutopilot) {
      ++others;
      continue;
    }
    fmt::print(
        "  {:<22} {:>4} {:>10} {:>9} {:>10.2f} {:>22} {:>14}  {}\n", t.name, t.instance,
        t.device_id == 0 ? std::string("-") : fmt::format("{}", t.device_id), t.messages, t.rate_hz,
        t.messages == 0 ? std::string("-") : fmt::format("{:.3f} - {:.3f}", t.first_s, t.last_s),
        temp_range(t), t.stage == io::AutopilotStage::kRaw ? "before" : "after");
  }
  fmt::print(
      "  {} other subscriptions; {} parameters ({} defaults), {} logged strings ({} "
      "tagged), {} dropouts ({} ms)\n",
      others, c.parameters, c.default_parameters, c.logged_strings + c.tagged_strings,
      c.tagged_strings, c.dropouts, c.dropout_ms);
  if (!c.damage.empty()) fmt::print("  warning: {}\n", c.damage);
}

std::string temp_range(const io::DataflashTopic& t) {
  if (std::isnan(t.temp_min_c)) return "-";
  return fmt::format("{:.1f} - {:.1f}", t.temp_min_c, t.temp_max_c);
}

// A DataFlash log's sensor messages (and how many other types): instance, the name logged,
// messages, rate, time span, temperature range, units and the stage against ArduPilot's
// calibration.
void print_dataflash(const io::DataflashContents& c) {
  fmt::print("dataflash: {}\n", c.format);
  if (!c.firmware.empty()) fmt::print("  firmware: {}\n", c.firmware);
  fmt::print("  {:<8} {:>4} {:>9} {:>10} {:>10} {:>22} {:>14}  {:<28} {}\n", "message", "inst",
             "logged as", "messages", "rate [Hz]", "time span [s]", "temp [degC]", "units (FMTU)",
             "against ArduPilot's calibration");
  std::size_t others = 0;
  for (const auto& t : c.topics) {
    if (t.stage == io::AutopilotStage::kNotAutopilot) {
      ++others;
      continue;
    }
    fmt::print("  {:<8} {:>4} {:>9} {:>10} {:>10.2f} {:>22} {:>14}  {:<28} {}\n", t.name,
               t.instance, t.logged_as, t.messages, t.rate_hz,
               fmt::format("{:.3f} - {:.3f}", t.first_s, t.last_s), temp_range(t),
               t.units.empty() ? "-" : t.units,
               t.stage == io::AutopilotStage::kRaw ? "before" : "after");
  }
  fmt::print("  {} other message types; {} parameters; {} FMTU messages\n", others, c.parameters,
             c.unit_messages);
  if (!c.skipped.empty()) fmt::print("  warning: {}\n", c.skipped);
  if (!c.damage.empty()) fmt::print("  warning: {}\n", c.damage);
}

void run(const InspectArgs& args) {
  check_files(args.log.inputs(), {});
  if (!args.log.is_split() && io::is_ulog(args.log.log)) {
    const io::UlogContents contents = io::list_ulog(args.log.log);
    print_ulog(contents);
    if (!contents.has_sensor_data()) {
      fmt::print("no IMU or magnetometer messages: nothing more to read\n");
      return;
    }
  } else if (!args.log.is_split() && io::is_dataflash(args.log.log)) {
    const io::DataflashContents contents = io::list_dataflash(args.log.log);
    print_dataflash(contents);
    if (!contents.has_sensor_data()) {
      fmt::print("no IMU, ACC, GYR or MAG messages: nothing more to read\n");
      return;
    }
  } else if (!args.log.is_split() && io::is_bag(args.log.log)) {
    const io::BagContents contents = io::list_bag_topics(args.log.log);
    print_topics(contents);
    if (!contents.has_sensor_data()) {
      fmt::print("no sensor_msgs/Imu or MagneticField messages: nothing more to read\n");
      return;
    }
  }
  const io::ImuLog log = args.log.read_log();
  fmt::print("log: {}\n", log.source);
  for (const auto& d : log.decisions) fmt::print("  {}\n", d);
  for (const auto& w : log.warnings) fmt::print("  warning: {}\n", w);
  if (log.imu_source.stage != io::AutopilotStage::kNotAutopilot)
    fmt::print("IMU read from {}: {}\n", log.imu_source.message, to_string(log.imu_source.stage));
  if (log.mag_source.stage != io::AutopilotStage::kNotAutopilot)
    fmt::print("magnetometer read from {}: {}\n", log.mag_source.message,
               to_string(log.mag_source.stage));
  fmt::print("samples: {}, {:.3f} - {:.3f} s ({:.1f} s), {:.2f} Hz{}\n", log.size(),
             log.t_s.empty() ? 0.0 : log.t_s.front(), log.t_s.empty() ? 0.0 : log.t_s.back(),
             log.duration_s(), log.rate_hz, log.timestamps_synthesised ? " (from the rate)" : "");
  fmt::print("sensors: {}{}{}{}\n", log.has_accel() ? "accelerometer " : "",
             log.has_gyro() ? "gyroscope " : "", log.has_mag() ? "magnetometer " : "",
             log.has_temp() ? "temperature" : "");
  if (!log.has_accel() && !log.has_gyro()) return;
  const detect::PoseDetection found = detect::detect_poses(log, args.detection);
  const auto& start = found.still_start;
  const bool quiet = start.rule == detect::StillRule::kQuietestWindows;
  fmt::print("still rule: {}\n", start.description);
  fmt::print("{}: {:.2f} - {:.2f} s ({:.1f} s); variance norm accel {:.4g}{}\n",
             quiet ? "first still interval" : "still start", log.t_s[start.range.begin],
             log.t_s[start.range.end - 1],
             log.t_s[start.range.end - 1] - log.t_s[start.range.begin], start.accel_variance,
             log.has_gyro() ? fmt::format(", gyro {:.4g}", start.gyro_variance) : "");
  const auto& poses = found.poses;
  fmt::print("still intervals at {:g} x the {}: {}\n", args.detection.threshold_factor,
             quiet ? "quiet level" : "still start's variance", poses.size());
  fmt::print("  {:>4}  {:>9}  {:>9}  {:>7}  {:>34}  {:>30}\n", "#", "start [s]", "end [s]",
             "dur [s]", "accel mean", "accel std");
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const auto& p = poses[i];
    const Eigen::Vector3d sd = p.accel_cov_raw.diagonal().cwiseSqrt();
    fmt::print(
        "  {:>4}  {:>9.2f}  {:>9.2f}  {:>7.2f}  {:>10.5g} {:>10.5g} {:>10.5g}    {:>8.4g} "
        "{:>8.4g} {:>8.4g}\n",
        i + 1, p.t_begin_s, p.t_end_s, p.duration_s(), p.accel_mean_raw[0], p.accel_mean_raw[1],
        p.accel_mean_raw[2], sd[0], sd[1], sd[2]);
  }
  if (found.turns.empty()) return;
  std::vector<std::string> spans;
  for (const auto& r : found.turns)
    spans.push_back(fmt::format("{:.2f} - {:.2f} s", log.t_s[r.begin], log.t_s[r.end - 1]));
  fmt::print("cut at turns: {} stretch{} of still intervals turned: {}\n", found.turns.size(),
             found.turns.size() == 1 ? "" : "es", fmt::join(spans, ", "));
}

}  // namespace

void add_inspect(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  auto* sub = app.add_subcommand("inspect", "Show how a log is read and its still intervals");
  args->log.add_to(*sub);
  add_detection_flags(*sub, args->detection);
  sub->callback([args] { run(*args); });
}

}  // namespace plumb::cli
