#include "plumb/io/corrected_log.hpp"

#include <fmt/format.h>

#include <array>
#include <cctype>
#include <charconv>
#include <future>
#include <limits>
#include <optional>

#include "io/bag/bag_sample.hpp"
#include "plumb/core/error.hpp"
#include "plumb/io/atomic_file.hpp"
#include "plumb/io/bag.hpp"
#include "plumb/io/dataflash.hpp"
#include "plumb/io/number_text.hpp"
#include "plumb/io/row_source.hpp"
#include "plumb/io/ulog.hpp"

namespace plumb::io {

std::string unit_suffix(AccelUnits u) {
  return u == AccelUnits::kG ? "g" : u == AccelUnits::kMetersPerSecond2 ? "mps2" : "counts";
}
std::string unit_suffix(GyroUnits u) {
  return u == GyroUnits::kRadPerSecond ? "rads" : u == GyroUnits::kDegPerSecond ? "dps" : "counts";
}

namespace {

// One sensor to correct: its three columns and the affine map out = A·raw + c (+ B·other,
// `other` three more raw columns: the accelerometer's, for a g-sensitive gyroscope).
struct Correction {
  std::array<int, 3> cols{-1, -1, -1};
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  std::optional<std::array<int, 3>> other_cols;
  Eigen::Matrix3d B = Eigen::Matrix3d::Zero();
  // An extended (not affine) accelerometer model: applied sample by sample instead of A, c.
  // On a g-sensitive gyroscope's correction it gives the calibrated acceleration B acts on
  // (B then being −G in m/s² per output unit of that model).
  const models::AccelModel* accel_model = nullptr;
  bool needs_temp = false;  // the temperature column feeds accel_model
  // A bias linear in temperature: out += c_per_k·(T − ref_temp_c).
  Eigen::Vector3d c_per_k = Eigen::Vector3d::Zero();
  double ref_temp_c = 0.0;
  std::string suffix;   // appended to the column names; empty: names kept
  std::string display;  // the units as written in brackets
};

std::optional<std::array<int, 3>> columns_of(const Layout& l, Role first) {
  std::array<int, 3> c{};
  for (int k = 0; k < 3; ++k) {
    c[k] = l.column_of(static_cast<Role>(static_cast<int>(first) + k));
    if (c[k] < 0) return std::nullopt;
  }
  return c;
}

template <typename Units, typename Parse>
void check_units(const Layout& l, const std::string& path, Role first, Units expected, Parse parse,
                 const char* sensor) {
  for (int k = 0; k < 3; ++k) {
    const Role r = static_cast<Role>(static_cast<int>(first) + k);
    const std::string& hint = l.unit_hints[static_cast<int>(r)];
    if (hint.empty()) continue;
    const auto u = parse(hint);
    if (u && *u != expected)
      throw InputError(fmt::format(
          "{}: column '{}' is in {} by its name, but the calibration's {} takes {} (already "
          "corrected, or the wrong calibration?)",
          path, l.names[l.column_of(r)], to_string(*u), sensor, to_string(expected)));
  }
}

// `name` with its unit replaced: "ax [counts]" -> "ax [g]", "ax_counts" -> "ax_g",
// "ax" -> "ax_g".
std::string with_units(const std::string& name, const std::string& suffix,
                       const std::string& display) {
  if (const auto open = name.find_first_of("[("); open != std::string::npos) {
    const char close = name[open] == '[' ? ']' : ')';
    return name.substr(0, open + 1) + display + close;
  }
  const HeaderGuess g = guess_role(name);
  if (!g.unit.empty()) {
    // Drop the trailing unit (and the separator before it) that guess_role found.
    std::size_t keep = name.size(), seen = 0;
    while (keep > 0 && seen < g.unit.size()) {
      const char ch = name[keep - 1];
      if (std::isalnum(static_cast<unsigned char>(ch))) ++seen;
      --keep;
    }
    while (keep > 0 && !std::isalnum(static_cast<unsigned char>(name[keep - 1]))) --keep;
    return name.substr(0, keep) + "_" + suffix;
  }
  return name + "_" + suffix;
}

// The log's columns checked against the calibration before anything is corrected: units the
// names give that the calibration does not take, a temperature model without a temperature.
void check_log_fits(const models::ImuCalibration& cal, const Layout& l,
                    const std::string& log_path) {
  if (cal.accelerometer && columns_of(l, Role::kAx))
    check_units(l, log_path, Role::kAx, cal.accelerometer->model.input_units, parse_accel_units,
                "accelerometer");
  if (cal.gyroscope && columns_of(l, Role::kGx))
    check_units(l, log_path, Role::kGx, cal.gyroscope->model.input_units, parse_gyro_units,
                "gyroscope");
  const bool accel_affine = !cal.accelerometer || cal.accelerometer->model.linear();
  const int temp_col = l.column_of(Role::kTemp);
  if (!accel_affine && cal.accelerometer->model.needs_temperature() && columns_of(l, Role::kAx) &&
      temp_col < 0)
    throw InputError(
        fmt::format(
            "{}: the accelerometer calibration is the temperature model: it needs the log's "
            "temperature column (none found)",
            log_path),
        Remedy::kGiveTemperature);
}

Correction accel_correction(const models::AccelModel& m) {
  Correction c;
  c.A = m.matrix();
  c.c = -c.A * m.bias;
  if (!m.linear()) {
    c.accel_model = &m;
    c.needs_temp = m.needs_temperature();
  }
  c.suffix = unit_suffix(m.output_units);
  c.display = std::string(to_string(m.output_units));
  return c;
}

Correction gyro_correction(const models::ImuCalibration& cal, const Layout& l,
                           const std::string& log_path) {
  const auto& m = cal.gyroscope->model;
  Correction c;
  c.A = m.matrix;
  c.c = -c.A * m.bias;
  if (m.temperature_compensated()) {
    if (l.column_of(Role::kTemp) < 0)
      throw InputError(
          fmt::format(
              "{}: the gyroscope's bias follows the temperature: the log needs its temperature "
              "column (none found)",
              log_path),
          Remedy::kGiveTemperature);
    c.c_per_k = -m.matrix * m.bias_temp;
    c.ref_temp_c = m.reference_temp_c;
    c.needs_temp = true;
  }
  if (m.g_sensitive()) {
    // w = M·(raw − b) − G·a, a = f·(A_a·acc_raw + c_a) the calibrated accelerometer in m/s².
    const auto acc_cols = columns_of(l, Role::kAx);
    if (!cal.accelerometer || !acc_cols)
      throw InputError(fmt::format(
          "{}: the gyroscope calibration is g-sensitive: it needs {} to correct the rates",
          log_path,
          !cal.accelerometer ? "an accelerometer block in the calibration"
                             : "the accelerometer columns in the log"));
    const auto& am = cal.accelerometer->model;
    const double f = accel_factor(am.output_units, AccelUnits::kMetersPerSecond2);
    c.other_cols = *acc_cols;
    if (am.linear()) {
      c.B = -f * m.g_sensitivity * am.matrix();
      c.c -= f * m.g_sensitivity * (-am.matrix() * am.bias);
    } else {
      c.accel_model = &am;
      c.needs_temp = c.needs_temp || am.needs_temperature();
      c.B = -f * m.g_sensitivity;
    }
  }
  c.suffix = unit_suffix(m.output_units);
  c.display = std::string(to_string(m.output_units));
  return c;
}

Correction mag_correction(const models::MagModel& m) {
  Correction c;
  c.A = m.matrix;
  c.c = -c.A * m.offset;
  return c;
}

// One correction per sensor that both the calibration and the log have, in the order
// accelerometer, gyroscope, magnetometer; a note for each sensor either of them has.
std::vector<Correction> corrections_for(const models::ImuCalibration& cal, const Layout& l,
                                        const std::string& log_path, ApplyStats& stats) {
  std::vector<Correction> corrections;
  auto add = [&](const char* sensor, Role first, bool in_cal, auto make) {
    const auto cols = columns_of(l, first);
    if (cols && in_cal) {
      Correction c = make();
      c.cols = *cols;
      corrections.push_back(c);
      stats.notes.push_back(fmt::format("{}: corrected", sensor));
    } else if (cols) {
      stats.notes.push_back(
          fmt::format("{}: copied unchanged (the calibration has no {} block)", sensor, sensor));
    } else if (in_cal) {
      stats.notes.push_back(fmt::format("{}: not in the log", sensor));
    }
  };
  add("accelerometer", Role::kAx, cal.accelerometer.has_value(),
      [&] { return accel_correction(cal.accelerometer->model); });
  add("gyroscope", Role::kGx, cal.gyroscope.has_value(),
      [&] { return gyro_correction(cal, l, log_path); });
  add("magnetometer", Role::kMx, cal.magnetometer.has_value(),
      [&] { return mag_correction(cal.magnetometer->model); });
  if (corrections.empty())
    throw InputError(
        fmt::format(
            "{}: none of the calibration's sensors has its three columns in this log (columns: {})",
            log_path, fmt::join(l.names, ",")),
        Remedy::kNameColumns);
  return corrections;
}

// The preamble as it is, then the header with the corrected columns' units renamed.
void append_header(std::string& buf, const Layout& l, const std::vector<Correction>& corrections) {
  const char delim = l.delimiter;
  for (const auto& p : l.preamble) buf += p + '\n';
  std::vector<std::string> names = l.names;
  if (!l.has_header)
    for (std::size_t i = 0; i < names.size(); ++i)
      if (l.roles[i] != Role::kNone) names[i] = std::string(role_name(l.roles[i]));
  for (const auto& c : corrections)
    if (!c.suffix.empty())
      for (int col : c.cols) names[col] = with_units(names[col], c.suffix, c.display);
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i) buf += delim;
    buf += names[i];
  }
  buf += '\n';
}

