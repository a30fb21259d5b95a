// The magnetometer cloud of a live recording: bounded, evenly thinned over the whole stream.

#include "plumb/capture/mag_cloud.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace plumb::capture {
namespace {

TEST(MagCloud, KeepsEveryStrideThReadingOfTheWholeStream) {
  MagCloud c(600);
  for (int i = 0; i < 10000; ++i) {
    c.add(Eigen::Vector3d(i, 0, 0));
    if (i % 7 == 0) c.add(Eigen::Vector3d::Constant(std::nan("")));  // ignored
  }
  EXPECT_EQ(c.seen(), 10000u);
  // The stride doubled until 10000 readings fit in 600: 32, so 313 points, 0, 32, ..., 9984.
  ASSERT_EQ(c.points().size(), 313u);
  for (std::size_t k = 0; k < c.points().size(); ++k)
    EXPECT_EQ(c.points()[k].x(), 32.0 * static_cast<double>(k)) << k;
}

TEST(MagCloud, KeepsEveryReadingWhileThereIsRoom) {
  MagCloud c(600);
  for (int i = 0; i < 600; ++i) c.add(Eigen::Vector3d(i, 1, 2));
  ASSERT_EQ(c.points().size(), 600u);
  EXPECT_EQ(c.points().back().x(), 599.0);
}

}  // namespace
}  // namespace plumb::capture
