#pragma once
// Grouping, patient space, re-orientation and resampling: one frame's
// contours of one reconstruction group as a stack of parallel layers.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "recon/stack/long_axis_sections.h"
#include "rvbench/contours.h"
#include "rvbench/polygon.h"

namespace rvbench::recon {

/// A reconstruction group: structures reconstructed together (paper: RV-RA, RA-PA).
struct StructureGroup {
  std::string name;
  std::vector<std::string> structures;
};

struct GroupingParams {
  std::vector<StructureGroup> groups{{"RV-RA", {"RV", "RA"}}, {"RA-PA", {"RA", "PA"}}};
};

struct StackParams {
  /// Slices whose normals differ from the stack normal by more than this are
  /// an error (degrees).
  double parallel_tolerance_deg = 2.0;
  /// Contour points farther apart than this are kept; closer ones merged (mm).
  double duplicate_tolerance_mm = 1e-3;
  /// Dense contours (traced label maps, RTSTRUCT exports: thousands of
  /// points) are thinned first, before anything else looks at them: walking
  /// the contour, a point closer than this to the last one kept is dropped
  /// (radial-distance decimation, linear time). Each dropped point lies
  /// within this distance of a kept one, and a contour keeps at most
  /// perimeter / min_point_spacing_mm points, which bounds the cost of every
  /// later stage whatever the input's density (mm; at least
  /// duplicate_tolerance_mm in effect).
  double min_point_spacing_mm = 0.1;
  /// Arc-length spacing of the resampled contours (mm).
  double resample_spacing_mm = 1.5;
  /// A self-intersecting contour (hand-drawn ones cross themselves where the
  /// free wall and septum overlap) is replaced by the outline of the region
  /// it encloses (even-odd rule), traced on a 0.25 mm signed-distance grid,
  /// keeping the largest loop. false: it is an error.
  bool repair_self_intersections = true;
  /// Long-axis contours of the group's structures join the reconstruction
  /// as oblique constraint sections (recon/stack/long_axis_sections.h,
  /// recon/docs/long-axis.md), with the valve points named below; false:
  /// short-axis contours only. Input without long-axis contours gives the
  /// same surface either way.
  bool long_axis = true;
  /// Long-axis slices within this angle of the short-axis planes are not
  /// used (a warning names them) (deg).
  double long_axis_min_angle_deg = 20.0;
  /// Long-axis slices whose contours come no nearer than this to the
  /// bounding box of the short-axis contours are not used (a warning names
  /// them): they do not meet the stack (mm).
  double long_axis_max_gap_mm = 10.0;
  /// With long_axis: landmarks with these names (valve annulus points)
  /// bound the base of the group holding base_landmarks_structure
  /// (ContourStack::base_landmarks, PointSetParams::long_axis_ends)...
  std::vector<std::string> base_landmarks{"TRICUSPID_VALVE", "PULMONARY_VALVE"};
  std::string base_landmarks_structure = "RV";
  /// ...unless farther than this from every contour point of the group: a
  /// warning names it (mm).
  double base_landmark_max_distance_mm = 20.0;
};

/// The groups as a JSON array of {"name", "structures"}.
nlohmann::json to_json(const GroupingParams& params);
/// Replaces the groups by those of the array `j`. Throws InvalidInputError
/// naming `where` for a non-array, an unknown key or a group without structures.
void read_json(const nlohmann::json& j, GroupingParams& params, const std::string& where);

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(
    StackParams, parallel_tolerance_deg, duplicate_tolerance_mm, min_point_spacing_mm,
    resample_spacing_mm, repair_self_intersections, long_axis, long_axis_min_angle_deg,
    long_axis_max_gap_mm, base_landmarks, base_landmarks_structure, base_landmark_max_distance_mm)
/// Throws InvalidInputError for resample_spacing_mm not finite and > 0,
/// duplicate_tolerance_mm or min_point_spacing_mm not finite and >= 0, or parallel_tolerance_deg
/// outside [0, 90), long_axis_min_angle_deg outside [0, 90) or
/// long_axis_max_gap_mm or base_landmark_max_distance_mm not finite and >= 0.
void validate(const StackParams& params);

/// One layer of the stack: contours on one plane, in the stack's 2D frame.
struct StackLayer {
  double position_mm = 0;          ///< Along the stack normal.
  std::vector<Polygon2> contours;  ///< CCW about the normal, resampled; in (u, v) mm.
  std::vector<Polygon2>
      measured;          ///< The same contours before resampling (CCW, duplicates removed).
  std::string slice_id;  ///< The measured slice it came from.

  /// The drawn contours: `measured` where it holds one per contour, else `contours`.
  const std::vector<Polygon2>& drawn() const {
    return measured.size() == contours.size() ? measured : contours;
  }
};

/// Parallel contour layers in a common frame: patient point
/// P = origin + u * w.x + v * w.y + normal * position (orthonormal u, v, normal).
struct ContourStack {
  std::string group;
  Eigen::Vector3d origin{0, 0, 0};
  Eigen::Vector3d u{1, 0, 0}, v{0, 1, 0}, normal{0, 0, 1};
  std::vector<StackLayer> layers;  ///< Sorted by position, at least one contour each.
  double slice_thickness_mm = 0;
  /// The group's long-axis contours (empty with StackParams::long_axis false).
  std::vector<LongAxisSection> long_axis;
  /// The valve points that bound its base (base_landmarks(); empty with
  /// StackParams::long_axis false).
  std::vector<BaseLandmark> base_landmarks;
  /// What was repaired on the way (a self-intersecting contour replaced by
  /// its outline), each naming source, frame, slice and contour.
  std::vector<std::string> warnings;

  Eigen::Vector3d to_patient(const Eigen::Vector2d& w, double position) const {
    return origin + u * w.x() + v * w.y() + normal * position;
  }
};

/// Builds the stack of `group` from the short-axis slices of `frame`:
/// equation (1) to patient space, projection into a common frame (normal =
/// the first contoured slice's normal), duplicate removal and thinning
/// (StackParams::min_point_spacing_mm), re-orientation CCW (signed area) and
/// arc-length resampling. Several contours of one
/// structure on one slice are kept as separate regions when they do not
/// overlap. The group's long-axis contours become `long_axis`
/// (build_long_axis_sections; its warnings join `warnings`).
/// Returns a stack with no layers when the group has no short-axis contours.
/// Throws InvalidInputError for a bad parameter (validate), and naming
/// `source`, the frame, slice and contour for:
/// a self-intersecting contour (unless repaired, see StackParams), fewer than 3 points at least
/// the thinning distance apart,
/// slices that are not parallel, two overlapping contours of one structure on one slice.
ContourStack build_stack(const Frame& frame, const StructureGroup& group, const std::string& source,
                         const StackParams& params = {});

}  // namespace rvbench::recon
