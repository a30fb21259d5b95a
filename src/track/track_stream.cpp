#include "plumb/track/track_stream.hpp"

#include <fmt/format.h>

#include <cmath>
#include <string>
#include <vector>

#include "plumb/core/error.hpp"

namespace plumb::track {
namespace {

using io::Role;

double value(const io::Row& row, Role r) { return row.value[static_cast<int>(r)]; }

Eigen::Vector3d triple(const io::Row& row, Role x) {
  const int i = static_cast<int>(x);
  return {row.value[i], row.value[i + 1], row.value[i + 2]};
}

// Feeds one sample (skipping rows without both sensors' readings) and passes the state on.
struct Feeder {
  Tracker& tracker;
  std::size_t every;
  const StateSink& on_state;
  std::size_t n = 0;

  void sample(double t_s, const Eigen::Vector3d& a, const Eigen::Vector3d& g,
              const Eigen::Vector3d& m, double temp_c) {
    if (m.allFinite()) tracker.add_mag(t_s, m);
    if (!a.allFinite() || !g.allFinite()) return;
    tracker.add(t_s, a, g, temp_c);
    if (every > 0 && n++ % every == 0 && on_state) on_state(tracker.state());
  }
};

}  // namespace

TrackResult track_rows(io::RowSource& rows, const io::ReadOptions& read,
                       const models::ImuCalibration& calibration, const TrackOptions& options,
                       std::size_t every, const StateSink& on_state, const Progress& progress) {
  const io::Layout& L = rows.layout();
  const bool has_a = L.has(Role::kAx) && L.has(Role::kAy) && L.has(Role::kAz);
  const bool has_g = L.has(Role::kGx) && L.has(Role::kGy) && L.has(Role::kGz);
  if (!has_a || !has_g)
    throw InputError(fmt::format("{}: tracking needs accelerometer and gyroscope columns (all "
                                 "three axes of each); found '{}'",
                                 rows.source(), fmt::join(L.names, ",")),
                     Remedy::kNameColumns);
  const bool has_m = L.has(Role::kMx) && L.has(Role::kMy) && L.has(Role::kMz);
  const bool has_t = L.has(Role::kTime), has_temp = L.has(Role::kTemp);
  const double tscale = has_t ? seconds_per(L.time_units.value_or(TimeUnits::kSeconds)) : 1.0;
  std::optional<double> rate = read.rate_hz;
  if (!rate && !has_t) rate = L.preamble_rate_hz;
  if (!has_t && !rate)
    throw InputError(fmt::format("{}: no time column and no rate", rows.source()),
                     Remedy::kGiveRate);
  Tracker tracker(calibration, options);
  Feeder feed{tracker, every, on_state};
  io::Row row;
  std::uint64_t k = 0, since_progress = 0;
  const Eigen::Vector3d no_mag = Eigen::Vector3d::Constant(std::nan(""));
  while (rows.next(row)) {
    const double t = has_t ? value(row, Role::kTime) * tscale : static_cast<double>(k) / *rate;
    ++k;
    try {
      feed.sample(t, triple(row, Role::kAx), triple(row, Role::kGx),
                  has_m ? triple(row, Role::kMx) : no_mag,
                  has_temp ? value(row, Role::kTemp) : kNoTemperature);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}:{}: {}", rows.path(), row.line, e.what()));
    }
    if (progress && ++since_progress >= 65536) {
      since_progress = 0;
      progress(rows.bytes_read(), rows.total_bytes());
    }
  }
  if (progress) progress(rows.total_bytes(), rows.total_bytes());
  TrackResult r = tracker.result();
  if (rows.skipped_rows() > 0)
    r.warnings.push_back(fmt::format("{} malformed rows skipped (first: {})", rows.skipped_rows(),
                                     rows.first_skip_message()));
  if (r.samples == 0)
    throw InputError(
        fmt::format("{}: no row with accelerometer and gyroscope readings", rows.source()));
  return r;
}

TrackResult track_live(capture::FdReader& source, const capture::LineParserOptions& parser_options,
                       const models::ImuCalibration& calibration, const TrackOptions& options,
                       std::size_t every, const StateSink& on_state,
                       const std::atomic<bool>* stop) {
  Tracker tracker(calibration, options);
  Feeder feed{tracker, every, on_state};
  capture::LineSplitter splitter;
  capture::LineParser parser(parser_options);
  std::vector<std::string> lines;
  std::vector<capture::LiveSample> samples;
  std::vector<char> buf(1 << 16);
  auto take = [&] {
    for (const auto& s : samples) {
      if (!std::isfinite(s.t_s)) continue;
      feed.sample(s.t_s, s.accel_raw, s.gyro_raw, s.mag_raw, s.temp_c);
    }
    samples.clear();
  };
  while (!(stop && stop->load())) {
    const capture::ReadResult rr = source.read_some(buf.data(), buf.size(), 100);
    if (rr.status == capture::ReadStatus::kClosed) break;
    if (rr.status != capture::ReadStatus::kData) continue;
    lines.clear();
    splitter.feed(std::string_view(buf.data(), rr.bytes), lines);
    for (const auto& l : lines) parser.add_line(l, samples);
    take();
  }
  if (auto last = splitter.finish()) parser.add_line(*last, samples);
  parser.finish(samples);
  take();
  if (!parser.layout())
    throw InputError(
        fmt::format("{}: {}", source.name(),
                    parser.layout_error().empty() ? "no data" : parser.layout_error()));
  TrackResult r = tracker.result();
  if (parser.bad_lines() > 0)
    r.warnings.push_back(fmt::format("{} lines did not fit the layout (first: {})",
                                     parser.bad_lines(), parser.first_bad_message()));
  if (r.samples == 0)
    throw InputError(
        fmt::format("{}: no sample with accelerometer and gyroscope readings", source.name()));
  return r;
}

std::string csv_header(bool with_mag) {
  std::string h =
      "t_s,qw,qx,qy,qz,bgx_radps,bgy_radps,bgz_radps,sbgx_radps,sbgy_radps,sbgz_radps,"
      "bax_mps2,bay_mps2,baz_mps2,sbax_mps2,sbay_mps2,sbaz_mps2,still,observed";
  if (with_mag) h += ",hx,hy,hz,field_norm,dip_deg";
  h += '\n';
  return h;
}

void append_csv_row(std::string& out, const TrackState& s, bool with_mag) {
  const auto& q = s.q_w_b;
  fmt::format_to(std::back_inserter(out), "{:.6f},{:.9f},{:.9f},{:.9f},{:.9f}", s.t_s, q.w(), q.x(),
                 q.y(), q.z());
  for (const Eigen::Vector3d* v :
       {&s.gyro_bias, &s.gyro_bias_sigma, &s.accel_bias, &s.accel_bias_sigma})
    fmt::format_to(std::back_inserter(out), ",{:.6e},{:.6e},{:.6e}", (*v)[0], (*v)[1], (*v)[2]);
  fmt::format_to(std::back_inserter(out), ",{},{}", s.still ? 1 : 0, s.observed);
  if (with_mag)
    fmt::format_to(std::back_inserter(out), ",{:.6g},{:.6g},{:.6g},{:.6g},{:.4f}", s.mag_offset[0],
                   s.mag_offset[1], s.mag_offset[2], s.field_norm, s.field_dip_deg);
  out += '\n';
}

}  // namespace plumb::track
