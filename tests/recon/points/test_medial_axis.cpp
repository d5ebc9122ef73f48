// Medial axes of planar contours (recon/src/points/medial_axis.h) against analytic shapes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <thread>
#include <unordered_map>

#include "cut/delaunay.h"
#include "cut/graph_cut.h"
#include "metrics/validity.h"
#include "phantom_series.h"
#include "phantoms/phantom.h"
#include "points/cut_planes.h"
#include "points/medial_axis.h"
#include "recon/baselines/disc_summation.h"
#include "recon/contours/contour_io.h"
#include "recon/reconstruct.h"
#include "rvbench/errors.h"
#include "rvbench/polygon.h"
#include "stack/stack.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector2d;
using Eigen::Vector3d;

TEST(MedialAxis, CrescentAxisIsInsideWhileCentroidIsNot) {
  const auto shape = phantoms::make_crescent_rv({});
  const auto loops =
      shape->section(phantoms::Plane::from_normal(Vector3d(0, 0, -10), Vector3d::UnitZ()), 0.5);
  ASSERT_EQ(loops.size(), 1u);
  Polygon2 poly;
  for (const auto& p : loops[0].points) poly.emplace_back(p.x(), p.y());
  EXPECT_FALSE(point_in_polygon(area_centroid(poly), poly));
  const auto axis = medial_axis(poly, 0.5);
  ASSERT_GT(axis.size(), 10u);
  for (const auto& m : axis) {
    EXPECT_TRUE(point_in_polygon(m.point, poly));
    // Each medial point is the centre of an inscribed circle: its radius
    // equals its distance to the boundary within the sampling (0.5 mm).
    EXPECT_NEAR(m.radius_mm, distance_to_boundary(m.point, poly), 0.5);
  }
  EXPECT_TRUE(point_in_polygon(medial_pole(axis).point, poly));
}

TEST(MedialAxis, TipCentreAndElongationOfEllipseAndCrescent) {
  // An ellipse 30 x 12 mm: its thin ends are the two ends of the axis, so
  // their midpoint is the centre (within the 0.5 mm sampling); elongation
  // 2 (a/b - b/a) = 4.2 (the axis ends at the centres of curvature of the
  // vertices, radius b^2/a = 0.4 b, above the 0.2 pruning), within 0.1 for
  // the Voronoi vertices of 0.5 mm boundary samples.
  Polygon2 ellipse;
  for (int i = 0; i < 400; ++i) {
    const double t = 2 * std::numbers::pi * i / 400;
    ellipse.emplace_back(5 + 30 * std::cos(t), -3 + 12 * std::sin(t));
  }
  const auto ae = medial_axis(ellipse, 0.5);
  EXPECT_LT((medial_tip_centre(ae) - Vector2d(5, -3)).norm(), 0.5);
  EXPECT_NEAR(medial_elongation(ae), 4.2, 0.1);
  // A circle: no thin end, the pole; elongation near 0.
  Polygon2 circle;
  for (int i = 0; i < 400; ++i) {
    const double t = 2 * std::numbers::pi * i / 400;
    circle.emplace_back(20 * std::cos(t), 20 * std::sin(t));
  }
  const auto ac = medial_axis(circle, 0.5);
  EXPECT_LT(medial_tip_centre(ac).norm(), 0.5);
  EXPECT_LT(medial_elongation(ac), 0.5);
  // The crescent phantom near its apex: the tip centre lies between the
  // horns, outside the crescent, the pole inside it.
  const auto shape = phantoms::make_crescent_rv({});
  const auto loops =
      shape->section(phantoms::Plane::from_normal(Vector3d(0, 0, -60), Vector3d::UnitZ()), 0.5);
  ASSERT_EQ(loops.size(), 1u);
  Polygon2 crescent;
  for (const auto& p : loops[0].points) crescent.emplace_back(p.x(), p.y());
  const auto ax = medial_axis(crescent, 0.5);
  EXPECT_GT(medial_elongation(ax), 4.0);
  EXPECT_FALSE(point_in_polygon(medial_tip_centre(ax), crescent));
  EXPECT_TRUE(point_in_polygon(medial_pole(ax).point, crescent));
  EXPECT_THROW(medial_tip_centre(ax, 0.0), InvalidInputError);
  EXPECT_THROW(medial_tip_centre({}), InvalidInputError);
}
