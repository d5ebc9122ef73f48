#pragma once
// The whole method for one frame: contours in, a closed remeshed surface,
// its volume and per-stage wall times out.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "metrics/core/triangle_mesh.h"
#include "metrics/validity.h"
#include "recon/contours/contours.h"
#include "recon/cut/graph_cut.h"
#include "recon/points/point_set.h"
#include "recon/surface/low_angle_cleanup.h"
#include "recon/surface/remeshing.h"
#include "recon/surface/smoothing.h"
#include "recon/stack/stack.h"

namespace rvbench::recon {

struct ReconParams {
  GroupingParams grouping;
  StackParams stack;
  PointSetParams points;
  GraphCutParams cut;
  bool smooth = true;
  HcSmoothingParams smoothing;
  RemeshParams remesh;
  LowAngleCleanupParams low_angle;
  /// Structures counted by the disc-summation baseline.
  std::vector<std::string> disc_structures{"RV"};
};

nlohmann::json to_json(const ReconParams& params);
/// Unknown keys or mistyped values give InvalidInputError naming `where`.
ReconParams recon_params_from_json(const nlohmann::json& j, const std::string& where);

/// Wall time of each stage, ms.
struct StageTimings {
  double stack_ms = 0, points_ms = 0, delaunay_ms = 0, graph_ms = 0, maxflow_ms = 0, extract_ms = 0,
         smooth_ms = 0, remesh_ms = 0, union_ms = 0, validity_ms = 0, total_ms = 0;
  nlohmann::json to_json() const;
};

struct GroupReconstruction {
  std::string name;
  int layers = 0;
  int points = 0;
  int tetrahedra = 0;
  int repaired_tets = 0;
  bool repair_filled_held = false;  ///< GraphCutResult::repair_filled_held.
  /// Inside parts the cut left apart from the surface's one component, and
  /// dropped (GraphCutResult::dropped_inside_ml); a warning names the slices
  /// whose contours they held.
  double dropped_inside_ml = 0;
  /// Tunnel filling (GraphCutResult): tets set inside, whether the last
  /// fill was undone (a handle kept), and the growth whose fill was kept
  /// ("simple", or "shelling-then-simple" / "shelling" from the retry).
  int tunnel_tets = 0;
  bool tunnel_fill_undone = false;
  std::string tunnel_growth = "simple";
  /// Inside tets set outside where the retry cut handles instead of
  /// plugging them (GraphCutResult::handle_cut_tets).
  int handle_cut_tets = 0;
  /// Planar cuts detected in the measured contours, and the gaps
  /// interpolated across one (DensePointSet::cut_planes, GapMatch).
  int cut_planes = 0;
  int plane_cut_gaps = 0;
  double volume_cut_ml = 0;       ///< Straight from the graph cut.
  double volume_smoothed_ml = 0;  ///< After HC smoothing.
  double volume_ml = 0;           ///< After remeshing.
  bool has_apex = false;
  Eigen::Vector3d apex{0, 0, 0};
  /// Smoothing iterations actually applied (hc_smooth_intersection_free):
  /// the request, or fewer when freezing vertices did not suffice.
  int smoothing_iterations = 0;
  /// Vertices kept at their cut positions so that smoothing folds nothing.
  int smoothing_frozen_vertices = 0;
  /// False when remeshing was requested but no pass gave a valid result
  /// (isotropic_remesh_intersection_free), so the smoothed mesh was kept.
  bool remeshed = false;
  /// Smoothed faces left unremeshed around spots where remeshing folded.
  int remesh_kept_faces = 0;
  /// Those faces were then remeshed on their own at half the target edge ...
  bool remesh_refined_kept = false;
  /// ... except these, left as cut facets (all of them when not refined).
  int remesh_unrefined_kept_faces = 0;
  /// Triangles below LowAngleCleanupParams::min_angle_deg before and after
  /// the low-angle cleanup (both 0 when it did not run).
  int low_angle_before = 0, low_angle_after = 0;
  /// Tips behind a 3-cycle that the cleanup excised, and spikes it removed.
  int low_angle_tips_excised = 0, low_angle_spikes_removed = 0;
};

struct FrameReconstruction {
  int frame = 0;
  TriangleMesh mesh;  ///< The combined model (union of the groups).
  double volume_ml = 0;
  double area_mm2 = 0;
  MeshValidity validity;
  double disc_volume_ml = 0;  ///< Disc summation on the same contours (-1 when not computable).
  int contoured_slices = 0;
  std::vector<GroupReconstruction> groups;
  StageTimings timings;
  std::vector<std::string> warnings;  ///< Input repairs (see ContourStack::warnings).
};

/// Reconstructs one frame. `source` names the input in messages. Throws
/// InvalidInputError for unusable contours (no group has two slices, ...)
/// and AlgorithmError when the result would not be a closed, outward,
/// self-intersection-free 2-manifold: an invalid mesh is never returned.
FrameReconstruction reconstruct_frame(const ContourSet& contours, int frame_index, const ReconParams& params = {});

/// The dense point sets (stage "points") of every non-empty group of a frame.
std::vector<DensePointSet> frame_point_sets(const ContourSet& contours, int frame_index, const ReconParams& params = {});

}  // namespace rvbench::recon
