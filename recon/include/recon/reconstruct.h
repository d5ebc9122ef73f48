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
#include <optional>
#include <string>
#include <vector>

#include "metrics/validity.h"
#include "recon/diagnostics.h"
#include "recon/params.h"
#include "rvbench/contours.h"
#include "rvbench/triangle_mesh.h"

namespace rvbench::recon {

/// What each stage did to one reconstruction group.
struct GroupReconstruction {
  std::string name;
  PointSetStats points;
  CutStats cut;
  SmoothingStats smoothing;  ///< All 0 with smoothing off.
  RemeshStats remesh;
  LowAngleStats low_angle;
  VolumeRestoreStats volume_restore;
  double volume_cut_ml = 0;       ///< Straight from the graph cut.
  double volume_smoothed_ml = 0;  ///< After smoothing.
  double volume_ml = 0;           ///< After remeshing and clean-up.
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(GroupReconstruction, name, points, cut, smoothing,
                                                remesh, low_angle, volume_restore, volume_cut_ml,
                                                volume_smoothed_ml, volume_ml)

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

/// One group's dense point set (stage "points"): the points with arrays
/// "kind" (0 measured, 1 interpolated, 2 extrapolated) and "plane".
struct GroupPoints {
  std::string group;
  PointCloud cloud;
  int constraint_planes = 0;  ///< Measured and interpolated planes the cut holds.
};
/// The point sets of every non-empty group of a frame (stages up to
/// "points"). Throws as reconstruct_frame does.
std::vector<GroupPoints> frame_point_clouds(const ContourSet& contours, int frame_index,
                                            const ReconParams& params);

/// The breath-hold shifts of the frame's short-axis slices against its
/// long-axis contours (every shift 0 without long-axis contours).
BreathHoldResult frame_registration(const ContourSet& contours, int frame_index,
                                    const ReconParams& params);

}  // namespace rvbench::recon
