#pragma once
/// @file
/// The calibration history as an HTML report (`plumb history --report history.html`): each
/// parameter over the sessions' recording times with its 2-sigma band, the repeatability of
/// each group as a table, and the sessions that drifted as warnings. Drawn by html_report.hpp.

#include <string>
#include <vector>

#include "plumb/history/repeatability.hpp"
#include "plumb/report/html_report.hpp"

namespace plumb::report {

/// The report of `devices` read from the store at `store_path`.
ReportData history_report(const std::vector<history::DeviceHistory>& devices,
                          const history::HistoryOptions& options, const std::string& store_path);

}  // namespace plumb::report
