#pragma once
// Stage "labels made a clean ball": the minimum cut's labels changed as little
// as possible so that the inside is one closed, manifold region without
// handles (a topological ball), as a ventricle is.
#include <cstdint>
#include <vector>

#include "recon/cut/cut_domain.h"
#include "recon/cut/delaunay.h"
#include "recon/cut/dual_graph.h"
#include "recon/cut/graph_cut_params.h"
#include "recon/cut/terminals.h"
#include "recon/cut/tet_topology.h"
#include "recon/points/point_set.h"

namespace rvbench::recon {

struct LabelRepair {
  std::vector<std::uint8_t> inside;  ///< #T final labels, 1 inside.
  int repaired_tets = 0;             ///< Labels changed to make the surface manifold.
  /// Inside parts the minimum cut left apart from the largest, dropped (mL),
  /// and the sorted positions of the measured planes with a contour of which
  /// more than half of what it holds inside (tet volume) was dropped.
  double dropped_inside_ml = 0;
  std::vector<double> dropped_plane_positions_mm;
  /// The manifold repair needed the fallback rule, which may also fill tets
  /// held outside (see repair_labels).
  bool repair_filled_held = false;
  int tunnel_tets = 0;       ///< Outside tets set inside by fill_outside_tunnels.
  int tunnel_sink_tets = 0;  ///< ... of them held outside (a constraint given up to plug a tunnel).
  int handle_cut_tets =
      0;  ///< Inside tets set outside by cut_inside_handles (0 unless that was kept).
  /// A fill's repair failed or changed the volume by more than
  /// max_tunnel_fill_volume_fraction, and the labels before it were kept.
  bool tunnel_fill_undone = false;
  /// The growth of the fill (or handle cut) that was kept.
  TunnelGrowth tunnel_growth = TunnelGrowth::Simple;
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
