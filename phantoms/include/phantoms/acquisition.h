#pragma once
// Simulated short-axis acquisition: stack planning and contour extraction.
#include <Eigen/Core>
#include <vector>

#include "phantoms/shapes.h"
#include "recon/contours/contours.h"

namespace rvbench::phantoms {

enum class ContourMode {
  Exact,       ///< The exact section sampled along its boundary.
  Rasterised,  ///< The section rasterised over the slab, traced at the 50 % iso-line.
};

struct AcquisitionParams {
  double slice_thickness_mm = 8.0;
  double slice_gap_mm = 0.0;
  /// DICOM PixelSpacing: [row spacing (along Y), column spacing (along X)], mm.
  Eigen::Vector2d pixel_spacing_mm{1.46, 1.46};
  int rows = 192;
  int columns = 192;
  /// 0 = automatic: from the base to one slice beyond the apex.
  int slice_count = 0;
  /// Shift of the whole stack along its normal, mm (positive toward the apex).
  double stack_offset_mm = 0.0;
  /// Tilt of the stack normal against the shape's long axis (oblique stack), deg.
  double stack_tilt_deg = 0.0;
  ContourMode mode = ContourMode::Exact;
  /// Exact mode: largest distance between consecutive contour points, mm.
  double contour_spacing_mm = 0.5;
  /// Rasterised mode: sub-rows per pixel row and depth samples through the slab.
  int raster_subrows = 4;
  int raster_depth_samples = 5;
  /// Structure name given to the contours.
  std::string structure = "RV";
};

/// Plans a short-axis stack on `shape` (normally the ED shape), as a
/// technologist would: stack normal = long axis (tilted by stack_tilt_deg),
/// first slice centred half a spacing below the most basal point (plus
/// stack_offset_mm), spacing = thickness + gap, down to one slice beyond the
/// apex; image centred on the long axis. Throws InvalidInputError for
/// non-positive thickness, spacing or matrix, or a stack that misses the shape.
std::vector<recon::SliceGeometry> plan_short_axis_stack(const Shape& shape,
                                                        const AcquisitionParams& params);

/// Contours of `shape` on each planned slice (one recon::Slice per geometry,
/// ids "sax-00", "sax-01", ...; slices the shape does not reach hold no contour).
/// Throws AlgorithmError when a section has a hole (not representable as
/// contours) or leaves the image matrix.
std::vector<recon::Slice> acquire_contours(const Shape& shape,
                                           const std::vector<recon::SliceGeometry>& stack,
                                           const AcquisitionParams& params);

}  // namespace rvbench::phantoms
