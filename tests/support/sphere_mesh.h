#pragma once
// A sphere mesh the surface tests share: an icosahedron subdivided onto the
// sphere, every vertex on it (a faceted surface inscribed in a smooth one).
#include <algorithm>
#include <cmath>
#include <map>

#include "rvbench/triangle_mesh.h"

namespace rvbench::test_support {

/// `m` (vertices on the sphere of radius r about the origin) with each
/// triangle split in four `levels` times, the new vertices onto the sphere.
inline TriangleMesh subdivide_onto_sphere(TriangleMesh m, int levels, double r) {
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      if (auto it = mid.find(key); it != mid.end()) return it->second;
      m.vertices.push_back(
          r * (m.vertices[static_cast<std::size_t>(a)] + m.vertices[static_cast<std::size_t>(b)])
                  .normalized());
      return mid[key] = static_cast<int>(m.vertices.size()) - 1;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& t : m.triangles) {
      const int ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
      next.push_back({t[0], ab, ca});
      next.push_back({t[1], bc, ab});
      next.push_back({t[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    m.triangles = std::move(next);
  }
  return m;
}

/// An icosahedron of radius r (mm) subdivided onto the sphere: 20 * 4^levels
/// faces; at r = 20 mm, edges 2.7-3.5 mm after 3 levels, 1.4-1.8 after 4,
/// 0.7-0.9 after 5; smallest angle above 50 deg.
inline TriangleMesh icosphere(double r, int levels) {
  using Eigen::Vector3d;
  const double g = (1 + std::sqrt(5.0)) / 2;
  TriangleMesh m;
  for (const Vector3d& v :
       {Vector3d(-1, g, 0), Vector3d(1, g, 0), Vector3d(-1, -g, 0), Vector3d(1, -g, 0),
        Vector3d(0, -1, g), Vector3d(0, 1, g), Vector3d(0, -1, -g), Vector3d(0, 1, -g),
        Vector3d(g, 0, -1), Vector3d(g, 0, 1), Vector3d(-g, 0, -1), Vector3d(-g, 0, 1)})
    m.vertices.push_back(r * v.normalized());
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  return subdivide_onto_sphere(std::move(m), levels, r);
}

}  // namespace rvbench::test_support
