// A bag's IMU, magnetometer and temperature topics as an ImuLog or as rows: which topics,
// which clock, which units (see docs/bags.md).

#include "plumb/io/bag.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <numeric>

#include "io/bag/bag_sample.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/stats.hpp"

namespace plumb::io {

using bag::Connection;
using bag::MsgType;

bool is_bag(const std::string& path) { return bag::kind_of(path) != bag::Kind::kNotBag; }

BagContents list_bag_topics(const std::string& path) {
  auto stream = bag::open_stream(path);
  std::vector<Connection> declared = stream->catalog();
  struct Count {
    std::uint64_t n = 0;
    std::int64_t first = 0, last = 0;
  };
  std::vector<Count> counts;
  bag::Message m;
  while (stream->next(m)) {
    if (counts.size() <= m.connection) counts.resize(m.connection + 1);
    Count& c = counts[m.connection];
    if (c.n == 0 || m.receive_ns < c.first) c.first = m.receive_ns;
    if (c.n == 0 || m.receive_ns > c.last) c.last = m.receive_ns;
    ++c.n;
  }
  // Several connections may share a topic (ROS 1 writers on one topic): count by topic.
  std::map<std::string, BagTopic> by_topic;
  std::vector<std::string> order;
  auto topic_of = [&](const Connection& c) -> BagTopic& {
    auto [it, added] = by_topic.try_emplace(c.topic);
    if (added) {
      order.push_back(c.topic);
      it->second.name = c.topic;
      it->second.type = c.type;
      it->second.encoding = c.encoding_name;
    }
    return it->second;
  };
  for (const auto& c : declared) topic_of(c);
  std::map<std::string, Count> span;  // per topic, on exact nanoseconds
  for (std::size_t i = 0; i < counts.size(); ++i) {
    if (counts[i].n == 0) continue;
    const Connection& conn = stream->connections()[i];
    BagTopic& t = topic_of(conn);
    Count& s = span[conn.topic];
    s.first = s.n == 0 ? counts[i].first : std::min(s.first, counts[i].first);
    s.last = s.n == 0 ? counts[i].last : std::max(s.last, counts[i].last);
    s.n += counts[i].n;
    t.messages = s.n;
    t.first_s = static_cast<double>(s.first) * 1e-9;
    t.last_s = static_cast<double>(s.last) * 1e-9;
    if (s.n > 1 && s.last > s.first)
      // Unsigned: last > first, so the span fits in 64 bits unsigned exactly, even where
      // damaged stamps put it beyond what a signed difference can hold.
      t.rate_hz = static_cast<double>(s.n - 1) * 1e9 /
                  static_cast<double>(static_cast<std::uint64_t>(s.last) -
                                      static_cast<std::uint64_t>(s.first));
  }
  BagContents out;
  out.format = stream->describe();
  out.damage = stream->damage();
  for (const auto& name : order) {
    out.topics.push_back(by_topic[name]);
  }
  return out;
}

bool BagContents::has_sensor_data() const {
  return std::any_of(topics.begin(), topics.end(), [](const BagTopic& t) {
    const MsgType m = bag::msg_type(t.type);
    return t.messages > 0 && (m == MsgType::kImu || m == MsgType::kMag);
  });
}

namespace bag {

std::string topic_list(const std::vector<Connection>& cat) {
  std::vector<std::string> seen, items;
  for (const auto& c : cat) {
    if (std::find(seen.begin(), seen.end(), c.topic) != seen.end()) continue;
    seen.push_back(c.topic);
    items.push_back(fmt::format("{} ({})", c.topic, c.type));
  }
  return items.empty() ? "none" : fmt::format("{}", fmt::join(items, ", "));
}

namespace {

// The topic of one role: the one asked for (checked to exist and hold that type), else the
// only topic of that type in the file.
std::string pick(const std::vector<Connection>& cat, const std::string& asked, MsgType want,
                 bool required, const std::string& path, std::vector<std::string>& decisions) {
  const std::string_view name = type_name(want);
  if (!asked.empty()) {
    auto it = std::find_if(cat.begin(), cat.end(), [&](auto& c) { return c.topic == asked; });
    if (it == cat.end())
      throw InputError(
          fmt::format("{}: no topic '{}'; its topics: {}", path, asked, topic_list(cat)));
    if (msg_type(it->type) != want)
      throw InputError(fmt::format("{}: topic '{}' holds {}, not {}; plumb reads {} there", path,
                                   asked, it->type, name, name));
    return asked;
  }
  std::vector<std::string> found;
  for (const auto& c : cat)
    if (msg_type(c.type) == want && std::find(found.begin(), found.end(), c.topic) == found.end())
      found.push_back(c.topic);
  if (found.size() == 1) {
    decisions.push_back(fmt::format("{} topic: {} (the only one)", name, found[0]));
    return found[0];
  }
  if (found.size() > 1) {
    if (required)
      throw InputError(fmt::format("{}: {} {} topics ({}); say which one to read", path,
                                   found.size(), name, fmt::join(found, ", ")));
    decisions.push_back(
        fmt::format("{} topics {} left out: name the one to read", name, fmt::join(found, ", ")));
  }
  return {};
}

}  // namespace

Selection select_topics(const std::vector<Connection>& cat, const ReadOptions& o,
                        const std::string& path) {
  Selection s;
  s.mag = pick(cat, o.mag_topic, MsgType::kMag, false, path, s.decisions);
  s.temp = pick(cat, o.temp_topic, MsgType::kTemp, false, path, s.decisions);
  const bool imu_needed = s.mag.empty() || !o.topic.empty();
  s.imu = pick(cat, o.topic, MsgType::kImu, imu_needed, path, s.decisions);
  if (s.imu.empty() && s.mag.empty())
    throw InputError(
        fmt::format("{}: no sensor_msgs/Imu topic; its topics: {}", path, topic_list(cat)));
  return s;
}

SampleReader::SampleReader(const std::string& path, const ReadOptions& options)
    : path_(path), options_(options), stream_(open_stream(path)) {
  selection_ = select_topics(stream_->catalog(), options, path);
}

MsgType SampleReader::role_of(std::size_t connection) {
  while (roles_.size() <= connection) {
    const Connection& c = stream_->connections()[roles_.size()];
    MsgType r = MsgType::kOther;
    if (!c.topic.empty() && c.topic == selection_.imu) r = MsgType::kImu;
    if (!c.topic.empty() && c.topic == selection_.mag) r = MsgType::kMag;
    if (!c.topic.empty() && c.topic == selection_.temp) r = MsgType::kTemp;
    if (r != MsgType::kOther) {
      if (msg_type(c.type) != r)
        throw InputError(fmt::format("{}: topic '{}' holds {} here, not {}", path_, c.topic, c.type,
                                     type_name(r)));
      if (c.encoding == Encoding::kOther)
        throw InputError(fmt::format("{}: topic '{}' is encoded as '{}'; plumb reads cdr and ros1",
                                     path_, c.topic, c.encoding_name));
      if (const std::string d = check_definition(r, c.encoding, c.definition); !d.empty())
        throw InputError(fmt::format("{}: topic '{}': {}", path_, c.topic, d));
      if (c.definition.empty() && !noted_no_definition_) {
        noted_no_definition_ = true;
        notes_.push_back(
            fmt::format("{} carries no message definitions: the standard {} "
                        "layout assumed",
                        path_, type_name(r)));
      }
    }
    roles_.push_back(r);
  }
  return roles_[connection];
}

bool SampleReader::next(Sample& s) {
  Message m;
  while (stream_->next(m)) {
    const MsgType r = role_of(m.connection);
    if (r == MsgType::kOther) continue;
    const Connection& c = stream_->connections()[m.connection];
    std::string error;
    if (!decode(c.encoding, r, m.data, s.value, error))
      throw InputError(fmt::format("{}: message {} on '{}' ({}): {}", path_, m.index + 1, c.topic,
                                   c.type, error));
    s.role = r;
    s.receive_ns = m.receive_ns;
    s.index = m.index;
    return true;
  }
  return false;
}

// ---- times and units --------------------------------------------------------------------

void Series::reserve(std::size_t n, MsgType role) {
  receive_ns.reserve(n);
  stamp_ns.reserve(n);
  if (role == MsgType::kImu || role == MsgType::kMag) a.reserve(n);
  if (role == MsgType::kImu) w.reserve(n);
  if (role == MsgType::kTemp) temp.reserve(n);
}

void Series::push(const Sample& s) {
  receive_ns.push_back(s.receive_ns);
  stamp_ns.push_back(s.value.stamp_ns);
  if (s.role == MsgType::kImu || s.role == MsgType::kMag)
    a.emplace_back(s.value.a[0], s.value.a[1], s.value.a[2]);
  if (s.role == MsgType::kImu) w.emplace_back(s.value.w[0], s.value.w[1], s.value.w[2]);
  if (s.role == MsgType::kTemp) temp.push_back(s.value.temp);
}

namespace {

// Reorders every column of `s` to `order` (indices into the old columns).
template <typename T>
void permute(std::vector<T>& v, const std::vector<std::size_t>& order) {
  if (v.empty()) return;
  std::vector<T> out;
  out.reserve(order.size());
  for (std::size_t i : order) out.push_back(v[i]);
  v.swap(out);
}

void sort_by_receive(Series& s) {
  if (std::is_sorted(s.receive_ns.begin(), s.receive_ns.end())) return;
  std::vector<std::size_t> order(s.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t x, std::size_t y) { return s.receive_ns[x] < s.receive_ns[y]; });
  permute(s.receive_ns, order);
  permute(s.stamp_ns, order);
  permute(s.a, order);
  permute(s.w, order);
  permute(s.temp, order);
}

// Keeps the samples `keep` says (in place: no copy of an hour's samples).
template <typename T>
void compact(std::vector<T>& v, const std::vector<bool>& keep) {
  if (v.empty()) return;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (keep[i]) v[kept++] = v[i];
  v.resize(kept);
}

// Whether the header stamps time the samples; a note when they cannot.
bool stamps_usable(const Series& s, const std::string& what, std::vector<std::string>& notes) {
  const auto& st = s.stamp_ns;
  if (std::all_of(st.begin(), st.end(), [](std::int64_t v) { return v == 0; })) {
    notes.push_back(fmt::format("{}: header stamps are all zero: timed by the receive time", what));
    return false;
  }
  std::size_t back = 0, first_back = 0;
  for (std::size_t i = 1; i < st.size(); ++i)
    if (st[i] <= st[i - 1] && back++ == 0) first_back = i;
  if (back == 0) return true;
  notes.push_back(
      fmt::format("{}: header stamps do not increase ({} times, first at message {} of {}): "
                  "timed by the receive time",
                  what, back, first_back + 1, st.size()));
  return false;
}

}  // namespace

std::vector<std::int64_t> choose_times(Series& samples, BagTime preferred, const std::string& what,
                                       std::vector<std::string>& notes, std::uint64_t& dropped) {
  if (samples.size() == 0) return {};
  // Received order first: the recorder's clock is the one a bag is written by.
  sort_by_receive(samples);
  const bool header = preferred == BagTime::kHeader && stamps_usable(samples, what, notes);
  std::vector<std::int64_t> t =
      header ? std::move(samples.stamp_ns) : std::move(samples.receive_ns);
  samples.stamp_ns.clear();
  samples.receive_ns.clear();
  std::size_t kept = 0;
  std::vector<bool> keep;  // built only once a sample is dropped
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (kept > 0 && t[i] <= t[kept - 1]) {
      if (keep.empty()) keep.assign(t.size(), true);
      keep[i] = false;
      ++dropped;
      continue;
    }
    t[kept++] = t[i];
  }
  t.resize(kept);
  if (!keep.empty()) {
    compact(samples.a, keep);
    compact(samples.w, keep);
    compact(samples.temp, keep);
  }
  if (preferred == BagTime::kReceive)
    notes.push_back(fmt::format("{}: times from the receive time", what));
  return t;
}

