#pragma once
// A peer method: contour stacking by VTK's vtkVoxelContoursToSurfaceFilter
// (a signed distance of each slice's contours on a grid, slices stacked as
// a volume, its zero surface by marching cubes; the "contour stacking"
// approach of Lorensen's VTK examples). The filter wants contours on
// consecutive integer z planes with integer x, y at unit sampling: the
// stack's frame is mapped to that grid and the surface back.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rvbench/contours.h"
#include "rvbench/triangle_mesh.h"

namespace rvbench::recon {

struct VoxelContoursParams {
  /// In-plane grid spacing (mm): contour points are rounded to it.
  double resolution_mm = 0.5;
  /// Structures reconstructed together (one surface of their union).
  std::vector<std::string> structures{"RV"};
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(VoxelContoursParams, resolution_mm, structures)

/// Throws InvalidInputError for a resolution not finite and in (0, 10] mm or
/// no structures.
void validate(const VoxelContoursParams& params);

struct VoxelContoursResult {
  TriangleMesh mesh;  ///< Patient space (mm).
  double volume_ml = 0;
  int contoured_slices = 0;
  /// Slice gaps differ by more than 1 %: the filter's integer z is mapped
  /// back piecewise linearly through the slices' own positions (recorded
  /// here, so that a study can tell).
  bool uneven_spacing = false;
  std::vector<std::string> warnings;
};

/// The surface of the frame's short-axis contours of `params.structures`:
/// the stack (build_stack: patient space, a common frame, CCW), its drawn
/// contours rounded to the grid, consecutive layers on consecutive z; the
/// filter's surface mapped back (z through the layers' positions,
/// extrapolated beyond the end layers with the end gaps) and oriented
/// outward. Throws InvalidInputError for fewer than two contoured slices
/// or a bad parameter, AlgorithmError when the filter returns no surface.
/// The mesh is not checked here: callers measure its validity.
VoxelContoursResult voxel_contours_surface(const Frame& frame, const std::string& source,
                                           const VoxelContoursParams& params = {});

}  // namespace rvbench::recon
