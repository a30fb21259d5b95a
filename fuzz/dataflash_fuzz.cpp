// libFuzzer target: the DataFlash reader behind read_log (FMT, FMTU/UNIT/MULT, resynchronising
// on the header after garbage, types without a FMT, TimeUS/TimeMS, numbered and `I`-field
// instances, the ACC/GYR pairing, truncation). The input is a whole file after one control
// byte that picks the options:
//   bit 0  name the IMU message "ACC:0"     bit 1  name "IMU:1"     bit 2  name "MAG:0"
// Seeds: simulated logs from `plumb simulate -o x.bin` (make_seeds.sh), whole and cut.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_support.hpp"
#include "plumb/io/dataflash.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/io/row_source.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static plumb::fuzz::ScratchFile file;
  plumb::io::ReadOptions o;
  if ((data[0] & 1) != 0) o.topic = "ACC:0";
  if ((data[0] & 2) != 0) o.topic = "IMU:1";
  if ((data[0] & 4) != 0) o.mag_topic = "MAG:0";
  const std::string& path =
      file.write(std::string_view(reinterpret_cast<const char*>(data) + 1, size - 1));
  if (!plumb::io::is_dataflash(path)) return 0;
  plumb::fuzz::refusals_allowed([&] {
    const plumb::io::DataflashContents c = plumb::io::list_dataflash(path);
    for (const auto& t : c.topics)
      if (t.messages > 1 && !(t.rate_hz >= 0)) __builtin_trap();
  });
  plumb::fuzz::refusals_allowed([&] {
    const plumb::io::ImuLog log = plumb::io::read_log(path, o);
    for (std::size_t i = 1; i < log.t_s.size(); ++i)
      if (!(log.t_s[i] > log.t_s[i - 1])) __builtin_trap();  // times strictly increase
    if (log.has_accel() && log.accel_raw.size() != log.t_s.size()) __builtin_trap();
    if (log.has_gyro() && log.gyro_raw.size() != log.t_s.size()) __builtin_trap();
    if (log.has_temp() && log.temp_c.size() != log.t_s.size()) __builtin_trap();
    if (log.mag_raw.size() != log.mag_t_s.size()) __builtin_trap();
  });
  plumb::fuzz::refusals_allowed([&] {
    const auto rows = plumb::io::open_rows(path, o);
    plumb::io::Row row;
    while (rows->next(row)) {
    }
  });
  return 0;
}
