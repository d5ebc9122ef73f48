#pragma once
// Parameters of the point-set stage: matching, interpolation, planar cuts
// and the base and apex ends (section II.B of the paper).
#include <nlohmann/json.hpp>
#include <string>

namespace rvbench::recon {

/// Which end of the stack is the base.
enum class BaseEnd {
  Auto,   ///< The end whose contour area is larger (or the input's "base_end" metadata).
  First,  ///< The lowest position.
  Last,   ///< The highest position.
};
NLOHMANN_JSON_SERIALIZE_ENUM(BaseEnd, {{BaseEnd::Auto, "auto"},
                                       {BaseEnd::First, "first"},
                                       {BaseEnd::Last, "last"}})

/// Point correspondence between one-to-one partner contours
/// (recon/docs/method.md, "Matching"; recon/docs/decisions/correspondence.md).
enum class CorrespondenceMethod {
  ArcLength,       ///< Equal arc fractions after the best cyclic shift.
  MinimalArea,     ///< The least-area triangulated band (Fuchs, Kedem and Uselton 1977).
  MatchedNormals,  ///< Least distance plus disagreement of the contours' normals.
};
NLOHMANN_JSON_SERIALIZE_ENUM(CorrespondenceMethod,
                             {{CorrespondenceMethod::MatchedNormals, "matched-normals"},
                              {CorrespondenceMethod::MinimalArea, "minimal-area"},
                              {CorrespondenceMethod::ArcLength, "arc-length"}})

/// Planar cuts (valve planes, an outflow tract's end) found as straight
/// chords of the measured contours and interpolated across
/// (recon/docs/method.md, "Planar cuts").
struct CutPlaneParams {
  bool enabled = true;
  /// Largest distance of a chord's vertices from its line (mm).
  double line_tolerance_mm = 0.05;
  /// Shortest chord (mm).
  double min_chord_mm = 8;
  /// Largest angle between one plane's chords on different layers (deg).
  double max_angle_deg = 2;
  /// Fewest layers with a chord on one plane.
  int min_layers = 2;
  /// Steepest plane used: angle between its normal and the stack normal
  /// (deg). Steeper planes move their line less than the correspondence follows.
  double max_tilt_deg = 60;
  /// How far a contour vertex may lie beyond a plane's line (mm): a plane
  /// that bounds the shape has every section on its inside.
  double support_tolerance_mm = 1.0;
  /// Grid spacing of the interpolation's signed-distance fields (mm).
  double grid_mm = 0.75;
  /// Also find planes from partial chords: planes bounding one structure of
  /// a union that another crosses (recon/docs/decisions/valve-plane-sweep.md).
  bool partial_planes = true;
  /// A partial plane's chords hold a vertex at least every this many mm
  /// (exact sections are sampled at 0.5 mm, pixel-traced ones per pixel).
  double partial_max_vertex_spacing_mm = 0.75;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(CutPlaneParams, enabled, line_tolerance_mm,
                                                min_chord_mm, max_angle_deg, min_layers,
                                                max_tilt_deg, support_tolerance_mm, grid_mm,
                                                partial_planes, partial_max_vertex_spacing_mm)
/// Throws InvalidInputError (naming the parameter) for a value outside its range.
void validate(const CutPlaneParams& params);

struct PointSetParams {
  /// Target distance between contour layers after interpolation (mm), about
  /// the in-plane point spacing; <= 0: the stack's resampling spacing.
  double layer_spacing_mm = 0;
  bool interpolate = true;
  bool extrapolate = true;
  BaseEnd base_end = BaseEnd::Auto;
  /// How far the surface reaches beyond the basal slice, as a fraction of
  /// the slice spacing; 0.5 is disc summation's slab convention.
  double base_extension_fraction = 0.5;
  /// The cap level is a constraint plane with the basal contours, so the
  /// slab between basal slice and cap is held instead of left to the area term.
  bool base_cap_plane = true;
  /// Bounds of the extrapolated apex height beyond the apical slice, as
  /// fractions of the slice spacing.
  double apex_min_fraction = 0.1;
  double apex_max_fraction = 1.0;
  /// Lateral apex position: the apical contour's medial-axis tip, with this
  /// fraction of the largest inscribed radius.
  double apex_tip_fraction = 0.3;
  /// Grid spacing of the cap points (mm); <= 0: the resampling spacing.
  double cap_grid_mm = 0;
  /// Contours of neighbouring layers that do not overlap are still partners
  /// when their boundaries come within this fraction of the gap (a wall
  /// inclined up to atan(1 / fraction) from the long axis); 0: overlap only.
  double proximity_match_fraction = 1.0;
  CorrespondenceMethod correspondence = CorrespondenceMethod::MatchedNormals;
  /// matched-normals: weight of the normals' disagreement against distance.
  double normal_weight = 8;
  /// Valve-plane sweep, off at 0: pairs whose correspondence moves a point
  /// in-plane by more than sweep_slope times the gap are interpolated by a
  /// sweep (2 is the measured value: recon/docs/decisions/valve-plane-sweep.md).
  double sweep_slope = 0.0;
  /// Shift each short-axis slice onto the long-axis contours first
  /// (BreathHoldParams). Off by default: on the real dense case the two
  /// disagree by more than a shift explains (recon/docs/long-axis.md).
  bool breath_hold_correction = false;
  /// Where long-axis contours reach beyond an end slice, the stack beyond it
  /// comes from them, bounded at the base by the valve points; false: the
  /// cap and dome conventions (recon/docs/long-axis.md).
  bool long_axis_ends = true;
  /// With long_axis_ends, the apex too comes from the long-axis contours
  /// where they reach beyond the apical slice; false: the apical dome,
  /// held inside the cut (cut.dome_inside), at the apex, and the long-axis
  /// contours only at the base.
  bool long_axis_apex = true;
  /// Planar cuts; only planes whose chords lie in the basal half of the stack are used.
  CutPlaneParams cut_planes;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PointSetParams, layer_spacing_mm, interpolate,
                                                extrapolate, base_end, base_extension_fraction,
                                                base_cap_plane, apex_min_fraction,
                                                apex_max_fraction, apex_tip_fraction, cap_grid_mm,
                                                proximity_match_fraction, correspondence,
                                                normal_weight, sweep_slope, breath_hold_correction,
                                                long_axis_ends, long_axis_apex, cut_planes)
/// Throws InvalidInputError (naming the parameter) for a value outside its
/// range, the cut planes' included.
void validate(const PointSetParams& params);

}  // namespace rvbench::recon
