#pragma once
// The Allan deviation panel of one sensor, shared by the SVG plot (adev_plot.cpp) and the
// HTML report.

#include <string>
#include <vector>

#include "plumb/noise/noise_analysis.hpp"

namespace plumb::report {

/// Draws the curves of `axes` (the axes of one sensor) log-log into the rectangle
/// (x, y, width, height) of an open SVG document `out`: each measured point with its
/// confidence interval, the fitted model as a line, and with `read_offs` the slope-line
/// read-off points (N at slope −1/2, B at the minimum, K at slope +1/2) ringed and labelled.
void draw_adev_panel(std::string& out, const std::vector<const noise::AxisNoise*>& axes,
                     const std::string& title, double x, double y, double width, double height,
                     bool read_offs);

}  // namespace plumb::report
