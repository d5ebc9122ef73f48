// The cut's vertices (recon/src/cut/cut_domain.h): near-duplicate points merged in input order.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

#include "cut/graph_cut.h"
#include "frame_stages.h"
#include "metrics/quality.h"
#include "metrics/validity.h"
#include "phantom_series.h"
#include "phantoms/phantom.h"
#include "recon/contours/contour_io.h"
#include "recon/reconstruct.h"
#include "rvbench/errors.h"
#include "rvbench/polygon.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector3d;

TEST(CutDomain, NearDuplicatePointsAreMergedInInputOrder) {
  // An ellipsoid frame's point set with copies appended: one exactly on a
  // point, one 0.6 tolerances off another, and a chain 0.6 and 1.2
  // tolerances off a third (the second link is within the tolerance of the
  // first copy, which is dropped, but not of the point it copies, so it
  // stays). The cut must be that of the original set plus the last link.
  const auto series = test_support::exact_series("ellipsoid");
  const auto sets = frame_point_sets(series.contours, 0);
  const DensePointSet& original = sets.at(0);
  const GraphCutParams params;
  const double tol = params.merge_tolerance_mm;
  const std::size_t n = original.points.size();
  auto with = [&](DensePointSet set, std::size_t of, const Vector3d& offset) {
    set.points.push_back(original.points[of] + offset);
    set.kinds.push_back(original.kinds[of]);
    set.plane_of_point.push_back(original.plane_of_point[of]);
    return set;
  };
  DensePointSet copies = with(original, n / 7, Vector3d::Zero());
  copies = with(copies, n / 3, Vector3d(0.6 * tol, 0, 0));
  copies = with(copies, n / 2, Vector3d(0, 0, 0.6 * tol));
  copies = with(copies, n / 2, Vector3d(0, 0, 1.2 * tol));
  const GraphCutResult merged = graph_cut_surface(copies, params);
  const GraphCutResult expected =
      graph_cut_surface(with(original, n / 2, Vector3d(0, 0, 1.2 * tol)), params);
  EXPECT_TRUE(check_validity(merged.surface).valid());
  EXPECT_EQ(merged.stats.tetrahedra, expected.stats.tetrahedra);
  EXPECT_EQ(merged.surface.vertices, expected.surface.vertices);
  EXPECT_EQ(merged.surface.triangles, expected.surface.triangles);
  // With no tolerance the exact copy reaches TetGen, which merges it itself.
  GraphCutParams none = params;
  none.merge_tolerance_mm = 0;
  EXPECT_THROW(graph_cut_surface(copies, none), AlgorithmError);
}
