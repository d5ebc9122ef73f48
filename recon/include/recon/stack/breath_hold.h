#pragma once
// Breath-hold misregistration between short-axis slices, estimated from
// long-axis contours. Each short-axis (SA) plane meets each long-axis (LAX)
// plane in a line; where the LAX contour crosses the SA plane, the SA
// contour should pass too. A slice acquired in another breath-hold is
// displaced in its plane: its shift is the 2D translation that brings its
// contour onto those crossing points, found by robust (Huber) point-to-line
// least squares (each crossing against the contour edge nearest to it,
// iterated), with the LAX slices as the reference. This is the
// intersection-based alignment of Lotjonen et al. (Correction of motion
// artifacts from cardiac cine magnetic resonance images, Academic Radiology
// 12(10), 2005) and Villard et al. (Correction of slice misalignment in
// multi-breath-hold cardiac MRI scans, STACOM 2016), restricted to in-plane
// translations of the SA slices.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rvbench/contours.h"

namespace rvbench::recon {

struct BreathHoldParams {
  /// The SA structure whose contours are aligned.
  std::string structure = "RV";
  /// LAX contours of that structure: these names (biv-me's RV endocardium,
  /// drawn whole or as free wall and septum).
  std::vector<std::string> lax_structures{"RV", "LAX_RV_ENDOCARDIAL", "LAX_RV_FREEWALL",
                                          "LAX_RV_SEPTUM"};
  /// Huber loss scale (mm): crossings farther than this from the contour
  /// count linearly, not quadratically (a LAX contour drawn differently).
  double huber_mm = 1.0;
  /// A slice needs this many crossings for an estimate, on the lines of at
  /// least two LAX planes, and the contour's normals at them must span both
  /// directions (the smaller eigenvalue of their scatter at least 5 % of the
  /// larger); otherwise it keeps shift 0 and a note says why.
  int min_crossings = 2;
  /// An estimate longer than this is refused (shift 0, a warning): a
  /// misregistration that large is a wrong match, not a breath-hold (mm).
  double max_shift_mm = 15.0;
  /// An estimate whose crossings stay farther than this from the shifted
  /// contour (RMS, mm) is not applied: a disagreement a translation cannot
  /// explain is not a breath-hold (contours drawn differently, through-plane
  /// motion), and a warning says so.
  double max_residual_mm = 2.0;
  /// LAX planes within this angle of the SA planes are not used (deg).
  double min_plane_angle_deg = 20.0;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(BreathHoldParams, structure, lax_structures,
                                                huber_mm, min_crossings, max_shift_mm,
                                                max_residual_mm, min_plane_angle_deg)

/// Throws InvalidInputError for a scale or bound not finite and > 0, an
/// angle outside [0, 90) or min_crossings < 2.
void validate(const BreathHoldParams& params);

struct SliceShift {
  std::string slice_id;
  /// The estimated displacement of the slice's contours: along the image's
  /// row direction (X) and column direction (Y), mm; and in patient space.
  Eigen::Vector2d shift_mm{0, 0};
  Eigen::Vector3d shift_patient_mm{0, 0, 0};
  int crossings = 0;         ///< LAX contour points on this SA plane
  double rms_before_mm = 0;  ///< their RMS distance to the SA contour, unshifted
  double rms_after_mm = 0;   ///< and after the shift
  bool estimated = false;    ///< false: shift 0 (see note)
  std::string note;
};

struct BreathHoldResult {
  std::vector<SliceShift> slices;  ///< every SA slice with contours of the structure
  int lax_slices = 0;              ///< LAX slices used
  std::vector<std::string> warnings;
};
void to_json(nlohmann::json& j, const BreathHoldResult& r);

/// Estimates each SA slice's in-plane shift in `frame` against its LAX
/// contours (closed or open polylines). No LAX contour of the structure:
/// every shift 0, no warning. LAX slices parallel to the SA planes, and
/// slices whose crossings cannot fix a shift, are named in the warnings or
/// notes. `source` names the input in messages.
BreathHoldResult estimate_breath_hold_shifts(const Frame& frame, const std::string& source,
                                             const BreathHoldParams& params = {});

/// The frame with each estimated SA slice's contours moved back by its
/// shift (the LAX slices as they were).
Frame apply_breath_hold_shifts(const Frame& frame, const BreathHoldResult& shifts);

}  // namespace rvbench::recon
