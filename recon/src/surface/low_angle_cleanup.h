#pragma once
// Removal of the few triangles that isotropic remeshing leaves below a
// minimum angle: needles (one short edge), caps (one angle near 180 degrees)
// and the fans of valence-3 vertices, by local operations that each raise
// the smallest angle where they act.
//
// CGAL 5.5's PMP::experimental::remove_almost_degenerate_faces flips and
// collapses without asking whether the result is better: on the paper
// cohort it removed 37 % of the triangles below 10 degrees and left the
// rest. This pass takes an operation only when it raises the local minimum
// angle and keeps the surface where it was.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "metrics/validity.h"
#include "recon/diagnostics.h"
#include "recon/params/surface_params.h"
#include "rvbench/triangle_mesh.h"

namespace rvbench::recon {

struct LowAngleCleanupResult {
  TriangleMesh mesh;
  MeshValidity validity;  ///< Of `mesh` (see improve_low_angle_triangles).
  LowAngleStats stats;
};

/// For a valid (closed, 2-manifold, outward, intersection-free) mesh: for
/// each triangle below min_angle_deg, in face order and for up to
/// max_passes sweeps, the best of
///  - flipping its edge opposite its largest angle,
///  - collapsing its shortest edge to an end point or the midpoint,
///  - removing a valence-3 corner (three faces become one),
///  - moving a corner tangentially toward its neighbours' centroid,
///  - removing a spike tip (see spike_angle_sum_deg),
///  - excising a tip behind a 3-cycle (see max_tip_faces),
/// where "best" is the largest smallest angle of the faces afterwards, taken
/// only when that beats the smallest angle of the faces before and every
/// face keeps its orientation within max_normal_change_deg. Topology is
/// kept (link condition; no vertex falls below valence 3). The result is
/// checked: self-intersections among the faces near an edited face (any
/// new intersection involves one), degenerate faces and the rest of
/// check_validity. Where edits made faces intersect (a thin wedge), the
/// edits start again from the input with every face within 3 mm of those
/// faces left alone, up to three attempts; then the input is returned
/// (reverted).
/// `input_validity` is check_validity(mesh). Deterministic. Throws
/// InvalidInputError for parameters out of range or an invalid input.
LowAngleCleanupResult improve_low_angle_triangles(const TriangleMesh& mesh,
                                                  const MeshValidity& input_validity,
                                                  const LowAngleCleanupParams& params = {});

}  // namespace rvbench::recon
