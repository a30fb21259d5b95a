#pragma once
/// @file
/// One rule for a gap in a log's timestamps: a step is a gap when it is longer than both
/// `factor` times the log's typical step (its median step, or a streaming reader's mean step so
/// far) and `floor_s`. The stages differ only in how much a gap costs them, so each has its own
/// factor and floor, here side by side:
///
///   - reading warns of gaps that a user should know about (20 steps, 50 ms);
///   - a motion of the gyroscope's fit is integrated through a cubic over the four nearest
///     samples: across 5 missing steps (and 20 ms) the rotation is guessed, not measured, so
///     the motion is left out;
///   - the Allan deviation needs evenly sampled data: a gap of 25 steps (and 250 ms) is cut
///     out or refused;
///   - still detection refuses a jump of 10 s (the sensor may have moved unseen), a step it
///     takes as an absolute limit (factor 0).

#include <algorithm>
#include <cstddef>
#include <vector>

namespace plumb {

struct GapRule {
  double factor = 20.0;   ///< × the typical step [1]
  double floor_s = 0.05;  ///< and at least this long [s]

  /// The longest step that is not a gap [s].
  [[nodiscard]] constexpr double limit_s(double typical_step_s) const {
    return std::max(factor * typical_step_s, floor_s);
  }
  [[nodiscard]] constexpr bool is_gap(double step_s, double typical_step_s) const {
    return step_s > limit_s(typical_step_s);
  }
};

inline constexpr GapRule kReadWarningGap{20.0, 0.05};
inline constexpr GapRule kMotionGap{5.0, 0.02};
inline constexpr GapRule kAllanGap{25.0, 0.25};

/// The median step of increasing timestamps `t_s` [s], from at most `max_steps` steps spread
/// evenly over the log (0: every step); 0 with fewer than two timestamps.
double median_step_s(const std::vector<double>& t_s, std::size_t max_steps = 0);

}  // namespace plumb
