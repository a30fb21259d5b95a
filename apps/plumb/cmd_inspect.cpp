// plumb inspect: what plumb reads in a log, and the still intervals it finds.

#include <fmt/format.h>

#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "plumb/detect/static_detector.hpp"
#include "plumb/detect/still_pose.hpp"

namespace plumb::cli {
namespace {

struct InspectArgs {
  LogArgs log;
  double threshold = 6.0;
  double window_s = 1.0;
  double min_pose_s = 1.0;
  double min_still_start_s = 5.0;
};

void run(const InspectArgs& args) {
  const io::ImuLog log = args.log.read();
  fmt::print("log: {}\n", log.source);
  for (const auto& d : log.decisions) fmt::print("  {}\n", d);
  for (const auto& w : log.warnings) fmt::print("  warning: {}\n", w);
  fmt::print("samples: {}, {:.3f} - {:.3f} s ({:.1f} s), {:.2f} Hz{}\n", log.size(),
             log.t_s.empty() ? 0.0 : log.t_s.front(), log.t_s.empty() ? 0.0 : log.t_s.back(),
             log.duration_s(), log.rate_hz, log.timestamps_synthesised ? " (from the rate)" : "");
  fmt::print("sensors: {}{}{}{}\n", log.has_accel() ? "accelerometer " : "",
             log.has_gyro() ? "gyroscope " : "", log.has_mag() ? "magnetometer " : "",
             log.has_temp() ? "temperature" : "");
  if (!log.has_accel() && !log.has_gyro()) return;
  detect::StaticDetectorOptions o;
  o.window_s = args.window_s;
  o.min_pose_s = args.min_pose_s;
  o.min_still_start_s = args.min_still_start_s;
  detect::StaticDetector det(log, o);
  const auto start = det.still_start();
  fmt::print("still start: {:.2f} - {:.2f} s ({:.1f} s); variance norm accel {:.4g}{}\n",
             log.t_s[start.range.begin], log.t_s[start.range.end - 1],
             log.t_s[start.range.end - 1] - log.t_s[start.range.begin], start.accel_variance,
             log.has_gyro() ? fmt::format(", gyro {:.4g}", start.gyro_variance) : "");
  const auto poses = detect::summarize_poses(log, det.intervals(start, args.threshold), 2.0);
  fmt::print("still intervals at {:g} x the still start's variance: {}\n", args.threshold,
             poses.size());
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
}

}  // namespace

void add_inspect(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  auto* sub = app.add_subcommand("inspect", "Show how a log is read and its still intervals");
  args->log.add_to(*sub);
  sub->add_option("--threshold", args->threshold, "Still threshold, x the still start's variance")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--window", args->window_s, "Variance window [s]")->capture_default_str();
  sub->add_option("--min-pose", args->min_pose_s, "Shortest still pose kept [s]")
      ->capture_default_str();
  sub->add_option("--min-still-start", args->min_still_start_s, "Shortest still start [s]")
      ->capture_default_str();
  sub->callback([args] { run(*args); });
}

}  // namespace plumb::cli