// One sensor's corrected reading in one row.
Eigen::Vector3d corrected(const Correction& c, const Layout& l, const Row& row) {
  const Eigen::Vector3d raw(row.value[static_cast<int>(l.roles[c.cols[0]])],
                            row.value[static_cast<int>(l.roles[c.cols[1]])],
                            row.value[static_cast<int>(l.roles[c.cols[2]])]);
  const double temp = c.needs_temp ? row.value[static_cast<int>(Role::kTemp)]
                                   : std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector3d v;
  if (c.accel_model && !c.other_cols)
    v = c.accel_model->apply(raw, temp);
  else
    v = c.A * raw + c.c + c.c_per_k * (c.needs_temp ? temp - c.ref_temp_c : 0.0);
  if (c.other_cols) {
    const auto& o = *c.other_cols;
    const Eigen::Vector3d acc(row.value[static_cast<int>(l.roles[o[0]])],
                              row.value[static_cast<int>(l.roles[o[1]])],
                              row.value[static_cast<int>(l.roles[o[2]])]);
    v += c.B * (c.accel_model ? c.accel_model->apply(acc, temp) : acc);
  }
  return v;
}

// Rows on their way out, a batch at a time. The reader's fields are views into its buffer,
// valid only until it reads on, so a batch keeps the text of every field copied as it is (a
// bag's rows, without text, are formatted here at full precision) and the corrected values.
// Formatting those (9 significant digits, as %.9g writes them, by write_g9) is more than half
// of apply's time: it runs on a second thread while the reader fills the next batch. Aligned
// to its own cache lines: the reader appends to one batch while the writer reads the other,
// and sharing a line between them halved the reader's speed.
class alignas(128) RowBatch {
 public:
  RowBatch(const Layout& l, const std::vector<Correction>& corrections)
      : l_(l), corrections_(corrections), value_of_(l.roles.size(), -1) {
    for (std::size_t c = 0; c < corrections.size(); ++c)
      for (int k = 0; k < 3; ++k)
        value_of_[static_cast<std::size_t>(corrections[c].cols[k])] = static_cast<int>(3 * c) + k;
  }

