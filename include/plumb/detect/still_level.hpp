#pragma once
/// @file
/// The still decision, one implementation for both detectors: the batch StaticDetector
/// (static_detector.hpp), which sees the whole log at once, and the live session
/// (capture/live_session.hpp), which sees it sample by sample. The still start's windows set
/// a still level, the median of their windowed variance norms; a later window is still while
/// its own variance norm stays within a factor of that level.
///
/// Variances are norms of the per-axis variance over a window, in the sensor's input units
/// squared ([in²]); the floors keep a quantised still sensor, whose variance can be exactly
/// 0, from making every later window look like motion.

#include <vector>

namespace plumb::detect {

/// The still level of a still start [in²]: the median of its windows' variance norms, and at
/// least `floor` [in²] (`floor` alone when there is no window).
double still_level(std::vector<double> window_variances, double floor);

/// True when a window whose variance norm is `window_variance` [in²] is still against
/// `level` [in²]: within `factor` [1] times the level, the level taken as at least `floor`.
bool within_still_level(double window_variance, double level, double factor, double floor = 0.0);

}  // namespace plumb::detect
