#pragma once
/// @file
/// The calibration history as text (what `plumb history` prints): each device's sessions,
/// each parameter group's values with their sigmas, the repeatability and the drift, and
/// across devices the spread of each parameter over units.

#include <string>
#include <vector>

#include "plumb/history/repeatability.hpp"

namespace plumb::report {

/// One device: its sessions, its parameters by session, repeatability and drift.
std::string device_history_text(const history::DeviceHistory& device,
                                const history::HistoryOptions& options);

/// The spread of each parameter over units (history::unit_spread).
std::string unit_spread_text(const std::vector<history::ParameterSpread>& spread,
                             std::size_t devices);

}  // namespace plumb::report
