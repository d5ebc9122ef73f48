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
#include "rvbench/triangle_mesh.h"

namespace rvbench::recon {

struct LowAngleCleanupParams {
  /// Run after remeshing in reconstruct_frame (when remeshing succeeded).
  bool enabled = true;
  /// Triangles with a smallest angle below this are worked on (degrees).
  double min_angle_deg = 10;
  /// No face an operation leaves (or makes) may turn its normal by more
  /// than this against the face it replaces (degrees; against the faces'
  /// area-weighted normal where that face is itself below min_angle_deg):
  /// no face folds over.
  double max_normal_change_deg = 25;
  /// Retries where triangles below min_angle_deg are left: the edits run
  /// again from the result so far, each time with one limit widened further
  /// (the widenings add up), and a run is kept only when it leaves fewer.
  /// First the normal limit, to each of these in turn (degrees, at most 90;
  /// one not above the current limit is skipped): at sharp creases every
  /// edit turns some face by more than 25 degrees. A wide limit from the
  /// start does worse (recon/docs/decisions/low-angle-retries.md).
  std::vector<double> retry_normal_change_deg = {45, 60};
  /// Then spikes and tips of up to this volume (mm^3; not above
  /// max_spike_volume_mm3, e.g. 0: skipped).
  double retry_spike_volume_mm3 = 3;
  /// Then edits that move the surface by up to this (mm; not above
  /// max_surface_offset_mm: skipped).
  double retry_surface_offset_mm = 0.5;
  /// Last, with the widest limits, one more run in which a cap (a corner
  /// above 90 degrees) that no other edit improves is pushed open: its
  /// obtuse corner moved away from the opposite edge within the cap's
  /// plane, by 1/4, 1/2, 1 or 2 times its height over that edge, under the
  /// rules of a move. Such caps sit on sharp ridges.
  bool cap_push_retry = true;
  /// No operation moves the surface by more than this (mm): a flip the
  /// distance between the old and new face pairs, a collapse or move the
  /// moved vertex's distance from the faces it leaves, a valence-3 removal
  /// the removed vertex's distance from the new face.
  double max_surface_offset_mm = 0.25;
  /// Sweeps over the remaining low-angle triangles.
  int max_passes = 6;
  /// A valence-3 vertex whose three corner angles sum to less than this is
  /// a spike tip (degrees; a flat vertex has 360). A tip is removed (its
  /// three faces become one) whatever its height, when the removed
  /// tetrahedron is at most max_spike_volume_mm3 and the new face is not
  /// turned against the faces around it by more than 90 degrees. 0: off.
  double spike_angle_sum_deg = 120;
  /// Largest volume a spike removal or tip excision may cut off (mm^3).
  double max_spike_volume_mm3 = 1.0;
  /// A tip is the part of the surface behind a 3-cycle of edges that is not
  /// a face (the surface pinches to a triangle there). A tip of at most this
  /// many faces becomes the one face the cycle bounds, under the spike
  /// rules, or the new face's shortest edge is collapsed with it, as one
  /// operation held to the collapse rules. Below 3: off.
  int max_tip_faces = 64;
};

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(LowAngleCleanupParams, enabled, min_angle_deg,
                                                max_normal_change_deg, retry_normal_change_deg,
                                                retry_spike_volume_mm3, retry_surface_offset_mm,
                                                cap_push_retry, max_surface_offset_mm, max_passes,
                                                spike_angle_sum_deg, max_spike_volume_mm3,
                                                max_tip_faces)

struct LowAngleCleanupResult {
  TriangleMesh mesh;
  MeshValidity validity;  ///< Of `mesh` (see improve_low_angle_triangles).
  int below_before = 0;   ///< Triangles below min_angle_deg in the input.
  int below_after = 0;    ///< ... and in `mesh`.
  int flips = 0, collapses = 0, vertex_removals = 0, moves = 0;
  int spikes_removed = 0;  ///< Spike tips removed (also counted in vertex_removals).
  int tips_excised = 0;    ///< Tips behind a 3-cycle replaced by one face.
  int attempts = 0;        ///< Edit passes run (see improve_low_angle_triangles).
  bool reverted = false;   ///< No attempt gave a valid mesh: `mesh` is the input.
  int retries_kept = 0;    ///< Runs with wider limits kept (see retry_normal_change_deg).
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