  [[nodiscard]] std::size_t rows() const { return row_end_.size(); }

  void clear() {
    values_.clear();
    kept_.clear();
    kept_end_.clear();
    row_end_.clear();
  }

  void add(const Row& row) {
    for (const auto& c : corrections_) {
      const Eigen::Vector3d v = corrected(c, l_, row);
      values_.push_back(v[0]);
      values_.push_back(v[1]);
      values_.push_back(v[2]);
    }
    const bool text = row.fields.size() == l_.roles.size();
    for (std::size_t i = 0; i < l_.roles.size(); ++i) {
      if (value_of_[i] >= 0) continue;
      if (text) {
        kept_.append(row.fields[i]);
      } else if (l_.roles[i] != Role::kNone) {
        char num[kG9Chars];
        const char* end =
            std::to_chars(num, num + kG9Chars, row.value[static_cast<int>(l_.roles[i])]).ptr;
        kept_.append(num, static_cast<std::size_t>(end - num));
      }
      kept_end_.push_back(kept_.size());
    }
    row_end_.push_back(kept_.size());
  }

  // Formats the batch into `buf` (which only grows) and writes it to `out` in pieces of about
  // 1 MiB.
  void write(AtomicFile& out, std::vector<char>& buf) const {
    constexpr std::size_t kPiece = 1 << 20;
    const std::size_t cols = l_.roles.size(), per_row = 3 * corrections_.size();
    const std::size_t kept_cols = cols - per_row, row_room = cols * (kG9Chars + 1) + 1;
    if (buf.size() < 2 * kPiece) buf.resize(2 * kPiece);
    std::size_t used = 0, at = 0;
    for (std::size_t r = 0; r < rows(); ++r) {
      const std::size_t room = row_room + row_end_[r] - at;
      if (used + room > buf.size()) buf.resize(used + room);  // a long line's text
      char* p = buf.data() + used;
      for (std::size_t i = 0, k = r * kept_cols; i < cols; ++i) {
        if (i) *p++ = l_.delimiter;
        if (value_of_[i] >= 0) {
          p = write_g9(p, values_[r * per_row + static_cast<std::size_t>(value_of_[i])]);
        } else {
          const std::size_t end = kept_end_[k++];
          p = std::copy(kept_.data() + at, kept_.data() + end, p);
          at = end;
        }
      }
      *p++ = '\n';
      used = static_cast<std::size_t>(p - buf.data());
      if (used > kPiece) {
        out.write(std::string_view(buf.data(), used));
        used = 0;
      }
    }
    out.write(std::string_view(buf.data(), used));
  }

