// Which stored calibration applies to a recording.

#include <fmt/format.h>

#include <cmath>
#include <ctime>

#include "plumb/core/error.hpp"
#include "plumb/history/store.hpp"

namespace plumb::history {
namespace {

void require_device(const Store& store, const std::string& device) {
  const auto devices = store.devices();
  if (devices.empty()) throw InputError(store.path() + ": the store holds no sessions");
  if (std::find(devices.begin(), devices.end(), device) == devices.end())
    throw InputError(fmt::format("{}: no device '{}' (the store holds {})", store.path(), device,
                                 fmt::join(devices, ", ")));
}

}  // namespace

std::string utc_text(double unix_s) {
  const auto t = static_cast<std::time_t>(std::floor(unix_s));
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  return buf;
}

Session calibration_for(const Store& store, const std::string& device, double unix_s,
                        std::optional<std::int64_t> id) {
  require_device(store, device);
  if (id) {
    Session s = store.session(*id);
    if (s.recording.device != device)
      throw InputError(fmt::format("{}: session {} is of device '{}', not '{}'", store.path(), *id,
                                   s.recording.device, device));
    if (s.refused)
      throw InputError(fmt::format("{}: session {} was refused ({}): it has no calibration",
                                   store.path(), *id, s.reason));
    return s;
  }
  if (auto s = store.for_time(device, unix_s)) return std::move(*s);
  throw InputError(fmt::format(
      "{}: device '{}' has no calibration recorded at or before {} (the recording's time); "
      "name one with its session number",
      store.path(), device, utc_text(unix_s) + " UTC"));
}

double log_time(const std::string& path, const io::ReadOptions& read, std::string* source) {
  const io::ImuLog log = io::read_log(path, read);
  return recording_time(log, path == "-" ? std::vector<std::string>{} : std::vector{path}, source);
}

}  // namespace plumb::history