Units detect_units(const std::vector<Eigen::Vector3d>& acc, const std::vector<Eigen::Vector3d>& gyr,
                   const std::vector<Eigen::Vector3d>& mag, std::vector<std::string>& notes) {
  Units u;
  auto median_norm = [](const std::vector<Eigen::Vector3d>& v) {
    std::vector<double> n;
    const std::size_t step = std::max<std::size_t>(1, v.size() / 2000);
    for (std::size_t i = 0; i < v.size(); i += step) n.push_back(v[i].norm());
    return n.empty() ? 0.0 : median(n);
  };
  auto integral = [](const std::vector<Eigen::Vector3d>& v) {
    const std::size_t step = std::max<std::size_t>(1, v.size() / 2000);
    for (std::size_t i = 0; i < v.size(); i += step)
      for (int k = 0; k < 3; ++k)
        if (v[i][k] != std::round(v[i][k])) return false;
    return !v.empty();
  };
  // Gravity is 9.8 m/s^2; a median |a| above 30 g is no acceleration an IMU on a bench feels.
  if (!acc.empty()) {
    const double a = median_norm(acc);
    if (a > 30 * 9.80665) {
      u.accel_counts = true;
      notes.push_back(fmt::format(
          "accelerometer: median |a| = {:.6g}, not m/s^2 (REP 103): raw counts published in "
          "the Imu message, units detected from the data",
          a));
    }
  }
  if (!gyr.empty()) {
    double w = 0;
    const std::size_t step = std::max<std::size_t>(1, gyr.size() / 2000);
    for (std::size_t i = 0; i < gyr.size(); i += step)
      w = std::max(w, gyr[i].cwiseAbs().maxCoeff());
    // 40 rad/s is beyond the 2000 deg/s of the widest MEMS gyroscope range.
    if (w > 40 || (u.accel_counts && integral(gyr))) {
      u.gyro_counts = true;
      notes.push_back("gyroscope: raw counts published in the Imu message (not rad/s, REP 103)");
    }
  }
  if (!mag.empty()) {
    const double m = median_norm(mag);
    // The Earth's field is 25-65 uT; 0.01 T is a hundred times anything a compass measures.
    if (m > 0.01) {
      u.mag_counts = true;
      notes.push_back(fmt::format(
          "magnetometer: median |m| = {:.6g}, not tesla (REP 103): read as raw counts", m));
    }
  }
  return u;
}

}  // namespace bag

