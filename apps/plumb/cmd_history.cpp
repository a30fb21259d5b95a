// plumb history: the sessions of a calibration store (plumb/history/store.hpp), their
// repeatability and drift, and across devices the spread of each parameter over units.

#include <fmt/format.h>

#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "plumb/core/error.hpp"
#include "plumb/history/repeatability.hpp"
#include "plumb/history/store.hpp"
#include "plumb/report/history_report.hpp"
#include "plumb/report/history_summary.hpp"
#include "registry_flags.hpp"
#include "report_output.hpp"

namespace plumb::cli {
namespace {

struct HistoryArgs {
  std::string store, device;
  bool all = false;
  history::HistoryOptions options;
  ReportOutput report;
};

void run(const HistoryArgs& a) {
  require_valid(a.options, "history");
  if (a.report.wanted()) check_files({a.store}, {{"the report", a.report.path()}});
  auto report_file = a.report.open({a.store});
  const history::Store store(a.store, history::Store::Access::kRead);
  const auto devices = store.devices();
  if (devices.empty()) throw InputError(a.store + ": the store holds no sessions");
  std::vector<history::DeviceHistory> histories;
  if (!a.device.empty())
    histories.push_back(history::device_history(store, a.device, a.options));
  else
    for (const auto& d : devices) histories.push_back(history::device_history(store, d, a.options));
  std::size_t sessions = 0;
  for (const auto& h : histories) sessions += h.sessions.size();
  fmt::print("plumb {} history\nstore {}: {} device{}, {} session{} shown (schema {})\n",
             PLUMB_VERSION, a.store, histories.size(), histories.size() == 1 ? "" : "s", sessions,
             sessions == 1 ? "" : "s", history::kSchemaVersion);
  if (a.all)
    fmt::print("\n{}", report::unit_spread_text(history::unit_spread(histories), histories.size()));
  for (const auto& h : histories) fmt::print("\n{}", report::device_history_text(h, a.options));
  if (report_file) {
    report::ReportData data = report::history_report(histories, a.options, a.store);
    data.command = command_line();
    a.report.write(std::move(report_file), data, false);
  }
}

}  // namespace

void add_history(CLI::App& app) {
  auto a = std::make_shared<HistoryArgs>();
  auto* sub = app.add_subcommand(
      "history", "A calibration store's sessions: repeatability, drift, spread over units");
  sub->add_option("STORE", a->store, "Calibration store (calibrate --store)")->required();
  auto* device = sub->add_option("--device", a->device, "Only this device's sessions");
  sub->add_flag("--all", a->all, "Every device, and each parameter's spread over units")
      ->excludes(device);
  add_registry_group(*sub, a->options, options::history_registry(), "history");
  a->report.add_to(*sub);
  sub->callback([a] { run(*a); });
}

}  // namespace plumb::cli
