// The Delaunay backends (recon/src/cut/delaunay.h): the same labelling problem, and thread safety.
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
#include "frame_stages.h"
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

TEST(Delaunay, BackendsGiveTheSameLabellingProblem) {
  const auto series = test_support::exact_series("ellipsoid");
  ReconParams p;
  const auto a = reconstruct_frame(series.contours, 0, p);
  p.cut.backend = DelaunayBackend::Cgal;
  const auto b = reconstruct_frame(series.contours, 0, p);
  // Same points, same Delaunay (up to co-spherical ties): volumes agree closely.
  EXPECT_NEAR(a.groups[0].volume_cut_ml, b.groups[0].volume_cut_ml,
              0.002 * a.groups[0].volume_cut_ml);
}

// TetGen keeps global state per call (among it its predicates' static
// filter bounds, set from the call's bounding box): two calls at once on
// point sets of different extent gave other tetrahedra than either alone,
// or aborted on an assertion inside TetGen. rvbench recon --jobs and study
// runs tetrahedralise frames concurrently; both backends must give each
// call's own result. (Without the serialisation, 5 rounds here differed or
// aborted every time on this machine; a race cannot be forced, so this test
// can only fail when the calls are unsafe, never pass a safe build by luck.)
TEST(Delaunay, ConcurrentDelaunayCallsGiveTheirOwnResult) {
  const auto series = test_support::exact_series("crescent-rv");
  const auto big = frame_point_sets(series.contours, 0).at(0).points;
  std::vector<Eigen::Vector3d> small;
  for (const auto& x : big) small.push_back(0.05 * x + Eigen::Vector3d(3, -2, 1));
  for (DelaunayBackend backend : {DelaunayBackend::TetGen, DelaunayBackend::Cgal}) {
    SCOPED_TRACE(to_string(backend));
    const TetMesh ref_big = delaunay_tetrahedralize(big, backend),
                  ref_small = delaunay_tetrahedralize(small, backend);
    int differ_big = 0, differ_small = 0;
    for (int round = 0; round < 5; ++round) {
      TetMesh a, b;
      std::thread other([&] {
        for (int k = 0; k < 2; ++k) b = delaunay_tetrahedralize(small, backend);
      });
      a = delaunay_tetrahedralize(big, backend);
      other.join();
      differ_big += a.tets != ref_big.tets || a.neighbors != ref_big.neighbors;
      differ_small += b.tets != ref_small.tets || b.neighbors != ref_small.neighbors;
    }
    EXPECT_EQ(differ_big, 0);
    EXPECT_EQ(differ_small, 0);
  }
}
