#include "boundary.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <boost/sort/spreadsort/integer_sort.hpp>

#include "metrics/validity.h"

namespace rvbench::recon::detail {
using Eigen::Vector3d;

std::vector<int> components(const TetMesh& m, const std::vector<std::uint8_t>& inside,
                            std::uint8_t label, int& count) {
  std::vector<int> comp(m.tets.size(), -1);
  count = 0;
  std::vector<int> todo;
  for (std::size_t s = 0; s < m.tets.size(); ++s) {
    if (inside[s] != label || comp[s] >= 0) continue;
    comp[s] = count;
    todo.push_back(static_cast<int>(s));
    while (!todo.empty()) {
      const int t = todo.back();
      todo.pop_back();
      for (int n : m.neighbors[static_cast<std::size_t>(t)])
        if (n >= 0 && inside[static_cast<std::size_t>(n)] == label &&
            comp[static_cast<std::size_t>(n)] < 0) {
          comp[static_cast<std::size_t>(n)] = count;
          todo.push_back(n);
        }
    }
    ++count;
  }
  return comp;
}

std::vector<BoundaryFace> boundary_faces(const TetMesh& m, const std::vector<std::uint8_t>& inside,
                                         const std::vector<Vector3d>& pts) {
  std::vector<BoundaryFace> faces;
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    if (!inside[t]) continue;
    for (int j = 0; j < 4; ++j) {
      const int n = m.neighbors[t][static_cast<std::size_t>(j)];
      if (n >= 0 && inside[static_cast<std::size_t>(n)]) continue;
      std::array<int, 3> f{m.tets[t][kFace[j][0]], m.tets[t][kFace[j][1]], m.tets[t][kFace[j][2]]};
      // Outward: the tet's opposite corner on the negative side, decided by
      // CGAL's exact orientation predicate (a floating-point normal gets
      // slivers wrong: TetGen leaves some between coplanar layers).
      auto P = [&](int v) {
        const Vector3d& x = pts[static_cast<std::size_t>(v)];
        return CGAL::Epick::Point_3(x.x(), x.y(), x.z());
      };
      if (CGAL::orientation(P(f[0]), P(f[1]), P(f[2]), P(m.tets[t][static_cast<std::size_t>(j)])) ==
          CGAL::POSITIVE)
        std::swap(f[1], f[2]);
      faces.push_back({f, static_cast<int>(t)});
    }
  }
  return faces;
}

int boundary_genus(const std::vector<BoundaryFace>& faces) {
  std::vector<int> verts;
  std::vector<std::uint64_t> edges;
  for (const auto& f : faces)
    for (int k = 0; k < 3; ++k) {
      const auto a = static_cast<std::uint32_t>(f.v[static_cast<std::size_t>(k)]);
      const auto b = static_cast<std::uint32_t>(f.v[static_cast<std::size_t>((k + 1) % 3)]);
      verts.push_back(static_cast<int>(a));
      edges.push_back((static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b));
    }
  boost::sort::spreadsort::integer_sort(verts.begin(), verts.end());
  boost::sort::spreadsort::integer_sort(edges.begin(), edges.end());
  const auto V = static_cast<long>(std::unique(verts.begin(), verts.end()) - verts.begin());
  const auto E = static_cast<long>(std::unique(edges.begin(), edges.end()) - edges.begin());
  return static_cast<int>((2 - V + E - static_cast<long>(faces.size())) / 2);
}

// Radix-sorted keys instead of ordered maps: this runs after every repair step.
void non_manifold(const std::vector<BoundaryFace>& faces,
                  std::vector<std::pair<int, int>>& bad_edges, std::vector<int>& bad_vertices) {
  std::vector<std::uint64_t> edges;
  edges.reserve(3 * faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const auto a = static_cast<std::uint32_t>(faces[f].v[static_cast<std::size_t>(k)]);
      const auto b = static_cast<std::uint32_t>(faces[f].v[static_cast<std::size_t>((k + 1) % 3)]);
      edges.push_back((static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b));
    }
  boost::sort::spreadsort::integer_sort(edges.begin(), edges.end());
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i != 2)
      bad_edges.emplace_back(static_cast<int>(edges[i] >> 32),
                             static_cast<int>(edges[i] & 0xffffffffu));
    i = j;
  }
  std::vector<std::array<int, 3>> triangles;
  triangles.reserve(faces.size());
  for (const auto& f : faces) triangles.push_back(f.v);
  bad_vertices = non_manifold_fan_vertices(triangles);
}

}  // namespace rvbench::recon::detail
