// libFuzzer target: the calibration-file loader (plumb YAML). A file it accepts must write
// back (to_yaml) into a file it accepts again, with the same sensors: what plumb reads it can
// write, and what it writes it can read.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "plumb/io/calibration_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  plumb::fuzz::refusals_allowed([&] {
    const plumb::models::ImuCalibration f = plumb::io::parse_calibration(text, "fuzz.yaml");
    const plumb::models::ImuCalibration g =
        plumb::io::parse_calibration(plumb::io::to_yaml(f), "rt");
    if (f.accelerometer.has_value() != g.accelerometer.has_value() ||
        f.gyroscope.has_value() != g.gyroscope.has_value() ||
        f.magnetometer.has_value() != g.magnetometer.has_value())
      __builtin_trap();
  });
  return 0;
}
