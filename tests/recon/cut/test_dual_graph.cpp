// The dual graph and its minimum cut (recon/src/cut/dual_graph.h): capacities
// against a brute-force nearest-point search, and the max-flow/min-cut
// theorem (the flow equals the energy of the labelling it leaves).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cut/dual_graph.h"
#include "cut_fixture.h"
#include "rvbench/errors.h"

using namespace rvbench;
using namespace rvbench::recon;
using test_support::prism_cut;

namespace {
double brute_force_distance(const CutDomain& d, const Eigen::Vector3d& x) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < d.data_count; ++i) best = std::min(best, (d.points[i] - x).norm());
  return best;
}
}  // namespace

TEST(DualGraph, CapacitiesAreDistancePlusAlphaTimesArea) {
  const auto& c = prism_cut();
  const Terminals t = assign_terminals(c.points, c.domain, c.mesh, GraphCutParams{});
  constexpr double alpha = 1.5;
  DualGraph g(c.domain, c.mesh, t, alpha);
  const auto& facets = g.facets();
  // Every interior face once: 4 T faces, minus the hull's, counted from both sides.
  std::size_t interior = 0;
  for (const auto& n : c.mesh.neighbors)
    for (int k : n) interior += k >= 0;
  ASSERT_EQ(facets.size(), interior / 2);
  int checked = 0;
  for (std::size_t i = 0; i < facets.size(); i += 7) {
    const DualFacet& f = facets[i];
    EXPECT_EQ(f.held,
              t.fixed[static_cast<std::size_t>(f.t)] != 0 &&
                  t.fixed[static_cast<std::size_t>(f.t)] == t.fixed[static_cast<std::size_t>(f.n)]);
    if (f.held) {
      EXPECT_TRUE(std::isnan(g.capacity(i)));
      continue;
    }
    // The grid and the k-d tree are exact: the brute-force search agrees to rounding.
    const double expected = (brute_force_distance(c.domain, f.centroid) + alpha) * f.area;
    EXPECT_NEAR(g.capacity(i), expected, 1e-12 * expected) << "facet " << i;
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(DualGraph, TheMaximumFlowIsTheEnergyOfTheMinimumCut) {
  const auto& c = prism_cut();
  const Terminals t = assign_terminals(c.points, c.domain, c.mesh, GraphCutParams{});
  DualGraph g(c.domain, c.mesh, t, 1.0);
  const MinCut cut = solve_min_cut(g, t);
  ASSERT_EQ(cut.inside.size(), c.mesh.tets.size());
  // The terminals hold.
  for (std::size_t i = 0; i < t.fixed.size(); ++i) {
    if (t.fixed[i] != 0) {
      EXPECT_EQ(cut.inside[i], t.fixed[i] > 0 ? 1 : 0);
    }
  }
  // Max-flow equals min-cut: the energy of the labels is the flow, to the
  // solver's rounding (sums of about 1e5 terms).
  EXPECT_NEAR(g.energy(cut.inside), cut.flow, 1e-9 * cut.flow);
  // Any other labelling that keeps the terminals costs at least as much:
  // flipping any one free tet next to the cut (a face neighbour on the other
  // side), where a wrong capacity or a cut that is not minimal would show
  // first. Up to 300 of them, each alone.
  int flipped = 0;
  for (std::size_t i = 0; i < t.fixed.size() && flipped < 300; ++i) {
    if (t.fixed[i] != 0) continue;
    bool next_to_cut = false;
    for (int n : c.mesh.neighbors[i])
      next_to_cut |= n >= 0 && cut.inside[static_cast<std::size_t>(n)] != cut.inside[i];
    if (!next_to_cut) continue;
    std::vector<std::uint8_t> other = cut.inside;
    other[i] ^= 1;
    EXPECT_GE(g.energy(other), cut.flow * (1 - 1e-9)) << "tet " << i;
    ++flipped;
  }
  EXPECT_GT(flipped, 20);
  int counted = 0;
  for (auto f : t.fixed) counted += f != 0;
  EXPECT_EQ(cut.source_tets + cut.sink_tets, counted);
}

TEST(DualGraph, NoTetHeldInsideIsAnError) {
  const auto& c = prism_cut();
  Terminals t = assign_terminals(c.points, c.domain, c.mesh, GraphCutParams{});
  for (auto& f : t.fixed)
    if (f > 0) f = 0;
  DualGraph g(c.domain, c.mesh, t, 1.0);
  EXPECT_THROW(solve_min_cut(g, t), AlgorithmError);
}
