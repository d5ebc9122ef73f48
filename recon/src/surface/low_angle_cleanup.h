#pragma once
// Removal of the few triangles that isotropic remeshing leaves below a
// minimum angle (needles, caps, fans of valence-3 vertices) by local edits
// that each raise the smallest angle where they act and keep the surface in
// place (recon/docs/method.md, "Low-angle clean-up"; CGAL's own clean-up was
// measured and rejected: recon/docs/decisions/low-angle-retries.md).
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