namespace {

using bag::Sample;

void split_by_role(bag::SampleReader& reader, bag::Series& imu, bag::Series& mag,
                   bag::Series& temp) {
  const bag::Selection& sel = reader.selection();
  imu.reserve(reader.expected_messages(sel.imu), MsgType::kImu);
  mag.reserve(reader.expected_messages(sel.mag), MsgType::kMag);
  Sample s;
  while (reader.next(s))
    (s.role == MsgType::kImu ? imu : s.role == MsgType::kMag ? mag : temp).push(s);
}

// Temperature at each IMU time: linear between the temperature samples, held at the ends.
std::vector<double> join_temperature(const std::vector<double>& t_imu,
                                     const std::vector<double>& t_temp,
                                     const std::vector<double>& value) {
  std::vector<double> out(t_imu.size());
  std::size_t j = 0;
  for (std::size_t i = 0; i < t_imu.size(); ++i) {
    while (j + 1 < t_temp.size() && t_temp[j + 1] <= t_imu[i]) ++j;
    if (t_imu[i] <= t_temp.front() || j + 1 >= t_temp.size()) {
      out[i] = t_imu[i] <= t_temp.front() ? value.front() : value.back();
      continue;
    }
    const double f = (t_imu[i] - t_temp[j]) / (t_temp[j + 1] - t_temp[j]);
    out[i] = value[j] + f * (value[j + 1] - value[j]);
  }
  return out;
}

std::vector<double> seconds_from(const std::vector<std::int64_t>& ns, std::int64_t origin) {
  std::vector<double> s(ns.size());
  // An exact integer difference divided once: the nearest double to the true seconds, so
  // stamps written from a CSV's times read back as the CSV's own numbers.
  for (std::size_t i = 0; i < ns.size(); ++i) s[i] = static_cast<double>(ns[i] - origin) / 1e9;
  return s;
}

}  // namespace

