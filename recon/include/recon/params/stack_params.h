#pragma once
// Parameters of the stack stage (grouping, patient space, re-orientation,
// resampling, long-axis sections) and of the breath-hold correction.
// Defaults are the method's; recon/docs/parameters.md lists them all.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rvbench::recon {

/// A reconstruction group: structures reconstructed together (paper: RV-RA, RA-PA).
struct StructureGroup {
  std::string name;
  std::vector<std::string> structures;
};

struct GroupingParams {
  std::vector<StructureGroup> groups{{"RV-RA", {"RV", "RA"}}, {"RA-PA", {"RA", "PA"}}};
};

/// The groups as a JSON array of {"name", "structures"}.
nlohmann::json to_json(const GroupingParams& params);
/// Replaces the groups by those of the array `j`. Throws InvalidInputError
/// naming `where` for a non-array, an unknown key or a group without structures.
void read_json(const nlohmann::json& j, GroupingParams& params, const std::string& where);

struct StackParams {
  /// Slices whose normal differs from the stack normal by more than this are an error (deg).
  double parallel_tolerance_deg = 2.0;
  /// Contour points closer than this are merged (mm).
  double duplicate_tolerance_mm = 1e-3;
  /// Dense contours (traced label maps, RTSTRUCT) are first thinned so that
  /// kept points are at least this far apart (mm): bounds every later
  /// stage's cost whatever the input's density.
  double min_point_spacing_mm = 0.1;
  /// Arc-length spacing of the resampled contours (mm).
  double resample_spacing_mm = 1.5;
  /// A self-intersecting contour is replaced by the outline of the region it
  /// encloses (even-odd rule, 0.25 mm grid); false: it is an error.
  bool repair_self_intersections = true;
  /// Long-axis contours of the group's structures join the cut as oblique
  /// constraint sections (recon/docs/long-axis.md); false: short axis only.
  bool long_axis = true;
  /// Long-axis slices within this angle of the short-axis planes are not used (deg).
  double long_axis_min_angle_deg = 20.0;
  /// Long-axis slices whose contours come no nearer than this to the
  /// short-axis contours' bounding box are not used (mm).
  double long_axis_max_gap_mm = 10.0;
  /// Landmarks (valve points) that bound the base of the group holding
  /// base_landmarks_structure...
  std::vector<std::string> base_landmarks{"TRICUSPID_VALVE", "PULMONARY_VALVE"};
  std::string base_landmarks_structure = "RV";
  /// ...unless farther than this from every contour point of the group (mm).
  double base_landmark_max_distance_mm = 20.0;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(
    StackParams, parallel_tolerance_deg, duplicate_tolerance_mm, min_point_spacing_mm,
    resample_spacing_mm, repair_self_intersections, long_axis, long_axis_min_angle_deg,
    long_axis_max_gap_mm, base_landmarks, base_landmarks_structure, base_landmark_max_distance_mm)
/// Throws InvalidInputError naming the field for resample_spacing_mm not
/// finite and > 0, a tolerance, gap or distance not finite and >= 0, or an
/// angle outside [0, 90).
void validate(const StackParams& params);

/// Breath-hold correction: in-plane shifts of the short-axis slices onto
/// the long-axis contours (applied with PointSetParams::breath_hold_correction).
struct BreathHoldParams {
  /// The short-axis structure whose contours are aligned.
  std::string structure = "RV";
  /// Long-axis contours of that structure (biv-me's RV endocardium, whole or
  /// as free wall and septum).
  std::vector<std::string> lax_structures{"RV", "LAX_RV_ENDOCARDIAL", "LAX_RV_FREEWALL",
                                          "LAX_RV_SEPTUM"};
  /// Huber loss scale (mm): crossings farther from the contour count linearly.
  double huber_mm = 1.0;
  /// Fewest crossings, on at least two long-axis planes, for an estimate.
  int min_crossings = 2;
  /// Longer estimates are refused: a wrong match, not a breath-hold (mm).
  double max_shift_mm = 15.0;
  /// Estimates whose crossings stay farther than this (RMS) from the
  /// shifted contour are not applied: a translation does not explain them (mm).
  double max_residual_mm = 2.0;
  /// Long-axis planes within this angle of the short-axis planes are not used (deg).
  double min_plane_angle_deg = 20.0;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(BreathHoldParams, structure, lax_structures,
                                                huber_mm, min_crossings, max_shift_mm,
                                                max_residual_mm, min_plane_angle_deg)
/// Throws InvalidInputError for a scale or bound not finite and > 0, an
/// angle outside [0, 90) or min_crossings < 2.
void validate(const BreathHoldParams& params);

}  // namespace rvbench::recon
