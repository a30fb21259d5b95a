#pragma once
// The independent DataFlash decoder's view of a file: tests/dataflash/dataflash_dump.py
// (Python's struct, written from the format's documentation), one IMU, ACC, GYR, MAG or PARM
// message per line.

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.hpp"

namespace plumb::io::python_decoder {

// One line of the independent decoder: the message name and label=value pairs.
struct Decoded {
  std::string name;
  std::map<std::string, std::string> fields;
};

inline std::vector<Decoded> decode_with_python(const std::string& bin, std::string& why) {
  if (std::system("python3 --version > /dev/null 2>&1") != 0) {
    why = "python3 is not installed";
    return {};
  }
  test::TempDir tmp;
  const std::string out = tmp.path("dump.txt");
  const std::string cmd = "python3 " + std::string(PLUMB_SOURCE_DIR) +
                          "/tests/dataflash/dataflash_dump.py '" + bin + "' > '" + out + "'";
  if (std::system(cmd.c_str()) != 0) {
    why = "dataflash_dump.py failed on " + bin;
    return {};
  }
  std::vector<Decoded> lines;
  std::ifstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    Decoded d;
    words >> d.name;
    std::string kv;
    while (words >> kv) {
      const auto eq = kv.find('=');
      d.fields[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    lines.push_back(std::move(d));
  }
  return lines;
}

inline const std::string& field(const Decoded& d, const std::string& name) {
  static const std::string none = "(absent)";
  const auto it = d.fields.find(name);
  return it == d.fields.end() ? none : it->second;
}

// The decoder's text of a value against a double, exactly (repr() round-trips a double).
inline bool same(const std::string& text, double v) {
  if (std::isnan(v)) return text == "nan";
  return std::strtod(text.c_str(), nullptr) == v;
}

}  // namespace plumb::io::python_decoder
