#pragma once
// Long-axis (LAX) contours as oblique constraint sections of one
// reconstruction group: the graph cut holds the tetrahedra a LAX plane cuts
// to that plane's contours, as it holds those between short-axis planes
// (recon/src/cut/terminals.h), and the contour points join the data points.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "rvbench/contours.h"
#include "rvbench/polygon.h"

namespace rvbench::recon {

struct ContourStack;
struct StructureGroup;
struct StackParams;

/// The group's contours on one LAX slice, in the slice's own frame:
/// patient point P = origin + u * w.x + v * w.y (orthonormal u, v; normal = u x v).
struct LongAxisSection {
  std::string slice_id;
  Eigen::Vector3d origin{0, 0, 0}, u{1, 0, 0}, v{0, 1, 0}, normal{0, 0, 1};
  /// Closed loops in (u, v) mm, thinned like the short-axis contours. A
  /// point of the plane is inside the group when it lies inside an odd
  /// number of them (even-odd rule: a hole's loop cuts it out). An open
  /// polyline (Contour::closed false, the valve side left open as drawn) is
  /// closed by the straight chord between its ends: the valve line.
  std::vector<Polygon2> regions;
  /// The drawn contours resampled at StackParams::resample_spacing_mm
  /// (patient space, mm): measured data points.
  std::vector<Eigen::Vector3d> drawn_points;
  /// Points on the closing chords of open polylines at the same spacing,
  /// ends excluded (patient space, mm): the base the contour implies, not
  /// drawn data.
  std::vector<Eigen::Vector3d> chord_points;

  Eigen::Vector2d in_plane(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - origin;
    return {d.dot(u), d.dot(v)};
  }
  double signed_distance(const Eigen::Vector3d& p) const { return normal.dot(p - origin); }
};

/// A valve point that bounds a group's base (StackParams::base_landmarks).
struct BaseLandmark {
  std::string name, slice_id;
  Eigen::Vector3d point{0, 0, 0};  ///< patient space (mm)
};

/// The valve points of `frame` that bound the base of `group`: landmarks
/// named in StackParams::base_landmarks, for a group holding
/// StackParams::base_landmarks_structure, on any slice. A point farther than
/// StackParams::base_landmark_max_distance_mm from every contour point of
/// the group (short-axis layers of `stack` and its long-axis sections) is
/// not used, and a warning names source, frame, slice and landmark.
/// Nothing when StackParams::long_axis is false or the stack has no layers.
std::vector<BaseLandmark> base_landmarks(const Frame& frame, const StructureGroup& group,
                                         const ContourStack& stack, const std::string& source,
                                         const StackParams& params,
                                         std::vector<std::string>& warnings);

/// The LAX sections of `group` in `frame`, for the stack built from its
/// short-axis slices. A LAX contour belongs to the group when its structure
/// is one of the group's. Contours are thinned as on short-axis slices
/// (StackParams::min_point_spacing_mm); a self-intersecting loop is
/// replaced by the outline of the region it encloses (a warning), or is an
/// error when StackParams::repair_self_intersections is false.
/// Not used, each with a warning naming source, frame and slice appended to
/// `warnings`: a slice within StackParams::long_axis_min_angle_deg of the
/// short-axis planes; a slice whose contours come no nearer than
/// StackParams::long_axis_max_gap_mm to the short-axis contours' bounding
/// box; a contour enclosing no area. Throws InvalidInputError naming the
/// slice and contour for a non-finite point or fewer than 3 distinct points.
/// Returns nothing when the stack has no layers or
/// StackParams::long_axis is false.
std::vector<LongAxisSection> build_long_axis_sections(
    const Frame& frame, const StructureGroup& group, const ContourStack& stack,
    const std::string& source, const StackParams& params, std::vector<std::string>& warnings);

}  // namespace rvbench::recon
