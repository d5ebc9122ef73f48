#include "rvbench/image_geometry.h"

namespace rvbench {

Eigen::Vector3d pixel_to_patient(const SliceGeometry& g, const Eigen::Vector2d& ij) {
  return g.image_position_patient + g.row_direction * (g.pixel_spacing[1] * ij[0]) +
         g.column_direction * (g.pixel_spacing[0] * ij[1]);
}

Eigen::Vector2d patient_to_pixel(const SliceGeometry& g, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = p - g.image_position_patient;
  return {g.row_direction.dot(d) / g.pixel_spacing[1],
          g.column_direction.dot(d) / g.pixel_spacing[0]};
}

double distance_from_plane(const SliceGeometry& g, const Eigen::Vector3d& p) {
  return g.normal().dot(p - g.image_position_patient);
}

}  // namespace rvbench
