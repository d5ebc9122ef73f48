// HC smoothing that folds no thin wedge (recon/src/surface/smoothing.h), on the crescent RV whose
// septal insertions are wedges between two ellipsoids.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

#include "crescent_cut.h"
#include "metrics/quality.h"
#include "metrics/validity.h"
#include "metrics/volume.h"
#include "phantom_series.h"
#include "phantoms/phantom.h"
#include "recon/contours/contour_io.h"
#include "recon/reconstruct.h"
#include "rvbench/errors.h"
#include "rvbench/polygon.h"
#include "surface/smoothing.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector3d;
using test_support::crescent_cut;

TEST(Smoothing, CutSurfaceIsValidAndPlainSmoothingFoldsIt) {
  // Why the rules exist: the cut is intersection free, ten plain HC
  // iterations are not (the wedges fold). Without this the tests below
  // would check nothing.
  ASSERT_TRUE(check_validity(crescent_cut()).valid());
  TriangleMesh plain = crescent_cut();
  hc_laplacian_smooth(plain);
  EXPECT_FALSE(self_intersecting_face_pairs(plain).empty());
}

TEST(Smoothing, FixedVerticesKeepTheirPositions) {
  TriangleMesh m = crescent_cut();
  std::vector<std::uint8_t> fixed(m.vertices.size(), 0);
  for (std::size_t i = 0; i < fixed.size(); i += 3) fixed[i] = 1;
  hc_laplacian_smooth(m, {}, fixed);
  int moved = 0;
  for (std::size_t i = 0; i < fixed.size(); ++i) {
    if (fixed[i])
      EXPECT_EQ(m.vertices[i], crescent_cut().vertices[i]) << i;
    else
      moved += m.vertices[i] != crescent_cut().vertices[i];
  }
  EXPECT_GT(moved, static_cast<int>(0.9 * (fixed.size() - fixed.size() / 3)));
  EXPECT_THROW(hc_laplacian_smooth(m, {}, std::vector<std::uint8_t>(3, 0)), InvalidInputError);
}

TEST(Smoothing, IntersectionFreeSmoothingFreezesOnlyTheWedges) {
  TriangleMesh m = crescent_cut();
  const auto r = hc_smooth_intersection_free(m);
  EXPECT_TRUE(self_intersecting_face_pairs(m).empty());
  EXPECT_TRUE(check_validity(m).valid()) << check_validity(m).summary();
  EXPECT_EQ(r.iterations, 10);  // freezing sufficed: no fallback
  EXPECT_GT(r.rounds, 1);
  EXPECT_GT(r.frozen_vertices, 0);
  // The wedges are a small part of the surface (measured: 62 of 12k vertices).
  EXPECT_LT(r.frozen_vertices, static_cast<int>(0.05 * m.vertices.size()));
  int unchanged = 0;
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    unchanged += m.vertices[i] == crescent_cut().vertices[i];
  EXPECT_EQ(unchanged, r.frozen_vertices);
  // The same result again: the frozen set depends only on the mesh.
  TriangleMesh again = crescent_cut();
  hc_smooth_intersection_free(again);
  EXPECT_EQ(again.vertices, m.vertices);
}

TEST(Smoothing, ShrinksTheVolumeAndMovesTheSurfaceLittle) {
  // The cut surface's vertices are the points (on the true surface) and its
  // facets run across the tets between them; HC smoothing moves the
  // vertices off the points toward their neighbours' mean, which on a
  // convex surface is inward. Measured on this frame: volume 150.008 ->
  // 149.806 mL (-0.135 %), area-weighted mean distance of the triangles to
  // the true surface 0.0656 -> 0.0726 mm. Bounds: the volume falls by less
  // than 0.25 % (and falls: a smoothing that inflated would be new), the
  // distance grows by less than 0.015 mm (twice the measured change).
  TriangleMesh m = crescent_cut();
  const auto& truth = test_support::crescent_truth();
  const double v0 = mesh_volume_ml(m), d0 = test_support::mean_face_distance_mm(m, truth);
  hc_smooth_intersection_free(m);
  const double v1 = mesh_volume_ml(m), d1 = test_support::mean_face_distance_mm(m, truth);
  EXPECT_LT(v1, v0);
  EXPECT_GT(v1, v0 * (1 - 0.0025));
  EXPECT_LT(d1, d0 + 0.015);
  RecordProperty("volumes_ml", std::to_string(v0) + " " + std::to_string(v1));
  RecordProperty("face_distance_mm", std::to_string(d0) + " " + std::to_string(d1));
}
