// libFuzzer target: the rosbag2 reader. The input is a .db3 file's bytes (an SQLite
// database of any rosbag2 schema generation, from make_seeds.sh's seeds), read through
// read_log: its tables found by their columns, opened read-only and immutable, its topics,
// message definitions and CDR messages read. SQLite's own parser is fuzzed upstream; what
// is found here is plumb's use of it (missing tables, NULL columns, wrong types).

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_support.hpp"
#include "plumb/io/bag.hpp"
#include "plumb/io/imu_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static plumb::fuzz::ScratchFile file;
  const std::string& path = file.write(std::string_view(reinterpret_cast<const char*>(data), size));
  if (!plumb::io::is_bag(path)) return 0;
  plumb::fuzz::refusals_allowed([&] { (void)plumb::io::list_bag_topics(path); });
  plumb::fuzz::refusals_allowed([&] {
    const plumb::io::ImuLog log = plumb::io::read_log(path);
    for (std::size_t i = 1; i < log.t_s.size(); ++i)
      if (!(log.t_s[i] > log.t_s[i - 1])) __builtin_trap();
    if (log.mag_raw.size() != log.mag_t_s.size()) __builtin_trap();
  });
  return 0;
}
