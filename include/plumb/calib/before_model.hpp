#pragma once
/// @file
/// What a fit's "before" residuals are of: every sensor's summary compares its calibration
/// with the least a user would otherwise do with the raw readings.

#include <string_view>

namespace plumb::calib {

/// What "before calibration" means for a sensor's residuals.
enum class BeforeModel {
  kIdentity,   ///< the raw readings as they are (already in physical units)
  kSphereFit,  ///< raw counts: an offset and one scale, the least that makes counts physical
  kScaleOnly,  ///< raw counts: one scale with the axes' signs (the gyroscope's start)
};

/// "identity", "sphere fit", "scale only".
std::string_view to_string(BeforeModel b);

}  // namespace plumb::calib
