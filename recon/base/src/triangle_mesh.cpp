#include "rvbench/triangle_mesh.h"

#include "rvbench/errors.h"

namespace rvbench {

std::pair<Eigen::Vector3d, Eigen::Vector3d> bounding_box(
    const std::vector<Eigen::Vector3d>& points) {
  if (points.empty()) throw InvalidInputError("bounding_box: empty point list");
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return {lo, hi};
}

}  // namespace rvbench
