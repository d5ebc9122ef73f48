// The intersection-free remeshing rule around CGAL's isotropic remeshing.
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "metrics/errors.h"
#include "metrics/validity.h"
#include "recon/remeshing.h"

namespace rvbench::recon {
using Eigen::Vector3d;

namespace {
// Output vertices of faces that intersect others or are degenerate: where
// the pass went wrong.
// `pairs`: its self-intersecting face pairs, from check_validity.
std::vector<Vector3d> trouble_points(const TriangleMesh& out, const std::vector<std::pair<int, int>>& pairs) {
  std::vector<int> faces;
  for (const auto& [a, b] : pairs) {
    faces.push_back(a);
    faces.push_back(b);
  }
  for (int f : degenerate_face_indices(out)) faces.push_back(f);
  std::vector<Vector3d> pts;
  for (int f : faces)
    for (int v : out.triangles[static_cast<std::size_t>(f)]) pts.push_back(out.vertices[static_cast<std::size_t>(v)]);
  return pts;
}
}  // namespace

SafeRemeshResult isotropic_remesh_intersection_free(const TriangleMesh& mesh, const RemeshParams& p, int max_rounds) {
  if (max_rounds < 1) throw InvalidInputError("remeshing: max_rounds must be >= 1");
  SafeRemeshResult r;
  std::vector<std::uint8_t> kept(mesh.triangles.size(), 0);
  double radius = 2 * p.target_edge_mm;
  std::vector<Vector3d> trouble;
  for (int round = 0; round < max_rounds; ++round) {
    ++r.rounds;
    TriangleMesh out;
    try {
      out = isotropic_remesh(mesh, p, kept);
    } catch (const AlgorithmError&) {
      break;
    }
    std::vector<std::pair<int, int>> pairs;
    const MeshValidity v = check_validity(out, &pairs);
    if (v.valid()) {
      r.mesh = std::move(out);
      r.validity = v;
      r.remeshed = true;
      r.kept_faces = static_cast<int>(std::count(kept.begin(), kept.end(), 1));
      r.keep_radius_mm = r.kept_faces > 0 ? radius / 1.5 : 0;
      if (r.kept_faces > 0) {
        try {
          TriangleMesh refined = isotropic_remesh(mesh, p, kept, 0.5 * p.target_edge_mm);
          const MeshValidity rv = check_validity(refined);
          if (rv.valid()) {
            r.mesh = std::move(refined);
            r.validity = rv;
            r.refined_kept = true;
          }
        } catch (const AlgorithmError&) {
          // Keep the unrefined result.
        }
      }
      return r;
    }
    if (!(v.closed() && v.manifold() && v.oriented() && v.outward)) break;  // not a local defect
    if (v.self_intersecting_pairs < 0) break;  // not a halfedge mesh: no location to protect
    const auto pts = trouble_points(out, pairs);
    if (pts.empty()) break;
    trouble.insert(trouble.end(), pts.begin(), pts.end());
    // Keep every input face with a vertex near a trouble point (grid hash).
    const double cell = radius;
    auto key = [cell](const Vector3d& x) {
      const auto i = static_cast<long long>(std::floor(x.x() / cell)), j = static_cast<long long>(std::floor(x.y() / cell)),
                 k = static_cast<long long>(std::floor(x.z() / cell));
      return (i * 73856093LL) ^ (j * 19349663LL) ^ (k * 83492791LL);
    };
    std::unordered_map<long long, std::vector<int>> grid;
    for (std::size_t i = 0; i < trouble.size(); ++i) grid[key(trouble[i])].push_back(static_cast<int>(i));
    std::vector<std::uint8_t> near(mesh.vertices.size(), 0);
    for (std::size_t vi = 0; vi < mesh.vertices.size(); ++vi) {
      const Vector3d& x = mesh.vertices[vi];
      for (int a = -1; a <= 1 && !near[vi]; ++a)
        for (int b = -1; b <= 1 && !near[vi]; ++b)
          for (int c = -1; c <= 1 && !near[vi]; ++c) {
            auto it = grid.find(key(x + cell * Vector3d(a, b, c)));
            if (it == grid.end()) continue;
            for (int q : it->second)
              if ((trouble[static_cast<std::size_t>(q)] - x).norm() <= radius) {
                near[vi] = 1;
                break;
              }
          }
    }
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
      for (int vtx : mesh.triangles[f])
        if (near[static_cast<std::size_t>(vtx)]) kept[f] = 1;
    radius *= 1.5;
  }
  r.mesh = mesh;
  r.remeshed = false;
  return r;
}

}  // namespace rvbench::recon
