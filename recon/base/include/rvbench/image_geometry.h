#pragma once
// Equation (1) of the paper: pixel coordinates to patient space and back.
#include <Eigen/Core>

#include "rvbench/contours.h"

namespace rvbench {

/// P = S + X * PixelSpacing[1] * i + Y * PixelSpacing[0] * j  (mm, patient space).
/// (i, j) = (column, row) index; X and Y as in SliceGeometry. Exact per DICOM.
Eigen::Vector3d pixel_to_patient(const SliceGeometry& g, const Eigen::Vector2d& ij);

/// Inverse of pixel_to_patient for a point on the slice plane: projects p
/// onto the plane first (the out-of-plane component is dropped).
/// Precondition: X and Y orthonormal (validate() checks this).
Eigen::Vector2d patient_to_pixel(const SliceGeometry& g, const Eigen::Vector3d& p);

/// Signed distance of p from the slice plane along normal(), mm.
double distance_from_plane(const SliceGeometry& g, const Eigen::Vector3d& p);

}  // namespace rvbench
