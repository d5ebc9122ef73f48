#include "metrics/volume.h"

#include <algorithm>
#include <boost/sort/spreadsort/integer_sort.hpp>
#include <cstdint>
#include <vector>

#include "rvbench/errors.h"

namespace rvbench {

double mesh_volume_ml(const TriangleMesh& m, bool allow_open) {
  if (m.empty()) throw InvalidInputError("volume: the mesh has no triangles");
  if (!allow_open) {
    // Every undirected edge in exactly two faces; sorted flat keys (this runs
    // several times per reconstruction; a radix sort halves its time).
    std::vector<std::uint64_t> keys;
    keys.reserve(3 * m.triangles.size());
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k) {
        const auto a = static_cast<std::uint32_t>(t[static_cast<std::size_t>(k)]);
        const auto b = static_cast<std::uint32_t>(t[static_cast<std::size_t>((k + 1) % 3)]);
        keys.push_back((static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b));
      }
    boost::sort::spreadsort::integer_sort(keys.begin(), keys.end());
    for (std::size_t i = 0; i < keys.size();) {
      std::size_t j = i;
      while (j < keys.size() && keys[j] == keys[i]) ++j;
      if (j - i != 2)
        throw InvalidInputError(
            "volume: the mesh is not closed (edge " + std::to_string(keys[i] >> 32) + "-" +
            std::to_string(keys[i] & 0xffffffffu) + " has " + std::to_string(j - i) + " faces)");
      i = j;
    }
  }
  // Relative to the centroid of the vertices: less cancellation far from the origin.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& v : m.vertices) c += v;
  c /= static_cast<double>(m.vertices.size());
  double six_v = 0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[static_cast<std::size_t>(t[0])] - c;
    const Eigen::Vector3d b = m.vertices[static_cast<std::size_t>(t[1])] - c;
    const Eigen::Vector3d d = m.vertices[static_cast<std::size_t>(t[2])] - c;
    six_v += a.dot(b.cross(d));
  }
  return six_v / 6000.0;
}

double orient_outward(TriangleMesh& mesh, bool* flipped) {
  const double ml = mesh_volume_ml(mesh, /*allow_open=*/true);
  if (flipped) *flipped = ml < 0;
  if (ml >= 0) return ml;
  for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  return -ml;  // each term of the sum changes sign exactly
}

double mesh_area_mm2(const TriangleMesh& m) {
  double a = 0;
  for (const auto& t : m.triangles)
    a += 0.5 *
         (m.vertices[static_cast<std::size_t>(t[1])] - m.vertices[static_cast<std::size_t>(t[0])])
             .cross(m.vertices[static_cast<std::size_t>(t[2])] -
                    m.vertices[static_cast<std::size_t>(t[0])])
             .norm();
  return a;
}

VolumeError volume_error(double measured, double truth) {
  if (!(truth > 0)) throw InvalidInputError("volume error: the true volume must be > 0");
  return {measured, truth, measured - truth, 100.0 * (measured - truth) / truth};
}

}  // namespace rvbench
