// Signed distance grids and their iso-lines (rvbench/iso_contour.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "rvbench/iso_contour.h"
#include "rvbench/polygon.h"

using namespace rvbench;
using Eigen::Vector2d;

TEST(SignedDistanceGrid, EqualsTheDirectDistanceAndInsideTest) {
  // The grid's nearest-edge search (k-d tree over boundary samples) and its
  // row-by-row inside test must give exactly what distance_to_boundary()
  // and point_in_polygon() give cell by cell: same arithmetic, so equal to
  // the last bit. Shapes: a thin crescent (two sheets 0.3 mm apart at its
  // horns, closer than a cell), a disc beside it, a square with long
  // edges, and a degenerate two-point polygon.
  Polygon2 crescent;
  for (int i = 0; i <= 120; ++i) {
    const double a = -2.6 + 5.2 * i / 120;
    crescent.emplace_back(30 * std::cos(a), 30 * std::sin(a));
  }
  for (int i = 120; i >= 0; --i) {
    const double a = -2.6 + 5.2 * i / 120;
    const double r = 30 - 0.3 - 8 * std::sin(std::numbers::pi * i / 120);
    crescent.emplace_back(r * std::cos(a) + 0.1, r * std::sin(a));
  }
  Polygon2 disc;
  for (int i = 0; i < 40; ++i) {
    const double a = 2 * std::numbers::pi * i / 40;
    disc.emplace_back(45 + 6 * std::cos(a), 6 * std::sin(a));
  }
  const Polygon2 square{{-20, -8}, {-5, -8}, {-5, 8}, {-20, 8}};  // edges 15-16 mm long
  const std::vector<Polygon2> polys{crescent, disc, square, Polygon2{{50, 30}, {52, 31}}};
  for (double h : {0.5, 0.37}) {
    const Vector2d lo(-40, -40), hi(60, 40);
    const ScalarGrid2 g = signed_distance_grid(polys, lo, hi, h);
    int inside = 0;
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const Vector2d q = lo + Vector2d(i * h, j * h);
        double d = 1e300;
        bool in = false;
        for (const auto& p : polys) {
          d = std::min(d, distance_to_boundary(q, p));
          in = in || point_in_polygon(q, p);
        }
        inside += in;
        ASSERT_EQ(g.values[static_cast<std::size_t>(j) * static_cast<std::size_t>(g.nx) +
                           static_cast<std::size_t>(i)],
                  in ? -d : d)
            << "cell " << i << ", " << j << " at h " << h;
      }
    EXPECT_GT(inside, 1000);
  }
}
