#pragma once
// What each stage of the method did, as reconstruct_frame reports it per
// group and summary.json records it. Each stage returns its own ...Stats;
// each struct serialises itself (to_json / from_json beside it).
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rvbench::recon {

/// Points stage: matching, interpolation and the ends.
struct PointSetStats {
  int layers = 0;              ///< Measured short-axis layers of the group.
  int points = 0;              ///< Points of the dense set.
  int cut_planes = 0;          ///< Planar cuts found in the measured contours.
  int plane_cut_gaps = 0;      ///< Gaps interpolated across a planar cut.
  int long_axis_sections = 0;  ///< Long-axis sections used.
  bool base_from_long_axis = false;
  bool apex_from_long_axis = false;
  int base_landmarks = 0;  ///< Valve points that bounded the base.
  bool has_apex = false;   ///< An apical dome was extrapolated.
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PointSetStats, layers, points, cut_planes,
                                                plane_cut_gaps, long_axis_sections,
                                                base_from_long_axis, apex_from_long_axis,
                                                base_landmarks, has_apex)

/// How the outside region grows when tunnels are filled (recon/docs/method.md,
/// "A clean ball"): taking contractible tets, shelling steps only, or
/// shelling until stuck and then contractible tets.
enum class TunnelGrowth { Simple, Shelling, ShellingThenSimple };
NLOHMANN_JSON_SERIALIZE_ENUM(TunnelGrowth,
                             {{TunnelGrowth::Simple, "simple"},
                              {TunnelGrowth::Shelling, "shelling"},
                              {TunnelGrowth::ShellingThenSimple, "shelling-then-simple"}})

/// What the label repair changed so that the inside is one topological ball.
struct LabelRepairStats {
  int repaired_tets = 0;  ///< Labels changed to make the surface manifold.
  /// Inside parts the cut left apart from the largest, dropped (mL).
  double dropped_inside_ml = 0;
  /// The manifold repair needed its fallback rule, which may fill held tets.
  bool repair_filled_held = false;
  int tunnel_tets = 0;       ///< Outside tets set inside by the tunnel fill...
  int tunnel_sink_tets = 0;  ///< ...of them held outside (a constraint given up).
  int handle_cut_tets = 0;   ///< Inside tets set outside by a handle cut.
  /// A fill failed or changed the volume by more than
  /// GraphCutParams::max_tunnel_fill_volume_fraction and was undone.
  bool tunnel_fill_undone = false;
  TunnelGrowth tunnel_growth = TunnelGrowth::Simple;  ///< Of the fill (or cut) kept.
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(LabelRepairStats, repaired_tets, dropped_inside_ml,
                                                repair_filled_held, tunnel_tets, tunnel_sink_tets,
                                                handle_cut_tets, tunnel_fill_undone, tunnel_growth)

/// Cut stage: tetrahedralisation, terminals, max-flow, label repair.
struct CutStats {
  int tetrahedra = 0;
  int graph_edges = 0;  ///< Flow-graph edges (facets between tets not both held alike).
  int source_tets = 0;  ///< Held inside.
  int sink_tets = 0;    ///< Held outside (box tets and outside-contour faces).
  double flow = 0;      ///< The maximum flow: the minimum cut's energy (mm^3).
  LabelRepairStats repair;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(CutStats, tetrahedra, graph_edges, source_tets,
                                                sink_tets, flow, repair)

/// Smoothing stage (HC smoothing that never introduces self-intersections).
struct SmoothingStats {
  int iterations = 0;       ///< Applied: the request, or fewer after the fallback.
  int rounds = 0;           ///< Passes run (1 when the first was clean).
  int frozen_vertices = 0;  ///< Vertices kept at their cut positions.
  int self_intersection_checks = 0;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SmoothingStats, iterations, rounds, frozen_vertices,
                                                self_intersection_checks)

/// Remeshing stage (isotropic remeshing that never introduces self-intersections).
struct RemeshStats {
  bool remeshed = false;         ///< False: every attempt failed and the smoothed mesh was kept.
  int rounds = 0;                ///< Remeshing rounds run.
  int kept_faces = 0;            ///< Input faces left out of the main pass (around folds).
  bool refined_kept = false;     ///< The kept faces were remeshed finer afterwards...
  int unrefined_kept_faces = 0;  ///< ...except these.
  double keep_radius_mm = 0;     ///< Radius of the kept region around folds.
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(RemeshStats, remeshed, rounds, kept_faces,
                                                refined_kept, unrefined_kept_faces, keep_radius_mm)

/// Volume restoration (VolumeRestoreParams; all 0 when it did not run).
struct VolumeRestoreStats {
  bool restored = false;  ///< False: off, or the offset surface was not valid and was dropped.
  double deficit_ml = 0;  ///< Estimated volume between the smooth surface and the faceted one.
  double target_ml = 0;   ///< The cut's volume plus deficit_ml.
  double offset_mm = 0;   ///< The normal offset that reached it.
  int iterations = 0;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(VolumeRestoreStats, restored, deficit_ml, target_ml,
                                                offset_mm, iterations)

/// Low-angle clean-up stage (all 0 when it did not run).
struct LowAngleStats {
  int below_before = 0;  ///< Triangles below LowAngleCleanupParams::min_angle_deg in...
  int below_after = 0;   ///< ...and after.
  int flips = 0, collapses = 0, vertex_removals = 0, moves = 0;
  int spikes_removed = 0;  ///< Spike tips removed (also counted in vertex_removals).
  int tips_excised = 0;    ///< Tips behind a 3-cycle replaced by one face.
  int attempts = 0;        ///< Edit passes run.
  bool reverted = false;   ///< No attempt gave a valid mesh: the input was kept.
  int retries_kept = 0;    ///< Runs with wider limits that were kept.
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(LowAngleStats, below_before, below_after, flips,
                                                collapses, vertex_removals, moves, spikes_removed,
                                                tips_excised, attempts, reverted, retries_kept)

/// One short-axis slice's breath-hold shift against the long-axis contours.
struct SliceShift {
  std::string slice_id;
  /// Displacement of the slice's contours along the image row (X) and
  /// column (Y) directions, and in patient space (mm).
  Eigen::Vector2d shift_mm{0, 0};
  Eigen::Vector3d shift_patient_mm{0, 0, 0};
  int crossings = 0;         ///< Long-axis contour points on this plane.
  double rms_before_mm = 0;  ///< Their RMS distance to the contour, unshifted...
  double rms_after_mm = 0;   ///< ...and shifted.
  bool estimated = false;    ///< False: shift 0 (see note).
  std::string note;
};

/// Breath-hold registration of one frame.
struct BreathHoldResult {
  std::vector<SliceShift> slices;  ///< Every short-axis slice with contours of the structure.
  int lax_slices = 0;              ///< Long-axis slices used.
  std::vector<std::string> warnings;
};
void to_json(nlohmann::json& j, const BreathHoldResult& r);

/// Wall time of each stage (ms).
struct StageTimings {
  double stack_ms = 0, points_ms = 0, delaunay_ms = 0, graph_ms = 0, maxflow_ms = 0, extract_ms = 0,
         smooth_ms = 0, remesh_ms = 0, restore_ms = 0, union_ms = 0, validity_ms = 0, total_ms = 0;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(StageTimings, stack_ms, points_ms, delaunay_ms,
                                                graph_ms, maxflow_ms, extract_ms, smooth_ms,
                                                remesh_ms, restore_ms, union_ms, validity_ms,
                                                total_ms)

}  // namespace rvbench::recon
