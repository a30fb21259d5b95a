#pragma once
/// @file
/// The coverage map of a calibration protocol: 26 gravity directions (the faces, edges and
/// corners of a cube seen from its centre), each pose counted in the cell nearest to its
/// direction.

#include <Eigen/Core>
#include <array>
#include <string>

namespace plumb::capture {

/// Direction cells of the coverage map: 26 unit vectors, in rings from +z down: +z; the
/// eight at 45 deg above the xy plane, by azimuth from +x counter-clockwise; the eight in
/// the xy plane; the eight 45 deg below; -z.
inline constexpr int kCoverageCells = 26;
const std::array<Eigen::Vector3d, kCoverageCells>& coverage_directions();
/// Name of a cell by the body axes that point up: "+Z", "+X+Y", "-X+Y-Z", ...
std::string coverage_cell_name(int cell);
/// The cell nearest to a unit direction.
int coverage_cell_of(const Eigen::Vector3d& direction);

}  // namespace plumb::capture
