#pragma once
// Stage "graph and terminals", part one: the cut's hard constraints.
#include <cstdint>
#include <vector>

#include "cut/cut_domain.h"
#include "cut/delaunay.h"
#include "points/point_set.h"
#include "recon/params/graph_cut_params.h"

namespace rvbench::recon {

/// Per tetrahedron (#T each): the terminal it is held to and what the later
/// stages ask about it again and again.
struct Terminals {
  std::vector<std::int8_t> fixed;  ///< +1 source (inside), -1 sink (outside), 0 free.
  /// The measured contour that holds the tet inside (measured_contour_id), -1: none.
  std::vector<long long> held_by_measured;
  std::vector<std::uint8_t> box_tet;  ///< 1: a corner on the padded box (always sink).
  std::vector<double> six_volume;     ///< Six times the tet's volume (mm^3).
};

/// Identifies contour `contour` of constraint plane `plane`.
constexpr long long measured_contour_id(int plane, std::size_t contour) {
  return static_cast<long long>(plane) * 65536 + static_cast<long long>(contour);
}
constexpr int plane_of_contour_id(long long id) { return static_cast<int>(id / 65536); }

/// Terminal constraints of the paper's weighted minimal surface:
/// - a tet with a corner on the padded box is sink;
/// - a tet with a face lying in a constraint plane (all three corners from
///   that plane), on the side toward another constraint plane, is source when
///   the face centroid lies inside one of the plane's contours, else sink;
/// - a tet cut by constraint planes, or lying between two consecutive ones,
///   votes with its cross-section centroids (its own centroid on both planes
///   for a tet between two): inside the contours by more than
///   params.between_plane_margin_mm on every vote makes it source, outside
///   on every vote sink; closer votes abstain, conflicting ones leave it free;
/// - tets beyond the end planes stay free (constraining them pulls the cut
///   out to the box);
/// - a tet cut by a long-axis section's plane (DensePointSet::long_axis), or
///   with a face in it, votes with the cross-section's (face's) centroid
///   against the section's regions (even-odd), abstaining within
///   params.between_plane_margin_mm of their boundaries. The votes fix only
///   tets the short-axis rules leave free (those rules stand wherever they
///   decide); conflicting votes leave the tet free. Without long-axis
///   sections the short-axis rules alone apply;
/// - with params.apex_axis_inside, free tets that the apical dome's axis
///   passes through are source.
/// `mesh` tetrahedralises `domain.points`.
Terminals assign_terminals(const DensePointSet& points, const CutDomain& domain,
                           const TetMesh& mesh, const GraphCutParams& params);

}  // namespace rvbench::recon
