#include "stored_calibration.hpp"

#include <fmt/format.h>

#include <limits>
#include <optional>

#include "common.hpp"
#include "plumb/history/store.hpp"
#include "plumb/report/history_summary.hpp"

namespace plumb::cli {
namespace {

std::string which(const history::Session& s) {
  return fmt::format("calibration: session {} of {} (recorded {} UTC, {})", s.id,
                     s.recording.device, history::utc_text(s.recording.recorded_unix_s),
                     s.recording.log_name);
}

std::optional<std::int64_t> session_of(const StoreChoice& c) {
  return c.session > 0 ? std::optional<std::int64_t>(c.session) : std::nullopt;
}

}  // namespace

void StoreChoice::add_to(CLI::App& app, const std::string& by_default) {
  auto* store = app.add_option("--store", path, "Take the calibration from this calibration store");
  app.add_option("--device", device, "The device whose calibration to take (with --store)")
      ->needs(store);
  app.add_option("--session", session, "This session of the store (default: " + by_default + ")")
      ->needs(store)
      ->check(CLI::PositiveNumber);
  if (auto* cal = app.get_option_no_throw("calibration")) cal->required(false);
  if (auto* cal = app.get_option_no_throw("CALIBRATION")) cal->required(false);
}

models::ImuCalibration StoreChoice::calibration_for_log(const std::string& log,
                                                        const io::ReadOptions& read,
                                                        bool quiet) const {
  if (device.empty()) throw CLI::RequiredError("--device (with --store)");
  const history::Store store(path, history::Store::Access::kRead);
  std::string source;
  const double t = session_of(*this) ? 0.0 : history::log_time(log, read, &source);
  const auto s = history::calibration_for(store, device, t, session_of(*this));
  note(quiet, session_of(*this) ? which(s)
                                : fmt::format("{}: the latest before the log's time, {} UTC ({})",
                                              which(s), history::utc_text(t), source));
  return *s.calibration;
}

models::ImuCalibration StoreChoice::latest(bool quiet) const {
  if (device.empty()) throw CLI::RequiredError("--device (with --store)");
  const history::Store store(path, history::Store::Access::kRead);
  const auto s = history::calibration_for(store, device, std::numeric_limits<double>::infinity(),
                                          session_of(*this));
  note(quiet, session_of(*this) ? which(s) : which(s) + ": the latest");
  return *s.calibration;
}

}  // namespace plumb::cli
