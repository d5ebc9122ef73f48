#include "cut/cut_surface.h"

#include <unordered_map>

#include "boundary.h"
#include "rvbench/errors.h"

namespace rvbench::recon {

TriangleMesh extract_cut_surface(const TetMesh& mesh, const std::vector<std::uint8_t>& inside,
                                 const std::vector<Eigen::Vector3d>& points) {
  TriangleMesh surface;
  std::unordered_map<int, int> remap;
  for (const auto& f : detail::boundary_faces(mesh, inside, points)) {
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      const int v = f.v[static_cast<std::size_t>(k)];
      auto it = remap.find(v);
      if (it == remap.end()) {
        it = remap.emplace(v, static_cast<int>(surface.vertices.size())).first;
        surface.vertices.push_back(points[static_cast<std::size_t>(v)]);
      }
      tri[static_cast<std::size_t>(k)] = it->second;
    }
    surface.triangles.push_back(tri);
  }
  if (surface.triangles.empty()) throw AlgorithmError("graph cut: no surface");
  return surface;
}

}  // namespace rvbench::recon
