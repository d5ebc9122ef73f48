#pragma once
// The project's triangle mesh: the one type every library exchanges.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <map>
#include <string>
#include <vector>

namespace rvbench {

/// A triangle mesh in patient coordinates (mm).
/// vertices: #V points; triangles: #F index triples, counter-clockwise seen
/// from outside for a closed, outward-oriented surface.
/// point_data / cell_data: optional named scalar arrays (#V resp. #F values)
/// written to .vtp files, e.g. per-vertex distance to truth.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
  std::map<std::string, std::vector<double>> point_data;
  std::map<std::string, std::vector<double>> cell_data;

  bool empty() const { return triangles.empty(); }
};

/// A point cloud with named per-point scalar arrays (#P values each).
struct PointCloud {
  std::vector<Eigen::Vector3d> points;
  std::map<std::string, std::vector<double>> point_data;
};

/// Axis-aligned bounds of a point list. Throws InvalidInputError when empty.
std::pair<Eigen::Vector3d, Eigen::Vector3d> bounding_box(
    const std::vector<Eigen::Vector3d>& points);

}  // namespace rvbench
