#include "plumb/capture/live_session_options.hpp"

namespace plumb::capture {

bool LiveSessionOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* why) {
    if (error != nullptr) *error = why;
    return false;
  };
  if (!(still_start_s > 0)) return bad("still_start_s must be positive");
  if (!(window_s > 0)) return bad("window_s must be positive");
  if (!(still_factor > 1)) return bad("still_factor must exceed 1");
  if (!(min_hold_s > window_s / 2)) return bad("min_hold_s must exceed half the window");
  if (!(merge_angle_deg >= 0)) return bad("merge_angle_deg must not be negative");
  if (min_poses < 1) return bad("min_poses must be at least 1");
  if (!(min_coverage >= 0 && min_coverage <= 1)) return bad("min_coverage must be in [0, 1]");
  if (!(min_rotation_deg >= 0)) return bad("min_rotation_deg must not be negative");
  if (fit_every < 1) return bad("fit_every must be at least 1");
  return fit.IsValid(error);
}

}  // namespace plumb::capture
