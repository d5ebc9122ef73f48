// The cut's terminal constraints (recon/src/cut/terminals.h) against the region
// the contours describe: an L-shaped prism (cut_fixture.h).
#include <gtest/gtest.h>

#include "cut/terminals.h"
#include "cut_fixture.h"

using namespace rvbench;
using namespace rvbench::recon;
using test_support::outside_prism_mm;
using test_support::prism_cut;
using test_support::tet_centroid;

TEST(Terminals, SourceTetsLieInsideTheContouredPrismAndSinkTetsOutside) {
  const auto& c = prism_cut();
  const Terminals t = assign_terminals(c.points, c.domain, c.mesh, GraphCutParams{});
  const std::size_t T = c.mesh.tets.size();
  ASSERT_EQ(t.fixed.size(), T);
  int source = 0, sink = 0;
  for (std::size_t i = 0; i < T; ++i) {
    bool box = false;
    for (int v : c.mesh.tets[i])
      box = box || c.domain.plane[static_cast<std::size_t>(v)] == kBoxPointPlane;
    EXPECT_EQ(t.box_tet[i] != 0, box);
    if (box) {
      EXPECT_EQ(t.fixed[i], -1);
    }
    // A tet held inside has its face or its cross-sections' centroids inside
    // the contours; its corners lie on them, one layer (1.5 mm) apart at
    // most, so its centroid lies within that of the prism. A tet held
    // outside likewise, within that of the outside.
    const Eigen::Vector3d x = tet_centroid(c, i);
    if (t.fixed[i] > 0) {
      ++source;
      EXPECT_LT(outside_prism_mm(x), 1.5) << "tet " << i;
    }
    if (t.fixed[i] < 0 && !box) {
      ++sink;
      EXPECT_LT(test_support::inside_prism_mm(x), 1.5) << "tet " << i;
    }
    // Deep in the notch (outside the contours, inside their convex hull)
    // nothing is held inside.
    if (x.x() > 0 && x.y() > 0 && x.z() > 1 && x.z() < 23) {
      EXPECT_LE(t.fixed[i], 0) << "tet " << i;
    }
    // Six times the volume, by the triple product.
    const auto& q = c.mesh.tets[i];
    const Eigen::Vector3d& a = c.domain.points[static_cast<std::size_t>(q[0])];
    const double six =
        std::abs((c.domain.points[static_cast<std::size_t>(q[1])] - a)
                     .dot((c.domain.points[static_cast<std::size_t>(q[2])] - a)
                              .cross(c.domain.points[static_cast<std::size_t>(q[3])] - a)));
    EXPECT_DOUBLE_EQ(t.six_volume[i], six);
  }
  EXPECT_GT(source, 0);
  EXPECT_GT(sink, 0);
  // The measured planes hold tets inside: each such tet names a contour of a measured plane.
  int held = 0;
  for (std::size_t i = 0; i < T; ++i)
    if (t.held_by_measured[i] >= 0) {
      ++held;
      EXPECT_GT(t.fixed[i], 0);
      EXPECT_TRUE(
          c.points.planes[static_cast<std::size_t>(plane_of_contour_id(t.held_by_measured[i]))]
              .measured);
    }
  EXPECT_GT(held, 0);
}

TEST(Terminals, AWiderMarginLeavesMoreTetsFree) {
  const auto& c = prism_cut();
  GraphCutParams wide;
  wide.between_plane_margin_mm = 2.0;
  const Terminals narrow_t = assign_terminals(c.points, c.domain, c.mesh, GraphCutParams{});
  const Terminals wide_t = assign_terminals(c.points, c.domain, c.mesh, wide);
  auto free_count = [](const Terminals& t) {
    return std::count(t.fixed.begin(), t.fixed.end(), 0);
  };
  EXPECT_GT(free_count(wide_t), free_count(narrow_t));
}
