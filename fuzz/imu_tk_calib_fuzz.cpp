// libFuzzer target: imu_tk `.calib` files. A triad it accepts must write back
// (to_imu_tk_calib) into text it accepts again.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "plumb/formats/imu_tk.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  plumb::fuzz::refusals_allowed([&] {
    const plumb::formats::ImuTkTriad t = plumb::formats::parse_imu_tk_calib(text, "fuzz.calib");
    (void)plumb::formats::parse_imu_tk_calib(plumb::formats::to_imu_tk_calib(t), "rt");
  });
  return 0;
}
