// Planar polygon operations (recon/geometry/polygon.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

#include "metrics/core/errors.h"
#include "metrics/quality.h"
#include "metrics/validity.h"
#include "phantom_series.h"
#include "phantoms/phantom.h"
#include "recon/contours/contour_io.h"
#include "recon/geometry/polygon.h"
#include "recon/reconstruct.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector3d;

TEST(PolygonClassifier, AgreesWithTheDirectTests) {
  // A crescent section (concave, with a centroid outside) and random queries
  // over and around it, including points on the polygon's vertices.
  const auto shape = phantoms::make_crescent_rv({});
  const auto loops =
      shape->section(phantoms::Plane::from_normal(Vector3d(0, 0, -10), Vector3d::UnitZ()), 1.5);
  ASSERT_EQ(loops.size(), 1u);
  Polygon2 poly;
  for (const auto& p : loops[0].points) poly.emplace_back(p.x(), p.y());
  Eigen::Vector2d lo = poly[0], hi = poly[0];
  for (const auto& p : poly) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(lo.x() - 5, hi.x() + 5), uy(lo.y() - 5, hi.y() + 5);
  std::vector<Eigen::Vector2d> queries(poly.begin(), poly.end());
  for (int i = 0; i < 20000; ++i) queries.emplace_back(ux(rng), uy(rng));
  for (double margin : {0.0, 0.25, 2.0}) {
    const PolygonClassifier c(poly, margin);
    int near = 0, in = 0;
    for (const auto& q : queries) {
      const double d = distance_to_boundary(q, poly);
      if (margin > 0 && std::abs(d - margin) < 1e-9) continue;  // a rounding tie
      const int expected = margin > 0 && d < margin ? 0 : point_in_polygon(q, poly) ? 1 : -1;
      ASSERT_EQ(c.classify(q), expected) << "margin " << margin << " at " << q.transpose();
      near += expected == 0;
      in += expected == 1;
    }
    EXPECT_GT(in, 1000);  // the queries exercise every answer
    if (margin > 0) {
      EXPECT_GT(near, 100);
    }
  }
  EXPECT_THROW(PolygonClassifier(poly, -1), InvalidInputError);
  EXPECT_THROW(PolygonClassifier(Polygon2(2, Eigen::Vector2d::Zero()), 0), InvalidInputError);
}
