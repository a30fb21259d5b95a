#pragma once
// The run's diagnostics as res.diagnostics gives them. Until calib::CalibrationResult carries
// its own `diagnostics` (every note and warning of the run, in order, each with its code), they
// are made here from its notes and warnings: code "other", the sensor whichever stage's list
// holds the line. When the field exists this function becomes `return r.diagnostics;`.

#include <algorithm>

#include "plumb/calib/pipeline.hpp"
#include "plumb/core/diagnostic.hpp"

namespace plumb::python {

inline Diagnostics diagnostics_of(const calib::CalibrationResult& r) {
  auto holds = [](const std::vector<std::string>& lines, const std::string& m) {
    return std::find(lines.begin(), lines.end(), m) != lines.end();
  };
  auto sensor_of = [&](const std::string& m) {
    if (r.accel && (holds(r.accel->notes, m) || holds(r.accel->fit.warnings, m)))
      return Sensor::kAccel;
    if (r.gyro && (holds(r.gyro->notes, m) || holds(r.gyro->warnings, m))) return Sensor::kGyro;
    if (r.mag && (holds(r.mag->notes, m) || holds(r.mag->warnings, m))) return Sensor::kMag;
    return Sensor::kLog;
  };
  Diagnostics out;
  for (const auto* lines : {&r.notes, &r.warnings})
    for (const auto& m : *lines)
      out.push_back({DiagnosticCode::kOther,
                     lines == &r.notes ? Severity::kNote : Severity::kWarning,
                     sensor_of(m),
                     m,
                     {}});
  return out;
}

}  // namespace plumb::python
