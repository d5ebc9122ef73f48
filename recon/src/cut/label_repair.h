#pragma once
// Stage "labels made a clean ball": the minimum cut's labels changed as little
// as possible so that the inside is one closed, manifold region without
// handles (a topological ball), as a ventricle is.
#include <cstdint>
#include <vector>

#include "cut/cut_domain.h"
#include "cut/delaunay.h"
#include "cut/dual_graph.h"
#include "cut/terminals.h"
#include "cut/tet_topology.h"
#include "points/point_set.h"
#include "recon/params/graph_cut_params.h"

namespace rvbench::recon {

struct LabelRepair {
  std::vector<std::uint8_t> inside;  ///< #T final labels, 1 inside.
  /// Sorted positions of the measured planes with a contour of which more
  /// than half of what it holds inside (tet volume) was dropped.
  std::vector<double> dropped_plane_positions_mm;
  LabelRepairStats stats;
};

/// From the cut's labels `cut_inside` (#T):
/// 1. the inside is reduced to its largest component and enclosed outside
///    cavities are filled;
/// 2. labels around non-manifold edges and vertices are changed until the
///    surface is a 2-manifold: locally first (of the inside and outside fans
///    around the defect, the cheapest by tet volume is flipped; held tets
///    count ten times, box tets are never filled), then by a blunt rule
///    (every tet around the defect filled or emptied, whichever costs less);
/// 3. handles are closed by fill_outside_tunnels (Simple growth) and step 2
///    repeated, up to four times; a fill that changes the inside volume by
///    more than params.max_tunnel_fill_volume_fraction, or that sets a box
///    tet inside, is undone;
/// 4. if handles are left, from step 2's labels the fill is tried with
///    ShellingThenSimple and Shelling growth, and the handles are cut
///    instead (cut_inside_handles, depth = centroid distance to the data);
///    of those without handles and box tets the one of least energy is kept.
/// Where step 2 cannot make the surface manifold, all of it is run again
/// from `cut_inside` with a fallback blunt rule that may fill held tets
/// (repair_filled_held). Throws AlgorithmError when the cut is empty or the
/// surface cannot be made manifold.
LabelRepair repair_labels(const DensePointSet& points, const CutDomain& domain, const TetMesh& mesh,
                          const Terminals& terminals, DualGraph& graph,
                          const std::vector<std::uint8_t>& cut_inside,
                          const GraphCutParams& params);

}  // namespace rvbench::recon
