#pragma once
// The whole method for one frame: contours in, a closed remeshed surface,
// its volume and per-stage wall times out. The stages, in the paper's order
// (recon/docs/method.md has one section per stage):
//   stack/      patient space (eq. 1), grouping, re-orientation, resampling
//   points/     matching, interpolation, apical extrapolation: dense points
//   cut/        Delaunay, terminals, capacities, max-flow, a clean ball, surface
//   surface/    HC smoothing, isotropic remeshing, low-angle clean-up
//   baselines/  disc summation on the same contours
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "metrics/validity.h"
#include "recon/cut/graph_cut.h"
#include "recon/points/point_set.h"
#include "recon/stack/breath_hold.h"
#include "recon/stack/stack.h"
#include "recon/surface/low_angle_cleanup.h"
#include "recon/surface/remeshing.h"
#include "recon/surface/smoothing.h"
#include "rvbench/contours.h"
#include "rvbench/triangle_mesh.h"

namespace rvbench::recon {

struct ReconParams {
  GroupingParams grouping;
  StackParams stack;
  PointSetParams points;
  GraphCutParams cut;
  HcSmoothingParams smoothing;
  RemeshParams remesh;
  LowAngleCleanupParams low_angle;
  /// Breath-hold correction against long-axis contours (points.breath_hold_correction).
  BreathHoldParams breath_hold;
  /// Structures counted by the disc-summation baseline.
  std::vector<std::string> disc_structures{"RV"};
};

/// Every parameter, as `--params` and a study method's "params" take them.
nlohmann::json to_json(const ReconParams& params);
/// Unknown keys or mistyped values give InvalidInputError naming `where`.
ReconParams recon_params_from_json(const nlohmann::json& j, const std::string& where);

/// Wall time of each stage, ms.
struct StageTimings {
  double stack_ms = 0, points_ms = 0, delaunay_ms = 0, graph_ms = 0, maxflow_ms = 0, extract_ms = 0,
         smooth_ms = 0, remesh_ms = 0, union_ms = 0, validity_ms = 0, total_ms = 0;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(StageTimings, stack_ms, points_ms, delaunay_ms,
                                                graph_ms, maxflow_ms, extract_ms, smooth_ms,
                                                remesh_ms, union_ms, validity_ms, total_ms)

/// What each stage did to one reconstruction group.
struct GroupReconstruction {
  std::string name;
  int layers = 0;
  int points = 0;
  int tetrahedra = 0;
  // The label repair (GraphCutResult, recon/cut/label_repair.h).
  int repaired_tets = 0;
  bool repair_filled_held = false;
  /// Inside the cut but apart from the surface's one component, dropped
  /// (mL); a warning names the slices whose contours it held.
  double dropped_inside_ml = 0;
  int tunnel_tets = 0;
  bool tunnel_fill_undone = false;
  std::string tunnel_growth = "simple";
  int handle_cut_tets = 0;
  /// Planar cuts detected in the measured contours, and the gaps
  /// interpolated across one (DensePointSet::cut_planes, GapMatch).
  int cut_planes = 0;
  int plane_cut_gaps = 0;
  double volume_cut_ml = 0;       ///< Straight from the graph cut.
  double volume_smoothed_ml = 0;  ///< After HC smoothing.
  double volume_ml = 0;           ///< After remeshing and clean-up.
  bool has_apex = false;
  Eigen::Vector3d apex{0, 0, 0};
  /// Long-axis sections used (ContourStack::long_axis), and whether they
  /// gave the base and the apex (PointSetParams::long_axis_ends).
  int long_axis_sections = 0;
  bool base_from_long_axis = false, apex_from_long_axis = false;
  int base_landmarks = 0;  ///< valve points that bounded the base
  // Smoothing (SafeSmoothingResult): iterations applied, vertices frozen.
  int smoothing_iterations = 0;
  int smoothing_frozen_vertices = 0;
  // Remeshing (SafeRemeshResult): false when no pass gave a valid result
  // and the smoothed mesh was kept; faces left unremeshed around folds,
  // whether those were remeshed finer afterwards, and those left as cut.
  bool remeshed = false;
  int remesh_kept_faces = 0;
  bool remesh_refined_kept = false;
  int remesh_unrefined_kept_faces = 0;
  // Low-angle clean-up (LowAngleCleanupResult): triangles below its minimum
  // angle before and after (0 when it did not run), tips and spikes removed.
  int low_angle_before = 0, low_angle_after = 0;
  int low_angle_tips_excised = 0, low_angle_spikes_removed = 0;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(
    GroupReconstruction, name, layers, points, tetrahedra, repaired_tets, repair_filled_held,
    dropped_inside_ml, tunnel_tets, tunnel_fill_undone, tunnel_growth, handle_cut_tets, cut_planes,
    plane_cut_gaps, long_axis_sections, base_from_long_axis, apex_from_long_axis, base_landmarks,
    volume_cut_ml, volume_smoothed_ml, volume_ml, smoothing_iterations, smoothing_frozen_vertices,
    remeshed, remesh_kept_faces, remesh_refined_kept, remesh_unrefined_kept_faces, low_angle_before,
    low_angle_after, low_angle_tips_excised, low_angle_spikes_removed)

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
  std::vector<std::string>
      warnings;  ///< Input repairs (see ContourStack::warnings), contours left out.
  /// The short-axis shifts applied (when long-axis contours were present).
  std::optional<BreathHoldResult> breath_hold;
};
/// Volume, area, counts, validity, disc summation, timings, warnings and
/// groups (the mesh itself is written as a mesh file).
void to_json(nlohmann::json& j, const FrameReconstruction& frame);

/// Reconstructs one frame. `source` names the input in messages. Throws
/// InvalidInputError for unusable contours (no group has two slices, ...)
/// and AlgorithmError when the result would not be a closed, outward,
/// self-intersection-free 2-manifold: an invalid mesh is never returned.
FrameReconstruction reconstruct_frame(const ContourSet& contours, int frame_index,
                                      const ReconParams& params);
/// With the default parameters.
FrameReconstruction reconstruct_frame(const ContourSet& contours, int frame_index);

/// The dense point sets (stage "points") of every non-empty group of a frame.
std::vector<DensePointSet> frame_point_sets(const ContourSet& contours, int frame_index,
                                            const ReconParams& params);
/// With the default parameters.
std::vector<DensePointSet> frame_point_sets(const ContourSet& contours, int frame_index);

}  // namespace rvbench::recon