ImuLog read_bag(const std::string& path, const ReadOptions& options) {
  require_valid(options, "read options");
  bag::SampleReader reader(path, options);
  bag::Series imu, mag, temp;
  split_by_role(reader, imu, mag, temp);
  const bag::Selection& sel = reader.selection();
  ImuLog log;
  log.source = path;
  log.decisions.push_back(fmt::format("{}: {}", path, reader.describe()));
  for (const auto& d : sel.decisions) log.decisions.push_back(fmt::format("{}: {}", path, d));
  if (!sel.imu.empty() && imu.size() == 0)
    throw InputError(fmt::format("{}: topic '{}' holds no messages", path, sel.imu));
  if (sel.imu.empty() && mag.size() == 0)
    throw InputError(fmt::format("{}: topic '{}' holds no messages", path, sel.mag));
  std::vector<std::string> notes;
  std::uint64_t dropped = 0;
  const auto t_imu = bag::choose_times(imu, options.bag_time, sel.imu, notes, dropped);
  const auto t_mag = bag::choose_times(mag, options.bag_time, sel.mag, notes, dropped);
  const auto t_temp = bag::choose_times(temp, options.bag_time, sel.temp, notes, dropped);
  const std::int64_t origin = !t_imu.empty() ? t_imu.front() : t_mag.front();
  log.decisions.push_back(fmt::format("{}: times [s] from {}.{:09d} s ({})", path,
                                      origin / 1000000000, origin % 1000000000,
                                      sel.imu.empty() ? sel.mag : sel.imu));
  log.t_s = seconds_from(t_imu, origin);
  log.accel_raw = std::move(imu.a);
  log.gyro_raw = std::move(imu.w);
  log.mag_t_s = seconds_from(t_mag, origin);
  log.mag_raw = std::move(mag.a);
  if (!temp.temp.empty() && !log.t_s.empty()) {
    log.temp_c = join_temperature(log.t_s, seconds_from(t_temp, origin), temp.temp);
    notes.push_back(fmt::format("temperature: {} joined onto the IMU's times", sel.temp));
  }
  const bag::Units u = bag::detect_units(log.accel_raw, log.gyro_raw, log.mag_raw, notes);
  if (!u.mag_counts)
    for (auto& m : log.mag_raw) m *= 1e6;  // tesla -> microtesla, a unit plumb names
  if (!log.accel_raw.empty() && !u.accel_counts) log.accel_units = AccelUnits::kMetersPerSecond2;
  if (!log.gyro_raw.empty() && !u.gyro_counts) log.gyro_units = GyroUnits::kRadPerSecond;
  if (!log.mag_raw.empty())
    log.mag_units = u.mag_counts ? MagUnits::kCounts : MagUnits::kMicroTesla;
  if (!log.mag_raw.empty() && !u.mag_counts)
    notes.emplace_back("magnetometer: tesla (REP 103), read as microtesla");
  for (auto& n : reader.notes()) notes.push_back(n);
  for (auto& n : notes) log.decisions.push_back(fmt::format("{}: {}", path, n));
  if (dropped > 0)
    log.warnings.push_back(
        fmt::format("{}: {} messages dropped: their time repeats or goes back", path, dropped));
  if (!reader.damage().empty()) log.warnings.push_back(reader.damage());
  log.rate_hz = log.t_s.size() > 1 ? static_cast<double>(log.t_s.size() - 1) / log.duration_s()
                : log.mag_t_s.size() > 1 ? static_cast<double>(log.mag_t_s.size() - 1) /
                                               (log.mag_t_s.back() - log.mag_t_s.front())
                                         : 0.0;
  if (options.accel_units) log.accel_units = options.accel_units;
  if (options.gyro_units) log.gyro_units = options.gyro_units;
  if (options.mag_units) log.mag_units = options.mag_units;
  return log;
}

}  // namespace plumb::io
