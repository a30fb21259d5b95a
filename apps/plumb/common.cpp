#include "common.hpp"

#include <fmt/format.h>

#include <cstdio>

#include "plumb/core/error.hpp"

namespace plumb::cli {

void LogArgs::add_to(CLI::App& app, bool positional_required) {
  auto* opt = app.add_option("log", log, "Log file with all columns (CSV or whitespace text)");
  if (positional_required) opt->required();
  app.add_option("--accel", accel, "Accelerometer file (imu_tk style 't x y z'), instead of LOG");
  app.add_option("--gyro", gyro, "Gyroscope file (imu_tk style 't x y z'), instead of LOG");
  app.add_option("--mag", mag, "Magnetometer file, with its own timestamps or rate");
  app.add_option("--columns", columns,
                 "Column roles in file order, e.g. t,ax,ay,az,gx,gy,gz (- skips a column)");
  app.add_option("--rate", rate_hz, "Sampling rate [Hz] when the log has no timestamps")
      ->check(CLI::PositiveNumber);
  app.add_option("--time-units", time_units, "Timestamp units: s, ms, us, ns (default: detect)")
      ->check(CLI::IsMember({"s", "ms", "us", "ns"}));
  app.add_option("--acc-units", acc_units,
                 "Accelerometer units: g, m/s^2, counts (default: detect)");
  app.add_option("--gyro-units", gyro_units, "Gyroscope units: rad/s, deg/s, counts");
  app.add_option("--mag-units", mag_units, "Magnetometer units: gauss, uT, nT, counts");
  app.add_flag("--skip-bad-rows", skip_bad_rows, "Skip malformed rows with a counted warning");
}

io::ReadOptions LogArgs::read_options() const {
  io::ReadOptions o;
  if (!columns.empty()) {
    std::size_t start = 0;
    while (start <= columns.size()) {
      const std::size_t comma = columns.find(',', start);
      const std::string name =
          columns.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      const auto r = io::parse_role(name);
      if (!r)
        throw CLI::ValidationError("--columns", fmt::format("unknown column role '{}' (roles: t, "
                                                            "ax, ay, az, gx, gy, gz, mx, my, mz, "
                                                            "temp, -)",
                                                            name));
      o.columns.push_back(*r);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  if (rate_hz > 0) o.rate_hz = rate_hz;
  if (!time_units.empty()) o.time_units = parse_time_units(time_units);
  o.skip_bad_rows = skip_bad_rows;
  return o;
}

io::ImuLog LogArgs::read() const {
  const io::ReadOptions o = read_options();
  io::ImuLog result;
  const bool split = !accel.empty() || !gyro.empty() || !mag.empty();
  if (split && !log.empty())
    throw CLI::ValidationError("LOG", "give either LOG or --accel/--gyro/--mag files, not both");
  if (!split && log.empty()) throw CLI::ValidationError("LOG", "no log given");
  result = split ? io::read_split_logs({accel, gyro, mag}, o) : io::read_log(log, o);
  if (!acc_units.empty()) {
    auto u = parse_accel_units(acc_units);
    if (!u) throw CLI::ValidationError("--acc-units", "expected g, m/s^2 or counts");
    result.accel_units = u;
  }
  if (!gyro_units.empty()) {
    auto u = parse_gyro_units(gyro_units);
    if (!u) throw CLI::ValidationError("--gyro-units", "expected rad/s, deg/s or counts");
    result.gyro_units = u;
  }
  if (!mag_units.empty()) {
    auto u = parse_mag_units(mag_units);
    if (!u) throw CLI::ValidationError("--mag-units", "expected gauss, uT, nT or counts");
    result.mag_units = u;
  }
  return result;
}

std::vector<std::string> LogArgs::inputs() const { return {log, accel, gyro, mag}; }

void run_with_summary(bool json, RunSummary& summary, const std::function<void()>& body) {
  if (!json) return body();
  auto failed = [&](ExitCode code, const char* what) {
    summary.exit_code = code;
    summary.error = what;
    summary.calibration.reset();  // nothing was fitted that may be used
    summary.noise.reset();
    fmt::print("{}", summary_json(summary));
    std::fflush(stdout);
  };
  try {
    body();
  } catch (const Error& e) {
    failed(exit_code_of(e), message_of(e).c_str());
    throw;
  } catch (const CLI::Error& e) {
    failed(ExitCode::kUsage, e.what());
    throw;
  } catch (const std::exception& e) {
    failed(ExitCode::kInternal, e.what());
    throw;
  }
  fmt::print("{}", summary_json(summary));
}

void note(bool quiet, const std::string& line) {
  if (quiet) return;
  std::fflush(stdout);  // keep notes in order with the summary on a terminal
  std::fprintf(stderr, "%s\n", line.c_str());
}

std::string seconds(double s) { return fmt::format("{:.1f} s", s); }

}  // namespace plumb::cli
