// Planar polygon operations (rvbench/polygon.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>

#include "rvbench/errors.h"
#include "rvbench/polygon.h"

using namespace rvbench;

namespace {
// A crescent: an annular sector of radii 22 and 30 mm over 140 degrees,
// boundary points about 1.5 mm apart. Concave, with its area centroid
// (radius 20.2 mm) outside it, as a short-axis RV section has.
Polygon2 crescent() {
  Polygon2 poly;
  const double a0 = 20 * std::numbers::pi / 180, a1 = 160 * std::numbers::pi / 180;
  const int outer = 70, inner = 52;
  for (int i = 0; i <= outer; ++i) {
    const double a = a0 + (a1 - a0) * i / outer;
    poly.emplace_back(30 * std::cos(a), 30 * std::sin(a));
  }
  for (int i = 0; i <= inner; ++i) {
    const double a = a1 - (a1 - a0) * i / inner;
    poly.emplace_back(22 * std::cos(a), 22 * std::sin(a));
  }
  return poly;
}
}  // namespace

TEST(PolygonClassifier, AgreesWithTheDirectTests) {
  // A crescent section (concave, with a centroid outside) and random queries
  // over and around it, including points on the polygon's vertices.
  const Polygon2 poly = crescent();
  ASSERT_FALSE(point_in_polygon(area_centroid(poly), poly));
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
