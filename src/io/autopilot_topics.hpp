#pragma once
// The messages an autopilot log holds, by name and instance ("sensor_accel:1", "IMU:0"): the
// lookups the ULog and DataFlash readers share when choosing what to read. `Contents` has
// `topics`, each with `name`, `instance`, `messages` and `stage`.

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <string>
#include <vector>

#include "plumb/core/error.hpp"
#include "plumb/io/imu_log.hpp"

namespace plumb::io::autopilot {

struct Named {
  std::string name;
  int instance = -1;  // -1: not given
};

// "sensor_accel:1" -> {sensor_accel, 1}; "IMU" -> {IMU, -1}. `what` names one in the refusal
// ("topic", "message"), `instance` what its instance is ("a multi_id", "a number").
inline Named parse_named(const std::string& text, const std::string& path, const char* what,
                         const char* instance) {
  Named n;
  const auto colon = text.find(':');
  n.name = text.substr(0, colon);
  if (colon != std::string::npos) {
    const std::string tail = text.substr(colon + 1);
    int v = -1;
    auto [p, ec] = std::from_chars(tail.data(), tail.data() + tail.size(), v);
    if (ec != std::errc() || p != tail.data() + tail.size() || v < 0 || v > 255)
      throw InputError(fmt::format("{}: {} '{}': the instance after ':' must be {} 0-255", path,
                                   what, text, instance));
    n.instance = v;
  }
  return n;
}

template <class Contents>
const auto* find(const Contents& c, const std::string& name, int instance) {
  for (const auto& t : c.topics)
    if (t.name == name && (instance < 0 || t.instance == instance)) return &t;
  return static_cast<decltype(&c.topics.front())>(nullptr);
}

template <class Contents>
std::uint64_t count(const Contents& c, const std::string& name, int instance) {
  const auto* t = find(c, name, instance);
  return t ? t->messages : 0;
}

// The sensor messages, "name:instance (count)" each, for a refusal.
template <class Contents>
std::string topic_list(const Contents& c) {
  std::vector<std::string> items;
  for (const auto& t : c.topics)
    if (t.stage != AutopilotStage::kNotAutopilot)
      items.push_back(fmt::format("{}:{} ({})", t.name, t.instance, t.messages));
  return items.empty() ? "none" : fmt::format("{}", fmt::join(items, ", "));
}

// The instance of `name` with the most messages (the lower on a tie), with `partner` the most
// messages that have one of `partner` of the same instance; -1 when there is none.
template <class Contents>
int densest(const Contents& c, const std::string& name, std::uint64_t& n,
            const char* partner = nullptr) {
  int best = -1;
  n = 0;
  for (const auto& t : c.topics) {
    if (t.name != name) continue;
    const std::uint64_t k =
        partner ? std::min(t.messages, count(c, partner, t.instance)) : t.messages;
    if (k > n || (k == n && k > 0 && t.instance < best)) {
      n = k;
      best = t.instance;
    }
  }
  return best;
}

}  // namespace plumb::io::autopilot
