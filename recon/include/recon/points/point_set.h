#pragma once
// Section II.B of the paper: matching, interpolation and apical
// extrapolation, turning a contour stack into a dense 3D point set with the
// per-plane inside/outside information the graph cut uses as constraints.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "recon/points/correspondence.h"
#include "recon/points/cut_planes.h"
#include "recon/stack/stack.h"
#include "rvbench/triangle_mesh.h"

namespace rvbench::recon {

/// DensePointSet::plane_of_point of a long-axis section's points.
inline constexpr int kLongAxisPointPlane = -3;

enum class PointKind : int { Measured = 0, Interpolated = 1, Extrapolated = 2 };

/// Which end of the stack is the base.
enum class BaseEnd {
  Auto,   ///< The end whose contour area is larger (or the input's "base_end" metadata).
  First,  ///< The lowest position.
  Last,   ///< The highest position.
};
NLOHMANN_JSON_SERIALIZE_ENUM(BaseEnd, {{BaseEnd::Auto, "auto"},
                                       {BaseEnd::First, "first"},
                                       {BaseEnd::Last, "last"}})

/// A plane of known contours (measured or interpolated): the graph cut's
/// hard constraints. Contours in the stack's (u, v) frame, CCW.
struct ConstraintPlane {
  double position_mm = 0;
  std::vector<Polygon2> contours;
  bool measured = false;
};

struct PointSetParams {
  /// Target distance between contour layers after interpolation (mm); about
  /// the in-plane point spacing. <= 0: the stack's resampling spacing.
  double layer_spacing_mm = 0;
  bool interpolate = true;
  bool extrapolate = true;
  BaseEnd base_end = BaseEnd::Auto;
  /// How far the surface reaches beyond the basal slice, as a fraction of the
  /// slice spacing. 0.5 = the slab convention of disc summation (each contour
  /// stands for a slab centred on its plane).
  double base_extension_fraction = 0.5;
  /// The cap level is a constraint plane with the basal contours: the slab
  /// between the basal slice and the cap is constrained (inside the basal
  /// contours source, outside sink) instead of left to the area term.
  bool base_cap_plane = true;
  /// Bounds of the extrapolated apex height beyond the apical slice, as
  /// fractions of the slice spacing.
  double apex_min_fraction = 0.1;
  double apex_max_fraction = 1.0;
  /// Lateral apex position: medial_tip_centre of the apical contour's
  /// medial axis with this fraction of the largest inscribed radius.
  double apex_tip_fraction = 0.3;
  /// Grid spacing of the cap points (mm); <= 0: the resampling spacing.
  double cap_grid_mm = 0;
  /// Contours of neighbouring layers whose regions do not overlap are still
  /// partners (one to one, both otherwise unmatched) when their boundaries
  /// come within this fraction of the gap between the layers: a wall
  /// inclined at up to atan(1 / fraction) from the long axis. Thin apical
  /// crescents of an oblique shell do not overlap from slice to slice
  /// (the crescent phantom's last two: 4 mm thick, 8 mm apart). 0: overlap only.
  double proximity_match_fraction = 1.0;
  /// Point correspondence of one-to-one partners (recon/points/correspondence.h):
  /// matched normals, the least-area band between the two contours, or equal
  /// arc fractions after the best cyclic shift.
  CorrespondenceMethod correspondence = CorrespondenceMethod::MatchedNormals;
  /// matched-normals: weight of the normals' disagreement against distance
  /// (CorrespondenceParams::normal_weight).
  double normal_weight = 8;
  /// Valve-plane sweep (off by default). When > 0, one-to-one pairs whose
  /// point correspondence moves some point in-plane by more than
  /// sweep_slope times the gap (a surface inclined more than
  /// atan(sweep_slope) from the long axis) are interpolated by a sweep
  /// (recon/points/sweep_interpolation.h) instead of along the correspondence.
  /// 2 (63 deg) is the value measured (recon/docs/decisions/valve-plane-sweep.md).
  double sweep_slope = 0.0;
  /// Before anything else, shift each short-axis slice in its plane onto
  /// the frame's long-axis contours (recon/stack/breath_hold.h, tuned by
  /// ReconParams::breath_hold). Acts only where long-axis contours of the
  /// structure are present. Off by default: on the real dense case the
  /// long-axis and short-axis RV contours disagree by 4-12 mm RMS, more than
  /// any shift explains, and most slices' estimates are refused (see
  /// recon/docs/long-axis.md).
  bool breath_hold_correction = false;
  /// Where long-axis contours (ContourStack::long_axis) reach beyond an end
  /// slice and at least two of them cross its contours, the stack beyond it
  /// comes from them (recon/points/long_axis_extension.h): synthetic levels
  /// every layer spacing, in place of the base cap or the apical dome.
  /// Valve points (ContourStack::base_landmarks) bound the base: the levels
  /// stop at the farthest of them, and a flat cap, where the levels do not
  /// apply, stands at their mean height. false: the cap and the dome as
  /// without long-axis contours.
  bool long_axis_ends = true;
  /// Planar cuts (recon/points/cut_planes.h): one-to-one pairs of which either
  /// contour has a chord on a detected plane are interpolated as the wall
  /// clipped by that plane's line at each level (before the sweep and the
  /// correspondence are tried). Only planes whose chords lie in the basal
  /// half of the stack are used (valve planes, the outflow tract's end).
  CutPlaneParams cut_planes;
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
  std::vector<CutPlane>
      cut_planes;  ///< Planar cuts detected in the measured contours (recon/points/cut_planes.h).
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
  std::vector<std::pair<std::string, double>> long_axis_end_disagreements;
  bool apex_from_long_axis = false;  ///< the apex's height and tip came from long-axis contours
  Eigen::Vector3d apex{0, 0, 0};     ///< Extrapolated apex (patient space).
  std::vector<Eigen::Vector3d>
      apex_medial_axis;  ///< Medial axis of the apical contour (patient space).
  /// The apical contour's medial pole on its plane (patient space): the
  /// apical dome's axis runs from here to `apex`.
  Eigen::Vector3d apex_foot{0, 0, 0};

  /// The points with arrays "kind" (0 measured, 1 interpolated, 2
  /// extrapolated) and "plane", to write as .vtp.
  PointCloud to_cloud() const;
};

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PointSetParams, layer_spacing_mm, interpolate,
                                                extrapolate, base_end, base_extension_fraction,
                                                base_cap_plane, apex_min_fraction,
                                                apex_max_fraction, apex_tip_fraction, cap_grid_mm,
                                                proximity_match_fraction, correspondence,
                                                normal_weight, sweep_slope, breath_hold_correction,
                                                long_axis_ends, cut_planes)
/// Throws InvalidInputError (naming the parameter) for a value outside its
/// range, the cut planes' included (validate(CutPlaneParams)).
void validate(const PointSetParams& params);

/// Builds the dense point set of a stack. Throws InvalidInputError for a
/// stack with fewer than two layers (one slice cannot be reconstructed in 3D)
/// or a bad parameter; AlgorithmError when interpolation fails.
DensePointSet build_point_set(const ContourStack& stack, const PointSetParams& params = {});

}  // namespace rvbench::recon
