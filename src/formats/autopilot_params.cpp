#include "plumb/formats/autopilot_params.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace plumb::formats {
namespace {

constexpr int kMavParamReal32 = 9;
constexpr int kMavParamInt32 = 6;

void check(const AutopilotParam& p) {
  if (!valid_autopilot_param_name(p.name))
    throw std::invalid_argument(fmt::format(
        "autopilot parameter name '{}': expected up to 16 letters, digits or '_'", p.name));
}

std::string header_text(const std::vector<std::string>& header) {
  std::string out;
  for (const auto& line : header) out += line.empty() ? "#\n" : "# " + line + "\n";
  return out;
}

}  // namespace

bool valid_autopilot_param_name(const std::string& name) {
  if (name.empty() || name.size() > 16) return false;
  for (char c : name)
    if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'))
      return false;
  return true;
}

std::string autopilot_value_text(const AutopilotParam& p) {
  if (!std::isfinite(p.value))
    throw std::invalid_argument(fmt::format("{}: the value is not finite", p.name));
  if (p.integer) {
    if (p.value != std::trunc(p.value) || p.value < std::numeric_limits<std::int32_t>::min() ||
        p.value > std::numeric_limits<std::int32_t>::max())
      throw std::invalid_argument(fmt::format("{}: {} is not a 32-bit integer", p.name, p.value));
    return fmt::format("{}", static_cast<std::int64_t>(p.value));
  }
  if (std::fabs(p.value) > std::numeric_limits<float>::max())
    throw std::invalid_argument(fmt::format("{}: {} does not fit a float", p.name, p.value));
  const float f = static_cast<float>(p.value);
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, f);
  return std::string(buf, r.ptr);
}

std::string px4_params_text(const std::vector<AutopilotParam>& params,
                            const std::vector<std::string>& header, int vehicle_id,
                            int component_id) {
  std::string out = header_text(header);
  out += "# Vehicle-Id Component-Id Name Value Type\n";
  for (const auto& p : params) {
    check(p);
    out += fmt::format("{}\t{}\t{}\t{}\t{}\n", vehicle_id, component_id, p.name,
                       autopilot_value_text(p), p.integer ? kMavParamInt32 : kMavParamReal32);
  }
  return out;
}

std::string ardupilot_param_text(const std::vector<AutopilotParam>& params,
                                 const std::vector<std::string>& header) {
  std::string out = header_text(header);
  for (const auto& p : params) {
    check(p);
    out += p.name + "," + autopilot_value_text(p) + "\n";
  }
  return out;
}

}  // namespace plumb::formats
