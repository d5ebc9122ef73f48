#pragma once
// Section II.C of the paper: the weighted minimal surface
//   E(S) = sum over facets between differently labelled tets of (d_ij + alpha) s_ij
// on the Delaunay tetrahedralisation of the dense point set plus a padded box,
// minimised by max-flow/min-cut (Boykov-Kolmogorov, libmaxflow). One call
// runs the stages, each with a header of its own in recon/cut/:
//   cut_domain.h (points + box) -> delaunay.h -> terminals.h -> dual_graph.h
//   (capacities, max-flow) -> label_repair.h (a clean ball) -> cut_surface.h
#include <cstdint>
#include <vector>

#include "cut/label_repair.h"
#include "cut/tet_topology.h"
#include "points/point_set.h"
#include "recon/diagnostics.h"
#include "recon/params/graph_cut_params.h"
#include "rvbench/triangle_mesh.h"

namespace rvbench::recon {

struct GraphCutResult {
  TriangleMesh surface;              ///< Closed, outward-oriented 2-manifold of one component.
  std::vector<std::uint8_t> inside;  ///< #T final labels (LabelRepair::inside).
  std::vector<double> dropped_plane_positions_mm;  ///< LabelRepair::dropped_plane_positions_mm.
  CutStats stats;
  /// Wall time (ms) of: merging and the box plus the tetrahedralisation;
  /// terminals and capacities; max-flow; label repair and extraction.
  double delaunay_ms = 0, graph_ms = 0, maxflow_ms = 0, extract_ms = 0;
};

/// Runs the cut on a dense point set. Throws InvalidInputError for a bad
/// parameter (alpha_mm < 0, box_padding_mm <= 0, apex_axis_end_fraction
/// outside (0.05, 1]), AlgorithmError for fewer than 4 points, an empty cut
/// or one that cannot be made manifold.
GraphCutResult graph_cut_surface(const DensePointSet& points, const GraphCutParams& params = {});

}  // namespace rvbench::recon
