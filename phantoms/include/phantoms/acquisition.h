#pragma once
// Simulated short-axis acquisition: stack planning and contour extraction.
#include <Eigen/Core>
#include <vector>

#include "phantoms/shapes.h"
#include "rvbench/contours.h"
#include "rvbench/label_volume.h"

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
std::vector<SliceGeometry> plan_short_axis_stack(const Shape& shape,
                                                 const AcquisitionParams& params);

/// Contours of `shape` on each planned slice (one Slice per geometry,
/// ids "<id_prefix>-00", "-01", ...; slices the shape does not reach hold no contour).
/// Throws AlgorithmError when a section has a hole (short-axis contours
/// are regions without holes) unless `keep_holes`, which keeps each hole as
/// a contour of its own (regions of one structure then combine by the
/// even-odd rule, as on long-axis slices), or when a section leaves the
/// image matrix.
std::vector<Slice> acquire_contours(const Shape& shape, const std::vector<SliceGeometry>& stack,
                                    const AcquisitionParams& params,
                                    const std::string& id_prefix = "sax", bool keep_holes = false);

/// Fraction of each pixel of slice `g` covered by `shape` over the slice's
/// slab (raster_depth_samples planes through the thickness, raster_subrows
/// scan lines per pixel row), row-major (columns fastest); empty when the
/// slab misses the shape. `id` names the slice in errors (a section that
/// leaves the image matrix is an AlgorithmError).
std::vector<double> slab_coverage(const Shape& shape, const SliceGeometry& g,
                                  const AcquisitionParams& params, const std::string& id);

/// A segmentation of the acquisition: frame t's shape over each slice's
/// slab (slab_coverage), the voxels covered at least half labelled `label`,
/// the others 0 (the label-map counterpart of ContourMode::Rasterised,
/// whose contours are the coverage's 50 % iso-line). The slices must be
/// equally spaced on one line (as planned); the voxel-to-patient transform
/// is theirs. Throws InvalidInputError for no frames or slices, label 0, or
/// slices off one line.
LabelVolume acquire_label_volume(const std::vector<const Shape*>& frames,
                                 const std::vector<SliceGeometry>& stack,
                                 const AcquisitionParams& params, std::int32_t label = 1);

}  // namespace rvbench::phantoms
