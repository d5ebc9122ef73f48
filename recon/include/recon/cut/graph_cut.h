#pragma once
// Section II.C of the paper: the weighted minimal surface
//   E(S) = sum over facets between differently labelled tets of (d_ij + alpha) s_ij
// on the Delaunay tetrahedralisation of the dense point set plus a padded box,
// minimised by max-flow/min-cut (Boykov-Kolmogorov, libmaxflow). An edge
// between two tets held to the same terminal, which no cut crosses, is left
// out of the graph.
#include "metrics/core/triangle_mesh.h"
#include "recon/cut/delaunay.h"
#include "recon/points/point_set.h"
#include "recon/cut/tet_topology.h"

namespace rvbench::recon {

struct GraphCutParams {
  /// Area regularisation alpha (mm) of the energy.
  double alpha_mm = 1.0;
  /// Padding of the bounding box around the point set (mm); box tets are sink.
  double box_padding_mm = 10.0;
  DelaunayBackend backend = DelaunayBackend::TetGen;
  /// Points closer than this are merged before the tetrahedralisation (mm).
  double merge_tolerance_mm = 1e-4;
  /// Between-plane constraint: a tet between two consecutive planes whose
  /// centroid lies inside (outside) the contours of both, farther than this
  /// from either contour, is source (sink) (mm).
  double between_plane_margin_mm = 0.25;
  /// Apex constraint: tets that contain a point of the apical dome's axis
  /// (DensePointSet::apex_foot to apex, from 0.05 to
  /// apex_axis_end_fraction of its length) are source, so that
  /// the cut reaches the extrapolated apex. Without it the area term cuts a
  /// thin dome short: 10 mm short of the outflow phantom's apex.
  bool apex_axis_inside = true;
  /// How far along the axis, from the foot (0) to the apex (1), that
  /// constraint reaches (its start is fixed at 0.05). 0.95 made a needle:
  /// the last constrained tets are one thin chain beyond where the dome
  /// closes, and after smoothing and remeshing a valence-3 spike 1-2 mm
  /// long with folds around it held most of the paper cohort's triangles
  /// below 10 degrees (158 of them; 77 with 0.85). Volumes moved by at most
  /// 0.1 mL; the gate and phantom-accuracy figures did not change.
  double apex_axis_end_fraction = 0.85;
  /// Fill the tunnels of the outside region after the cut
  /// (fill_outside_tunnels): a ventricle is a topological sphere, and
  /// without this the crescent's thin horns gave handles (genus 1-8 in 176
  /// of the paper cohort's 250 frames).
  bool fill_tunnels = true;
  /// A fill (with the repair after it) that changes the inside volume by
  /// more than this fraction is undone: the repair's blunt rule can grow
  /// far beyond the plugs (+5.7 % on a sensitivity frame), and then the
  /// handle is the smaller error.
  double max_tunnel_fill_volume_fraction = 0.01;
};

struct GraphCutResult {
  TriangleMesh surface;     ///< Closed, outward-oriented 2-manifold (checked).
  int tetrahedra = 0;
  int graph_edges = 0;      ///< Edges in the flow graph (facets between tets not both held to one terminal).
  int source_tets = 0;      ///< Constrained inside.
  int sink_tets = 0;        ///< Constrained outside (box tets and outside-contour faces).
  int repaired_tets = 0;    ///< Labels changed to make the surface manifold.
  /// The surface is one closed component: inside parts the minimum cut
  /// leaves apart from the largest are dropped. Their volume (mL), and the
  /// positions of the measured planes (sorted) with a contour of which more
  /// than half of what it holds inside (tet volume) was dropped: a measured
  /// contour left out of the surface.
  double dropped_inside_ml = 0;
  std::vector<double> dropped_plane_positions_mm;
  /// The repair's blunt rule (where the local fan flips cycle) weighs
  /// filling every outside tet around a defect against emptying every
  /// inside one. Where that cannot make the surface manifold, the repair is
  /// run again from the cut's labels with the rule of before 2026-12-20
  /// (fill for 20 rounds, tets held outside among them, then empty), and
  /// this is true.
  bool repair_filled_held = false;
  int tunnel_tets = 0;      ///< Outside tets set inside by fill_outside_tunnels.
  int tunnel_sink_tets = 0; ///< ... of them constrained outside (a constraint given up to plug a tunnel).
  /// Inside tets set outside by cut_inside_handles (the retry that cuts
  /// handles instead of plugging them; 0 unless it was kept).
  int handle_cut_tets = 0;
  /// The manifold repair after a fill failed, or changed the volume by more
  /// than max_tunnel_fill_volume_fraction, and the surface before that fill
  /// was kept (manifold, but with handles).
  bool tunnel_fill_undone = false;
  /// The growth of the fill (or, when handle_cut_tets > 0, of the handle
  /// cut) that was kept: Simple, unless handles were left after it and
  /// another growth closed them (see graph_cut_surface).
  TunnelGrowth tunnel_growth = TunnelGrowth::Simple;
  double flow = 0;          ///< The maximum flow: the minimum cut's energy (mm^3).
  double delaunay_ms = 0, graph_ms = 0, maxflow_ms = 0, extract_ms = 0;
};

/// Runs the cut on a dense point set.
///
/// Capacity of the edge dual to facet f: (d_f + alpha) * area_f, with d_f the
/// distance from f's centroid to the nearest point of the set (kd-tree,
/// nanoflann). Terminal constraints (infinite capacity): a tet with a corner
/// on the padded box is sink; a tet with a face lying in a constraint plane
/// (all three corners from that plane), on the side toward another
/// constraint plane, is source when the face centroid lies inside one of
/// the plane's contours and sink otherwise. The plane cuts every tet lying
/// between two consecutive planes: its centroid, seen on both, inside both
/// contours (by more than between_plane_margin_mm) makes it source, outside
/// both sink; the band near the wall stays free for the energy to decide.
/// (The face rule alone left thin crescents nearly unconstrained and lost
/// half their volume.) Tets beyond the end planes are left free
/// (constraining them pulls the cut out to the box).
/// The surface is the set of facets between source and sink tets, oriented
/// from inside to outside; the inside is reduced to its largest component,
/// enclosed cavities are filled, and labels around non-manifold edges and
/// vertices are changed until the surface is a 2-manifold. Handles are
/// then closed by fill_outside_tunnels (Simple growth) and the repair run
/// again, up to four times; a fill that changes the inside volume by more
/// than max_tunnel_fill_volume_fraction, or that sets a tet of the padded
/// box inside (a box corner on the surface), is undone. If handles are left,
/// the fill is tried again from the first repair's labels with
/// ShellingThenSimple and with Shelling growth, and the handles are cut
/// instead (cut_inside_handles, ShellingThenSimple, depth = centroid
/// distance to the point set); of those without handles and box tets the one of least energy is kept
/// (on the paper cohort the retry closed 2 of the 3 frames that kept a
/// handle; as the first choice either growth left more handles).
/// Throws AlgorithmError when the cut is empty or cannot be made manifold.
GraphCutResult graph_cut_surface(const DensePointSet& points, const GraphCutParams& params = {});

}  // namespace rvbench::recon
