#pragma once
// The stack beyond an end slice, from the long-axis contours that reach
// past it: synthetic short-axis levels whose contours are the end slice's
// contours displaced, along their normals, onto the points where the
// long-axis contours cross each level.
#include <limits>
#include <vector>

#include "rvbench/polygon.h"
#include "stack/stack.h"

namespace rvbench::recon {

/// One synthetic level beyond the end slice.
struct ExtensionLevel {
  double position_mm = 0;          ///< along the stack normal
  std::vector<Polygon2> contours;  ///< CCW, in the stack's (u, v) frame, resampled
};

struct LongAxisExtensionParams {
  double step_mm = 1.5;  ///< distance between levels
  double grid_mm = 0.5;  ///< grid of the displaced contours' distance field
  double resample_spacing_mm = 1.5;
  /// No level beyond this height above the layer (valve points bound the base).
  double max_height_mm = std::numeric_limits<double>::infinity();
  /// Where the sections and the end layer's contours disagree at the layer
  /// itself by more than this (RMS over the contour's interval ends along
  /// the sections' lines, mm), the rule does not apply: the long-axis
  /// contours were drawn in another breath-hold or differently, and
  /// extending the stack by them would cut the end contour away.
  double max_end_disagreement_mm = 2.0;
};

/// How the long-axis sections meet an end layer's contours at the layer.
struct EndAgreement {
  int ends = 0;       ///< Contour interval ends on the sections' lines.
  int unmatched = 0;  ///< Of them, ends with no section end on the same side.
  double rms_mm = 0;  ///< RMS distance of the matched ends to their section ends.
  /// The rule does not apply: an end is unmatched or rms_mm exceeds the limit.
  bool refused = false;
};

/// Levels at step_mm, 2 step_mm, ... beyond layer `k` of `stack` in
/// direction `dir` (+1 / -1 along the normal), up to the farthest reach of
/// its long-axis sections and at most params.max_height_mm. At each level every long-axis section's
/// plane meets the level plane in a line. Along that line, the section's regions cover intervals;
/// so does each contour C of layer k. Each end of C's intervals is matched to the nearest interval
/// end of the section on the same side (entering or leaving). Its displacement is the signed
/// distance of that end from C (positive outside). Where the section covers nothing on the line any
/// more, the wall has ended: the displacement is minus C's largest inscribed radius. The
/// displacements are interpolated linearly along C's arc length (periodically). The level's region
/// is {w : d_C(w) < displacement at the arc position of w's nearest point on C}, with d_C the
/// signed distance to C. Levels end at the first empty one. Empty (the rule does not apply) when no
/// section reaches a step beyond the layer, when fewer than two sections' lines cross a contour of
/// the layer at the layer itself, or when there the sections disagree with the contours by more
/// than params.max_end_disagreement_mm, or a contour end on a section's line has no section end
/// on its side; what was measured is written to `agreement` when given (zeros when not measured).
std::vector<ExtensionLevel> long_axis_extension(const ContourStack& stack, std::size_t k, int dir,
                                                const LongAxisExtensionParams& params = {},
                                                EndAgreement* agreement = nullptr);

}  // namespace rvbench::recon