 private:
  const Layout& l_;
  const std::vector<Correction>& corrections_;
  std::vector<int> value_of_;  // per column: its index among a row's corrected values, or −1
  std::vector<double> values_;
  std::string kept_;                   // the kept fields' text, row after row
  std::vector<std::size_t> kept_end_;  // per row and kept column: where its text ends in kept_
  std::vector<std::size_t> row_end_;   // per row: where its kept text ends
};

// What the writing thread touches, on cache lines of its own (see RowBatch).
struct alignas(128) WriterState {
  AtomicFile file;
  std::vector<char> buf;
};

// Multiplier from tesla to `u`; 1 for counts and arbitrary units (no physical scale).
double tesla_to(MagUnits u) {
  switch (u) {
    case MagUnits::kGauss:
      return 1e4;
    case MagUnits::kMicroTesla:
      return 1e6;
    case MagUnits::kNanoTesla:
      return 1e9;
    case MagUnits::kCounts:
    case MagUnits::kArbitrary:
      break;
  }
  return 1.0;
}

// A bag in, an MCAP out: the Imu (and MagneticField) messages corrected in place, in REP
// 103's units.
ApplyStats apply_to_mcap(const models::ImuCalibration& cal, const std::string& log_path,
                         const std::string& out_path, const ApplyOptions& options, const Layout& l,
                         const std::vector<Correction>& corrections, ApplyStats& stats) {
  if (!is_bag(log_path))
    throw InputError(fmt::format(
        "{}: an MCAP file is written from a bag (ROS 1, ROS 2 or MCAP) only; this is {}", log_path,
        is_ulog(log_path)        ? "a PX4 ULog (write CSV instead)"
        : is_dataflash(log_path) ? "an ArduPilot DataFlash log (write CSV instead)"
                                 : "a text log"));
  bag::McapCorrection fix;
  fix.accel_to_mps2 = cal.accelerometer && cal.accelerometer->model.output_units == AccelUnits::kG
                          ? kStandardGravity
                          : 1.0;
  fix.gyro_to_rads = cal.gyroscope && cal.gyroscope->model.output_units == GyroUnits::kDegPerSecond
                         ? M_PI / 180
                         : 1.0;
  fix.imu = [&](Row& row) {
    std::vector<Eigen::Vector3d> v;  // all from the raw values before any is replaced
    for (const auto& c : corrections) v.push_back(corrected(c, l, row));
    for (std::size_t i = 0; i < corrections.size(); ++i)
      for (int k = 0; k < 3; ++k)
        row.value[static_cast<int>(l.roles[corrections[i].cols[k]])] = v[i][k];
  };
  if (cal.magnetometer) {
    // MagneticField is in tesla (REP 103); a calibration in counts takes the values as published.
    const models::MagModel& mag = cal.magnetometer->model;
    fix.mag_scale = tesla_to(mag.input_units);
    fix.mag = [&mag](const Eigen::Vector3d& raw) { return mag.apply(raw); };
  }
  const auto s = bag::write_corrected_mcap(log_path, out_path, options.read, fix);
  stats.rows = s.corrected;
  if (fix.accel_to_mps2 != 1.0 || fix.gyro_to_rads != 1.0)
    stats.notes.emplace_back("written in m/s^2 and rad/s (REP 103), 1 g = 9.80665 m/s^2");
  if (cal.magnetometer) {
    // The rows of a bag carry no magnetometer columns: corrections_for said "not in the log".
    std::erase(stats.notes, std::string("magnetometer: not in the log"));
    stats.notes.push_back(
        s.mag_corrected > 0
            ? fmt::format("{} MagneticField messages corrected{}", s.mag_corrected,
                          fix.mag_scale != 1.0
                              ? fmt::format(" (read as {}, written in tesla)",
                                            to_string(cal.magnetometer->model.input_units))
                              : " (values as published: the calibration "
                                "takes counts)")
            : std::string("magnetometer: no MagneticField topic in the bag to correct"));
  }
  stats.notes.push_back(fmt::format("{} messages written, {} of them Imu messages corrected{}",
                                    s.messages, s.corrected,
                                    s.skipped > 0 ? fmt::format("; {} of topics in an encoding "
                                                                "other than cdr or ros1 left out",
                                                                s.skipped)
                                                  : ""));
  return stats;
}

}  // namespace

