// libFuzzer target: `plumb record`'s live stream reader. The input after two control bytes
// is the byte stream as a serial port would deliver it, cut into reads whose sizes follow
// the first control byte; the second picks the parser options. Lines that do not fit are
// counted, never fatal: nothing may escape the parser, not even an InputError, except the
// temporary file it cannot create.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "plumb/capture/line_parser.hpp"
#include "plumb/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const std::size_t chunk = 1 + data[0] % 61;
  const std::uint8_t c = data[1];
  const std::string_view stream(reinterpret_cast<const char*>(data) + 2, size - 2);

  plumb::capture::LineParserOptions o;
  o.layout_lines = 2 + c % 8;
  o.max_layout_lines = o.layout_lines * (1 + (c >> 3) % 4);
  if ((c & 0x80) != 0) o.read.rate_hz = 50.0;
  plumb::capture::LineSplitter splitter((c & 0x40) != 0 ? 32 : 4096);
  plumb::capture::LineParser parser(o);

  std::vector<std::string> lines;
  std::vector<plumb::capture::LiveSample> samples;
  double last_t = -INFINITY;
  auto take = [&] {
    for (const auto& l : lines) parser.add_line(l, samples);
    lines.clear();
    for (const auto& s : samples) {
      if (parser.layout() && parser.layout()->has(plumb::io::Role::kTime)) {
        if (!(s.t_s > last_t)) __builtin_trap();  // reversals are dropped, never handed out
        last_t = s.t_s;
      }
    }
    samples.clear();
  };
  for (std::size_t i = 0; i < stream.size(); i += chunk) {
    splitter.feed(stream.substr(i, chunk), lines);
    take();
  }
  if (auto last = splitter.finish()) lines.push_back(*last);
  take();
  parser.finish(samples);
  take();
  if (parser.samples() + parser.bad_lines() + parser.header_lines() > parser.lines())
    __builtin_trap();
  return 0;
}
