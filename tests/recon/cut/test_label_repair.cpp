// The labels made a clean ball (recon/src/cut/label_repair.h): one closed
// genus-0 manifold, parts apart from it dropped and measured, an empty cut
// an error.
#include <gtest/gtest.h>

#include "cut/cut_surface.h"
#include "cut/dual_graph.h"
#include "cut/label_repair.h"
#include "cut_fixture.h"
#include "metrics/validity.h"
#include "metrics/volume.h"
#include "rvbench/errors.h"

using namespace rvbench;
using namespace rvbench::recon;
using test_support::prism_cut;

namespace {
struct Cut {
  Terminals terminals;
  std::unique_ptr<DualGraph> graph;
  MinCut cut;
};
Cut min_cut() {
  const auto& c = prism_cut();
  Cut out;
  out.terminals = assign_terminals(c.points, c.domain, c.mesh, GraphCutParams{});
  out.graph = std::make_unique<DualGraph>(c.domain, c.mesh, out.terminals, 1.0);
  out.cut = solve_min_cut(*out.graph, out.terminals);
  return out;
}
}  // namespace

TEST(LabelRepair, TheResultIsAClosedGenusZeroManifoldNearThePrismVolume) {
  const auto& c = prism_cut();
  Cut m = min_cut();
  const LabelRepair r = repair_labels(c.points, c.domain, c.mesh, m.terminals, *m.graph,
                                      m.cut.inside, GraphCutParams{});
  const TriangleMesh surface = extract_cut_surface(c.mesh, r.inside, c.domain.points);
  const MeshValidity v = check_validity(surface);
  EXPECT_TRUE(v.valid()) << v.summary();
  EXPECT_EQ(v.genus, 0);
  EXPECT_EQ(v.components, 1);
  // The L-prism holds (20 x 8 + 8 x 12) mm^2 x 24 mm = 6144 mm^3; the cut
  // follows the contours within the 0.25 mm band of the terminals.
  const double perimeter = 80, length = 24;
  EXPECT_NEAR(mesh_volume_ml(surface), 6.144, perimeter * length * 0.25 / 1000);
  EXPECT_EQ(r.stats.dropped_inside_ml, 0);
  EXPECT_FALSE(r.stats.repair_filled_held);
}

TEST(LabelRepair, AnInsidePartApartFromTheSurfaceIsDroppedAndMeasured) {
  const auto& c = prism_cut();
  Cut m = min_cut();
  // One free outside tet far from the prism (not touching the inside) set inside.
  std::vector<std::uint8_t> labels = m.cut.inside;
  std::size_t lone = labels.size();
  for (std::size_t t = 0; t < labels.size() && lone == labels.size(); ++t) {
    if (labels[t] || m.terminals.box_tet[t]) continue;
    bool touches = false;
    for (int n : c.mesh.neighbors[t])
      touches = touches || (n >= 0 && labels[static_cast<std::size_t>(n)]);
    if (!touches && test_support::outside_prism_mm(test_support::tet_centroid(c, t)) > 3) lone = t;
  }
  ASSERT_LT(lone, labels.size());
  labels[lone] = 1;
  const LabelRepair r =
      repair_labels(c.points, c.domain, c.mesh, m.terminals, *m.graph, labels, GraphCutParams{});
  EXPECT_EQ(r.inside[lone], 0);
  EXPECT_NEAR(r.stats.dropped_inside_ml, m.terminals.six_volume[lone] / 6 / 1000, 1e-12);
  EXPECT_TRUE(r.dropped_plane_positions_mm.empty());  // it held no measured contour
}

TEST(LabelRepair, AnEmptyCutIsAnError) {
  const auto& c = prism_cut();
  Cut m = min_cut();
  const std::vector<std::uint8_t> none(m.cut.inside.size(), 0);
  EXPECT_THROW(
      repair_labels(c.points, c.domain, c.mesh, m.terminals, *m.graph, none, GraphCutParams{}),
      AlgorithmError);
}
