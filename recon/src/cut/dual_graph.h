#pragma once
// Stage "graph and terminals", part two, and stage "max-flow": the dual graph
// of the tetrahedral mesh with the paper's capacities, and its minimum cut.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "cut/cut_domain.h"
#include "cut/delaunay.h"
#include "cut/terminals.h"

namespace rvbench::recon {

/// An interior face of the tetrahedral mesh: an edge of the dual graph.
struct DualFacet {
  int t, n;                  ///< The two tets (t < n).
  double area;               ///< mm^2
  Eigen::Vector3d centroid;  ///< Patient space (mm).
  /// Squared distance (mm^2) from the centroid to the nearest of the facet's
  /// own data corners (infinite when all three are box points): a bound on
  /// d_f^2.
  double bound2;
  bool held;  ///< Both tets held to the same terminal: no cut crosses it.
};

/// The edges of the weighted minimal surface energy
///   E(S) = sum over facets between tets of different labels of (d_f + alpha) area_f,
/// d_f the distance from the facet's centroid to the nearest data point
/// (exact: a uniform grid near the data, a k-d tree beyond it). Capacities
/// of held facets, which no cut crosses, are computed only when energy()
/// needs them.
class DualGraph {
 public:
  /// `mesh` tetrahedralises `domain.points`; alpha_mm >= 0.
  DualGraph(const CutDomain& domain, const TetMesh& mesh, const Terminals& terminals,
            double alpha_mm);
  ~DualGraph();
  DualGraph(const DualGraph&) = delete;
  DualGraph& operator=(const DualGraph&) = delete;

  /// #F facets, in tet order then face order.
  const std::vector<DualFacet>& facets() const { return facets_; }
  /// Capacity (d_f + alpha) area_f of facet i (mm^3); NaN for a held facet
  /// until energy() has needed it.
  double capacity(std::size_t i) const { return capacity_[i]; }
  /// The energy (mm^3) of a labelling (#T, 1 inside), held facets included.
  double energy(const std::vector<std::uint8_t>& inside);
  /// Distance (mm) from x to the nearest data point, given that one lies
  /// within sqrt(bound2) mm.
  double distance_to_data(const Eigen::Vector3d& x, double bound2);

 private:
  struct NearestPoint;
  std::unique_ptr<NearestPoint> nearest_;
  std::vector<DualFacet> facets_;
  std::vector<double> capacity_;
  double alpha_mm_;
};

struct MinCut {
  std::vector<std::uint8_t> inside;  ///< #T: 1 where the source side holds the tet.
  double flow = 0;                   ///< The maximum flow: the minimum cut's energy (mm^3).
  int graph_edges = 0;               ///< Edges in the flow graph (facets not held).
  int source_tets = 0, sink_tets = 0;
};

/// Max-flow/min-cut (Boykov-Kolmogorov, libmaxflow) over the graph's facets
/// that are not held, with the terminals as infinite t-links. Throws
/// AlgorithmError when no tet is held inside.
MinCut solve_min_cut(const DualGraph& graph, const Terminals& terminals);

}  // namespace rvbench::recon
