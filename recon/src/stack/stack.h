#pragma once
// Grouping, patient space, re-orientation and resampling: one frame's
// contours of one reconstruction group as a stack of parallel layers.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "recon/params/stack_params.h"
#include "rvbench/contours.h"
#include "rvbench/polygon.h"
#include "stack/long_axis_sections.h"

namespace rvbench::recon {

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
  /// The group's structures, and those of them with short-axis contours here.
  std::vector<std::string> group_structures, structures;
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

/// "RV-RA", or "RV-RA (contours: RV)" when not every structure of the
/// group has contours in the stack: how messages name the group.
std::string group_label(const ContourStack& stack);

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
