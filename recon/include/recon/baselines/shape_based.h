#pragma once
// A peer method: shape-based interpolation (Raya and Udupa, IEEE TMI 9(1)
// 1990; Herman, Zheng and Bucholtz, IEEE CG&A 12(3) 1992). Each slice's
// contours become a signed distance image (negative inside); the images are
// interpolated linearly along the stack normal between neighbouring slices;
// the interpolated volume's zero level set, extracted by VTK's flying edges,
// is the surface. Beyond the end slices the surface is the end contour
// extruded by `end_extension_slices` of the end gap and capped flat: 0.5
// is the convention of disc summation (half a slice beyond each end), 0
// caps at the end slices.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rvbench/contours.h"
#include "rvbench/triangle_mesh.h"

namespace rvbench::recon {

struct ShapeBasedParams {
  /// In-plane grid spacing of the distance images (mm).
  double resolution_mm = 0.5;
  /// Sampling of the interpolated volume along the stack normal (mm).
  double slice_resolution_mm = 0.5;
  /// Extrusion beyond each end slice, as a fraction of the end slice gap.
  double end_extension_slices = 0.5;
  /// Structures reconstructed together (one surface of their union).
  std::vector<std::string> structures{"RV"};
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ShapeBasedParams, resolution_mm,
                                                slice_resolution_mm, end_extension_slices,
                                                structures)

/// Throws InvalidInputError for a resolution not finite and in (0, 10] mm,
/// an extension not in [0, 2] or no structures.
void validate(const ShapeBasedParams& params);

struct ShapeBasedResult {
  TriangleMesh mesh;  ///< Patient space (mm), oriented outward.
  double volume_ml = 0;
  int contoured_slices = 0;
  long long voxels = 0;  ///< Samples of the interpolated volume.
  std::vector<std::string> warnings;
};

/// The surface of the frame's short-axis contours of `params.structures`
/// (build_stack: patient space, a common frame). Slices need not be evenly
/// spaced: interpolation uses each slice's own position. Throws
/// InvalidInputError for fewer than two contoured slices, a bad parameter
/// or a grid of more than 2^26 samples (the message names the size and a
/// coarser resolution), AlgorithmError when no surface is extracted. The
/// mesh is not checked here: callers measure its validity.
ShapeBasedResult shape_based_surface(const Frame& frame, const std::string& source,
                                     const ShapeBasedParams& params = {});

}  // namespace rvbench::recon
