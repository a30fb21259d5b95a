// libFuzzer target: the bag readers behind read_log. The input is a whole file: an MCAP
// (record framing, chunks and their zstd/LZ4 decompression, CRCs, the summary read for the
// catalog, truncation) or, from its magic, a ROS 1 bag (record headers, chunk index, bz2/LZ4
// chunks); seeds of both kinds come from make_seeds.sh. The first byte picks the options:
//   bit 0  time by the receive time          bit 1  name the Imu topic "/imu"

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_support.hpp"
#include "plumb/io/bag.hpp"
#include "plumb/io/imu_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static plumb::fuzz::ScratchFile file;
  plumb::io::ReadOptions o;
  if ((data[0] & 1) != 0) o.bag_time = plumb::io::BagTime::kReceive;
  if ((data[0] & 2) != 0) o.topic = "/imu";
  const std::string& path =
      file.write(std::string_view(reinterpret_cast<const char*>(data) + 1, size - 1));
  if (!plumb::io::is_bag(path)) return 0;
  plumb::fuzz::refusals_allowed([&] {
    const plumb::io::BagContents c = plumb::io::list_bag_topics(path);
    for (const auto& t : c.topics)
      if (t.messages > 1 && !(t.rate_hz >= 0)) __builtin_trap();
  });
  plumb::fuzz::refusals_allowed([&] {
    const plumb::io::ImuLog log = plumb::io::read_log(path, o);
    for (std::size_t i = 1; i < log.t_s.size(); ++i)
      if (!(log.t_s[i] > log.t_s[i - 1])) __builtin_trap();  // times strictly increase
    if (log.accel_raw.size() != log.t_s.size() || log.gyro_raw.size() != log.t_s.size())
      __builtin_trap();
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
