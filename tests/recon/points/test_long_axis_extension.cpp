// The stack beyond an end slice from long-axis contours
// (recon/src/points/long_axis_extension.h), on a shape with an exact answer.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "points/long_axis_extension.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

Polygon2 circle(double r, int n = 144) {
  Polygon2 c;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    c.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return c;
}

// Circles of radius 20 at z = 0, 10 and 20 (normal +z), and long-axis
// sections through the axis at the given angles whose region is the
// profile of the true shape: the cylinder up to z = 20, then a cone
// narrowing to radius 10 at z = 30, closed flat there.
ContourStack cylinder_with_cone(const std::vector<double>& angles_deg) {
  ContourStack s;
  for (double z : {0.0, 10.0, 20.0}) {
    StackLayer l;
    l.position_mm = z;
    l.contours.push_back(circle(20));
    s.layers.push_back(l);
  }
  for (double deg : angles_deg) {
    const double a = deg * std::numbers::pi / 180;
    LongAxisSection sec;
    sec.u = Vector3d(std::cos(a), std::sin(a), 0);
    sec.v = Vector3d(0, 0, 1);
    sec.normal = sec.u.cross(sec.v);
    sec.regions.push_back({{-20, -5}, {20, -5}, {20, 20}, {10, 30}, {-10, 30}, {-20, 20}});
    s.long_axis.push_back(sec);
  }
  return s;
}

}  // namespace

TEST(LongAxisExtension, FollowsAConeBeyondTheEndSlice) {
  // Levels 1.5, 3, ..., 9 mm beyond z = 20 (the last at most the 10 mm
  // reach): each a circle of radius 20 - h. Tolerance 0.1 mm: the contour
  // is the zero line of a distance field sampled on a 0.5 mm grid (linear
  // between nodes: exact for the offset of a circle up to its curvature,
  // 0.5^2 / (8 * 10) = 0.003 mm) plus the 144-gon's sag (0.005 mm).
  for (const auto& angles : {std::vector<double>{0, 90}, std::vector<double>{0, 60, 120}}) {
    const auto levels = long_axis_extension(cylinder_with_cone(angles), 2, +1);
    ASSERT_EQ(levels.size(), 6u);
    for (std::size_t i = 0; i < levels.size(); ++i) {
      const double h = 1.5 * static_cast<double>(i + 1);
      EXPECT_NEAR(levels[i].position_mm, 20 + h, 1e-9);
      ASSERT_EQ(levels[i].contours.size(), 1u);
      for (const auto& w : levels[i].contours[0]) EXPECT_NEAR(w.norm(), 20 - h, 0.1) << "h " << h;
    }
  }
}

TEST(LongAxisExtension, AppliesOnlyWhereTheSectionsSayEnough) {
  // Toward z < 0 the sections reach 5 mm beyond the slice at z = 0 (the
  // cylinder goes on): levels of radius 20.
  const auto below = long_axis_extension(cylinder_with_cone({0, 90}), 0, -1);
  ASSERT_EQ(below.size(), 3u);  // 1.5, 3, 4.5
  for (const auto& w : below.back().contours.at(0)) EXPECT_NEAR(w.norm(), 20, 0.1);
  // One section alone does not fix a contour all round: not applied.
  EXPECT_TRUE(long_axis_extension(cylinder_with_cone({0}), 2, +1).empty());
  // No sections, or none reaching a step beyond: not applied.
  EXPECT_TRUE(long_axis_extension(cylinder_with_cone({}), 2, +1).empty());
  LongAxisExtensionParams far;
  far.step_mm = 11;
  EXPECT_TRUE(long_axis_extension(cylinder_with_cone({0, 90}), 2, +1, far).empty());
}

TEST(LongAxisExtension, ASectionThatDoesNotReachTheEndSliceIsNamedAsSuch) {
  // A third section, at 45 deg, whose region stops at z = 15: its line
  // crosses the circle at z = 20 twice with no section end there. That is
  // not a distance: the two ends are counted unmatched, the RMS is over the
  // four matched ends (exact, 0 mm), and the rule does not apply.
  ContourStack s = cylinder_with_cone({0, 90});
  LongAxisSection short_sec = s.long_axis[0];
  const double a = std::numbers::pi / 4;
  short_sec.u = Vector3d(std::cos(a), std::sin(a), 0);
  short_sec.normal = short_sec.u.cross(short_sec.v);
  short_sec.regions = {{{-20, -5}, {20, -5}, {20, 15}, {-20, 15}}};
  s.long_axis.push_back(short_sec);
  EndAgreement agreement;
  EXPECT_TRUE(long_axis_extension(s, 2, +1, {}, &agreement).empty());
  EXPECT_EQ(agreement.ends, 6);
  EXPECT_EQ(agreement.unmatched, 2);
  EXPECT_NEAR(agreement.rms_mm, 0.0, 0.01);
  EXPECT_TRUE(agreement.refused);
  // Without it, everything matches: applied.
  EndAgreement all;
  EXPECT_FALSE(long_axis_extension(cylinder_with_cone({0, 90}), 2, +1, {}, &all).empty());
  EXPECT_EQ(all.unmatched, 0);
  EXPECT_FALSE(all.refused);
}
