#pragma once
// Volume and area of triangle meshes, and volume error against a truth.
#include "rvbench/triangle_mesh.h"

namespace rvbench {

/// Enclosed volume in mL (divergence theorem: sum of signed tetrahedra to the
/// origin / 6, mm^3 -> mL). Exact for a closed, consistently oriented mesh;
/// positive when oriented outward. Throws InvalidInputError for an empty
/// mesh and, unless allow_open, for a mesh with boundary or non-manifold
/// edges (its "volume" would be meaningless).
double mesh_volume_ml(const TriangleMesh& mesh, bool allow_open = false);

/// Turns a consistently oriented mesh outward: when its signed volume
/// (mesh_volume_ml with allow_open) is negative, every triangle is flipped.
/// Returns the volume after, mL; `flipped` (when given) says whether it was
/// turned. Throws InvalidInputError for an empty mesh.
double orient_outward(TriangleMesh& mesh, bool* flipped = nullptr);

/// Total triangle area, mm^2.
double mesh_area_mm2(const TriangleMesh& mesh);

struct VolumeError {
  double measured_ml = 0;
  double truth_ml = 0;
  double error_ml = 0;       ///< measured - truth
  double error_percent = 0;  ///< 100 (measured - truth) / truth
};

/// Throws InvalidInputError when truth_ml <= 0.
VolumeError volume_error(double measured_ml, double truth_ml);

}  // namespace rvbench