ApplyStats apply_calibration(const models::ImuCalibration& cal, const std::string& log_path,
                             const std::string& out_path, const ApplyOptions& options) {
  ApplyStats stats;
  const std::unique_ptr<RowSource> rows = open_rows(log_path, options.read);  // text or bag
  RowSource& reader = *rows;
  const Layout& l = reader.layout();
  check_log_fits(cal, l, log_path);
  const std::vector<Correction> corrections = corrections_for(cal, l, log_path, stats);
  if (out_path.size() > 5 && out_path.ends_with(".mcap"))
    return apply_to_mcap(cal, log_path, out_path, options, l, corrections, stats);

  WriterState writer{AtomicFile(out_path, {log_path}), {}};
  AtomicFile& out = writer.file;
  std::string header;
  append_header(header, l, corrections);
  out.write(header);

  // Streamed in batches: the reader fills one while the other is formatted and written.
  constexpr std::size_t kBatchRows = 1 << 14;
  RowBatch batches[2] = {RowBatch(l, corrections), RowBatch(l, corrections)};
  // Declared after what it uses: waited for before they go.
  std::future<void> writing;
  int cur = 0;
  Row row;
  std::uint64_t next_progress = 0;
  while (reader.next(row)) {
    batches[cur].add(row);
    ++stats.rows;
    if (batches[cur].rows() < kBatchRows) continue;
    if (writing.valid()) writing.get();  // the other batch is free once its write is done
    writing = std::async(std::launch::async,
                         [&writer, b = &batches[cur]] { b->write(writer.file, writer.buf); });
    cur ^= 1;
    batches[cur].clear();
    if (options.progress && reader.bytes_read() >= next_progress) {
      options.progress(reader.bytes_read(), reader.total_bytes());
      next_progress = reader.bytes_read() + reader.total_bytes() / 100;
    }
  }
  if (writing.valid()) writing.get();
  batches[cur].write(out, writer.buf);
  out.commit();
  if (options.progress) options.progress(reader.total_bytes(), reader.total_bytes());
  stats.bytes = reader.total_bytes();
  if (reader.skipped_rows() > 0)
    stats.notes.push_back(fmt::format("skipped {} malformed rows; first: {}", reader.skipped_rows(),
                                      reader.first_skip_message()));
  return stats;
}

}  // namespace plumb::io
