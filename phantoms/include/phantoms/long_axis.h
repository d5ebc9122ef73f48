#pragma once
// Simulated long-axis acquisition: planes through the ventricle's long axis,
// each acquired in its own breath-hold (the heart displaced by an offset
// that is the same in every frame), so that the truth stays exact.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "phantoms/acquisition.h"
#include "phantoms/shapes.h"
#include "rvbench/contours.h"

namespace rvbench::phantoms {

struct LongAxisParams {
  /// The planes, by their angle about the long axis (deg), measured from the
  /// short-axis images' row direction toward their column direction. Each
  /// plane contains the short-axis stack normal and the line through the
  /// centroid of the largest short-axis section. Empty: no long-axis views.
  std::vector<double> angles_deg;
  /// SD of each plane's breath-hold offset along each of its two in-plane
  /// axes, and across the plane (mm); one draw per subject and plane.
  double shift_sd_mm = 0.0;
  double through_plane_sd_mm = 0.0;

  bool any() const { return !angles_deg.empty(); }
};

struct LongAxisPlane {
  SliceGeometry geometry;  ///< rows run from the base toward the apex
  /// Where the heart was during this plane's breath-hold, relative to the
  /// short-axis stack's reference: the section is that of the shape moved
  /// by this offset (patient mm).
  Eigen::Vector3d offset_mm{0, 0, 0};
};

/// Plans the planes on the ED shape beside its short-axis stack (same
/// matrix, pixel spacing and slice thickness), with their offsets drawn
/// from (seed, subject, plane). Throws InvalidInputError for a non-finite
/// angle or a negative SD, an empty stack, or two planes less than 1 deg
/// apart.
std::vector<LongAxisPlane> plan_long_axis_planes(const Shape& ed,
                                                 const std::vector<SliceGeometry>& stack,
                                                 const AcquisitionParams& acquisition,
                                                 const LongAxisParams& params, std::uint64_t seed,
                                                 int subject);

/// The contours of `shape` (one frame) on each plane: one slice per plane,
/// ids "lax-00", "lax-01", ..., view "LAX", closed contours of
/// acquisition.structure (exact or rasterised as the acquisition says). A
/// plane through the long axis can cut a section with a hole (the crescent's
/// inner surface enclosed by its outer one): the hole is a contour of its
/// own, and the slice's regions combine by the even-odd rule.
/// Throws AlgorithmError as acquire_contours does.
std::vector<Slice> acquire_long_axis(const Shape& shape, const std::vector<LongAxisPlane>& planes,
                                     const AcquisitionParams& acquisition);

}  // namespace rvbench::phantoms
