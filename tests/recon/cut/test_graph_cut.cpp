// The graph cut (recon/src/cut/graph_cut.h): the flow is the energy of the surface it cuts.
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

// The flow is the energy of the cut: on the ellipsoid, where no repair or
// fill changes the labels (checked), the surface is the cut, and
// sum over its facets of (d + alpha) * area, with d the distance from the
// facet's centroid to the nearest dense point (brute force here), equals
// the maximum flow. Tolerance 1e-9 relative (about 1e-5 mm^3 here): the
// flow is a sum of augmentations in doubles, this a sum over facets, each
// exact to about 1e-16 relative per term. A cut that left out a crossed
// edge, or weighed a facet otherwise, would miss by whole facets (more
// than 1e-3 mm^3).
TEST(GraphCut, FlowIsTheEnergyOfTheCutSurface) {
  const auto series = test_support::exact_series("ellipsoid");
  const auto sets = frame_point_sets(series.contours, 0);
  ASSERT_EQ(sets.size(), 1u);
  const GraphCutParams params;
  const GraphCutResult r = graph_cut_surface(sets[0], params);
  ASSERT_EQ(r.stats.repair.repaired_tets, 0);
  ASSERT_EQ(r.stats.repair.tunnel_tets, 0);
  ASSERT_EQ(r.stats.repair.handle_cut_tets, 0);
  double energy = 0;
  for (const auto& t : r.surface.triangles) {
    const Vector3d& a = r.surface.vertices[static_cast<std::size_t>(t[0])];
    const Vector3d& b = r.surface.vertices[static_cast<std::size_t>(t[1])];
    const Vector3d& c = r.surface.vertices[static_cast<std::size_t>(t[2])];
    const Vector3d centroid = (a + b + c) / 3.0;
    double d2 = std::numeric_limits<double>::infinity();
    for (const auto& q : sets[0].points) d2 = std::min(d2, (q - centroid).squaredNorm());
    energy += (std::sqrt(d2) + params.alpha_mm) * 0.5 * (b - a).cross(c - a).norm();
  }
  EXPECT_GT(energy, 1000.0);
  EXPECT_NEAR(r.stats.flow, energy, 1e-9 * energy);
  // Edges between two tets held to one terminal (most of the padded box)
  // are left out of the graph: fewer edges than tets, against about two
  // interior facets per tet.
  EXPECT_LT(r.stats.graph_edges, r.stats.tetrahedra);
  EXPECT_GT(r.stats.graph_edges, static_cast<int>(r.surface.triangles.size()));
}
