#pragma once
// Section II.B of the paper: matching, interpolation and apical
// extrapolation, turning a contour stack into a dense 3D point set with the
// per-plane inside/outside information the graph cut uses as constraints.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "points/correspondence.h"
#include "points/cut_planes.h"
#include "points/long_axis_extension.h"
#include "recon/diagnostics.h"
#include "recon/params/point_set_params.h"
#include "rvbench/triangle_mesh.h"
#include "stack/stack.h"

namespace rvbench::recon {

/// DensePointSet::plane_of_point of a long-axis section's points.
inline constexpr int kLongAxisPointPlane = -3;

enum class PointKind : int { Measured = 0, Interpolated = 1, Extrapolated = 2 };

/// A plane of known contours (measured or interpolated): the graph cut's
/// hard constraints. Contours in the stack's (u, v) frame, CCW.
struct ConstraintPlane {
  double position_mm = 0;
  std::vector<Polygon2> contours;
  bool measured = false;
};

/// Diagnostics of one matched gap between two layers.
struct GapMatch {
  int lower_layer = 0;
  int pairs = 0;       ///< One-to-one correspondences.
  int branchings = 0;  ///< One-to-many / many-to-one groups (shape-based interpolation).
  int ends = 0;        ///< Contours without a partner (branch ends).
  int proximity_pairs =
      0;  ///< Pairs matched by proximity, not overlap (see proximity_match_fraction).
  /// One-to-one pairs interpolated by shape (signed distance) because an
  /// interpolant from the point correspondence self-intersected.
  int shape_interpolated = 0;
  /// One-to-one pairs interpolated by the sweep (PointSetParams::sweep_slope).
  int sweep_interpolated = 0;
  /// One-to-one pairs interpolated across a detected cut plane (PointSetParams::cut_planes).
  int plane_cut_interpolated = 0;
};

/// An extrapolated dome over an end contour (the apex, or a branch end
/// without a partner): over w in the contour, at distance delta from its
/// boundary, the dome stands height_mm * r * (2 - r) high, r = delta /
/// depth_mm, and a point at height h shifts by lean * h / height_mm. The
/// dome's points (PointSetBuilder::add_dome) lie on it.
struct EndDome {
  Polygon2 contour;        ///< The end contour, stack (u, v) frame, CCW.
  double position_mm = 0;  ///< Its layer's position along the normal.
  int dir = 1;             ///< +1: the dome rises along the normal, -1 against it.
  double height_mm = 0;    ///< > 0.
  double depth_mm = 0;     ///< The largest distance to the boundary sampled, > 0.
  Eigen::Vector2d lean{0, 0};
  bool apex = false;  ///< The apical dome (not a branch end).

  /// How far a point at in-plane position w (stack frame) and height h
  /// above the contour's plane lies below the dome (mm, along the normal):
  /// > 0 inside it, <= 0 above it or beside the contour.
  double depth_below(const Eigen::Vector2d& w, double h) const;
};

struct DensePointSet {
  std::string group;
  Eigen::Vector3d origin{0, 0, 0}, u{1, 0, 0}, v{0, 1, 0}, normal{0, 0, 1};
  std::vector<Eigen::Vector3d> points;  ///< #P patient-space points (mm).
  std::vector<PointKind> kinds;         ///< #P
  /// #P: index into planes, -1 for cap points, kLongAxisPointPlane for
  /// the points of the long-axis sections.
  std::vector<int> plane_of_point;
  std::vector<ConstraintPlane>
      planes;  ///< Measured layers first, then interpolated ones (not sorted).
  std::vector<CutPlane> cut_planes;  ///< Planar cuts detected in the measured contours
                                     ///< (recon/src/points/cut_planes.h).
  std::vector<GapMatch> gaps;
  /// The stack's long-axis sections (ContourStack::long_axis): oblique
  /// constraint planes of the cut. Their drawn points are measured data
  /// points, their chord points extrapolated ones, after all others.
  std::vector<LongAxisSection> long_axis;
  double slice_spacing_mm = 0;
  bool base_is_first = true;
  bool has_apex = false;
  bool base_from_long_axis = false;  ///< the base came from long-axis contours
  int base_landmarks = 0;            ///< valve points that bounded the base
  /// > 0: the valve points were not used, the farthest of them lying this
  /// far inside the basal slice (mm).
  double base_landmarks_inside_mm = 0;
  /// End slices whose long-axis extension was refused because the long-axis
  /// contours disagree with the slice's contours there (slice id, RMS mm).
  std::vector<std::pair<std::string, EndAgreement>> long_axis_end_disagreements;
  bool apex_from_long_axis = false;  ///< the apex's height and tip came from long-axis contours
  Eigen::Vector3d apex{0, 0, 0};     ///< Extrapolated apex (patient space).
  std::vector<Eigen::Vector3d>
      apex_medial_axis;  ///< Medial axis of the apical contour (patient space).
  /// The apical contour's medial pole on its plane (patient space): the
  /// apical dome's axis runs from here to `apex`.
  Eigen::Vector3d apex_foot{0, 0, 0};
  /// The extrapolated domes (the apex's, and one per branch end).
  std::vector<EndDome> domes;

  /// The points with arrays "kind" (0 measured, 1 interpolated, 2
  /// extrapolated) and "plane", to write as .vtp.
  PointCloud to_cloud() const;
};

/// The diagnostics of `points`, built from `stack`.
PointSetStats point_set_stats(const ContourStack& stack, const DensePointSet& points);

/// Builds the dense point set of a stack. Throws InvalidInputError for a
/// stack with fewer than two layers (one slice cannot be reconstructed in 3D)
/// or a bad parameter; AlgorithmError when interpolation fails.
DensePointSet build_point_set(const ContourStack& stack, const PointSetParams& params = {});

}  // namespace rvbench::recon
