#pragma once
// The independent ULog reader's view of a file: @foxglove/ulog (npm, MIT), run through
// tests/ulog/dump_ulog.js, one message of a sensor topic per line.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "support/test_support.hpp"

namespace plumb::io {

// One message as `name=value` pairs, keyed by "topic instance".
struct Dumped {
  std::string key;
  std::vector<std::pair<std::string, std::string>> fields;
};

inline std::string node_modules() {
  return std::string(PLUMB_SOURCE_DIR) + "/tests/bags/node_modules/@foxglove/ulog";
}

// Runs the independent reader; empty with `why` set when it cannot run.
inline std::vector<Dumped> dump_with_foxglove(const std::string& file, std::string& why) {
  if (std::system("node --version > /dev/null 2>&1") != 0) {
    why = "node is not installed";
    return {};
  }
  if (!std::filesystem::exists(node_modules())) {
    why = "@foxglove/ulog is not installed (npm ci --prefix tests/bags)";
    return {};
  }
  test::TempDir tmp;
  const std::string out = tmp.path("dump.txt");
  const std::string cmd = "node " + std::string(PLUMB_SOURCE_DIR) + "/tests/ulog/dump_ulog.js '" +
                          file + "' > '" + out + "'";
  if (std::system(cmd.c_str()) != 0) {
    why = "dump_ulog.js failed on " + file;
    return {};
  }
  std::vector<Dumped> msgs;
  std::ifstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string topic, inst, kv;
    words >> topic >> inst;
    Dumped d{topic + " " + inst, {}};
    while (words >> kv) {
      const auto eq = kv.find('=');
      d.fields.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    }
    msgs.push_back(std::move(d));
  }
  return msgs;
}

}  // namespace plumb::io
