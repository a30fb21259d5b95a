// libFuzzer target: the log readers. The input is a log file's bytes after one control byte
// that picks the reader options, so the layout detection (delimiter, header, preamble, BOM,
// CRLF, time units), the row parser, the per-sensor reader and the line-length guard are
// all reached:
//   bit 0  --skip-bad-rows          bit 1  a rate (no time column needed)
//   bit 2  a 64-byte line limit     bit 3  read as one file per sensor (accel, gyro, mag)
//   bits 4-5  explicit --columns: none, t,ax,ay,az, ax,ay,az,gx,gy,gz, t,-,mx,my,mz

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_support.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/io/log_reader.hpp"

namespace {

using plumb::io::Role;

plumb::io::ReadOptions options_from(std::uint8_t c) {
  plumb::io::ReadOptions o;
  o.skip_bad_rows = (c & 1) != 0;
  if ((c & 2) != 0) o.rate_hz = 100.0;
  if ((c & 4) != 0) o.max_line_bytes = 64;
  switch ((c >> 4) & 3) {
    case 1:
      o.columns = {Role::kTime, Role::kAx, Role::kAy, Role::kAz};
      break;
    case 2:
      o.columns = {Role::kAx, Role::kAy, Role::kAz, Role::kGx, Role::kGy, Role::kGz};
      break;
    case 3:
      o.columns = {Role::kTime, Role::kNone, Role::kMx, Role::kMy, Role::kMz};
      break;
    default:
      break;
  }
  return o;
}

// What a successful read promises its callers.
void check(const plumb::io::ImuLog& log) {
  for (std::size_t i = 1; i < log.t_s.size(); ++i)
    if (!(log.t_s[i] > log.t_s[i - 1])) __builtin_trap();  // timestamps strictly increase
  for (const auto& v : log.accel_raw)
    if (!v.allFinite()) __builtin_trap();
  for (const auto& v : log.gyro_raw)
    if (!v.allFinite()) __builtin_trap();
  for (const auto& v : log.mag_raw)
    if (!v.allFinite()) __builtin_trap();
  if (log.has_accel() && log.accel_raw.size() != log.t_s.size()) __builtin_trap();
  if (log.has_gyro() && log.gyro_raw.size() != log.t_s.size()) __builtin_trap();
  if (log.mag_raw.size() != log.mag_t_s.size()) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static plumb::fuzz::ScratchFile file;
  const plumb::io::ReadOptions options = options_from(data[0]);
  const std::string& path =
      file.write(std::string_view(reinterpret_cast<const char*>(data) + 1, size - 1));
  plumb::fuzz::refusals_allowed([&] {
    // The streaming reader alone, row by row.
    plumb::io::LogReader reader(path, options);
    plumb::io::Row row;
    while (reader.next(row)) {
      if (row.fields.size() != reader.layout().roles.size()) __builtin_trap();
    }
  });
  plumb::fuzz::refusals_allowed([&] {
    if ((data[0] & 8) != 0)
      check(plumb::io::read_split_logs({path, path, path}, options));
    else
      check(plumb::io::read_log(path, options));
  });
  return 0;
}
