// The intersection-free remeshing rule around CGAL's isotropic remeshing.
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "metrics/validity.h"
#include "rvbench/errors.h"
#include "surface/remeshing.h"

namespace rvbench::recon {
using Eigen::Vector3d;

namespace {
// Faces of `out` that intersect others or are degenerate: where the pass
// went wrong. `pairs`: its self-intersecting face pairs, from check_validity.
std::vector<int> trouble_faces(const TriangleMesh& out,
                               const std::vector<std::pair<int, int>>& pairs) {
  std::vector<int> faces;
  for (const auto& [a, b] : pairs) {
    faces.push_back(a);
    faces.push_back(b);
  }
  for (int f : degenerate_face_indices(out)) faces.push_back(f);
  return faces;
}

// Faces of `mesh` with a vertex within `radius` of one of `points` (grid hash).
std::vector<std::uint8_t> faces_near(const TriangleMesh& mesh, const std::vector<Vector3d>& points,
                                     double radius) {
  const double cell = radius;
  auto key = [cell](const Vector3d& x) {
    const auto i = static_cast<long long>(std::floor(x.x() / cell)),
               j = static_cast<long long>(std::floor(x.y() / cell)),
               k = static_cast<long long>(std::floor(x.z() / cell));
    return (i * 73856093LL) ^ (j * 19349663LL) ^ (k * 83492791LL);
  };
  std::unordered_map<long long, std::vector<int>> grid;
  for (std::size_t i = 0; i < points.size(); ++i)
    grid[key(points[i])].push_back(static_cast<int>(i));
  std::vector<std::uint8_t> near(mesh.vertices.size(), 0);
  for (std::size_t vi = 0; vi < mesh.vertices.size(); ++vi) {
    const Vector3d& x = mesh.vertices[vi];
    for (int di = -1; di <= 1 && !near[vi]; ++di)
      for (int dj = -1; dj <= 1 && !near[vi]; ++dj)
        for (int dk = -1; dk <= 1 && !near[vi]; ++dk) {
          auto it = grid.find(key(x + cell * Vector3d(di, dj, dk)));
          if (it == grid.end()) continue;
          for (int q : it->second)
            if ((points[static_cast<std::size_t>(q)] - x).norm() <= radius) {
              near[vi] = 1;
              break;
            }
        }
  }
  std::vector<std::uint8_t> faces(mesh.triangles.size(), 0);
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    for (int vtx : mesh.triangles[f])
      if (near[static_cast<std::size_t>(vtx)]) faces[f] = 1;
  return faces;
}

// One remeshing pass and its check.
struct Attempt {
  bool ran = false;  ///< False when the remesher threw (the input is not a valid halfedge mesh).
  TriangleMesh out;
  MeshValidity validity;
  std::vector<std::pair<int, int>> pairs;
  std::vector<std::uint8_t> from_kept;
};

Attempt attempt(const TriangleMesh& mesh, const RemeshParams& p,
                const std::vector<FaceRemesh>& kept, double kept_target_mm) {
  Attempt a;
  try {
    a.out = isotropic_remesh(mesh, p, kept, kept_target_mm, &a.from_kept);
  } catch (const AlgorithmError&) {
    return a;
  }
  a.ran = true;
  a.validity = check_validity(a.out, &a.pairs);
  return a;
}
}  // namespace

SafeRemeshResult isotropic_remesh_intersection_free(const TriangleMesh& mesh, const RemeshParams& p,
                                                    int max_rounds) {
  if (max_rounds < 1) throw InvalidInputError("remeshing: max_rounds must be >= 1");
  SafeRemeshResult r;
  std::vector<FaceRemesh> kept(mesh.triangles.size(), FaceRemesh::Remesh);
  double radius = 2 * p.target_edge_mm;
  std::vector<Vector3d> trouble;
  for (int round = 0; round < max_rounds; ++round) {
    const int kept_faces =
        static_cast<int>(std::count(kept.begin(), kept.end(), FaceRemesh::KeepThenRefine));
    // With kept faces, the refined pass first: when it is valid (the usual
    // case) it is the result, and the unrefined pass is not needed.
    ++r.stats.rounds;
    Attempt a = attempt(mesh, p, kept, kept_faces > 0 ? 0.5 * p.target_edge_mm : 0);
    bool refined = kept_faces > 0;
    int unrefined = 0;
    if (refined && !(a.ran && a.validity.valid())) {
      // Did the refined faces take part in the failure? Then the same kept
      // faces without refinement may still do; otherwise the main pass
      // failed, which is the same with or without it.
      bool in_refined = !a.ran;
      if (a.ran)
        for (int f : trouble_faces(a.out, a.pairs))
          if (a.from_kept[static_cast<std::size_t>(f)]) in_refined = true;
      // Refine the kept faces near the intersecting refined ones finer, or
      // leave them unrefined (Keep), and try again, at most three times.
      std::vector<FaceRemesh> mode = kept;
      std::vector<Vector3d> bad_refined;
      for (int retry = 0; retry < 3 && in_refined; ++retry) {
        if (!a.ran) break;
        for (int f : trouble_faces(a.out, a.pairs))
          if (a.from_kept[static_cast<std::size_t>(f)])
            for (int vtx : a.out.triangles[static_cast<std::size_t>(f)])
              bad_refined.push_back(a.out.vertices[static_cast<std::size_t>(vtx)]);
        const auto near = faces_near(mesh, bad_refined, p.target_edge_mm);
        // Near a fold of the refined faces: a quarter of the target first,
        // then (a fold again) left unrefined.
        for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
          if (near[f] && mode[f] == FaceRemesh::KeepThenRefine)
            mode[f] = FaceRemesh::KeepThenRefineHalf;
          else if (near[f] && mode[f] == FaceRemesh::KeepThenRefineHalf)
            mode[f] = FaceRemesh::Keep;
        ++r.stats.rounds;
        a = attempt(mesh, p, mode, 0.5 * p.target_edge_mm);
        in_refined = !a.ran;
        if (a.ran && !a.validity.valid())
          for (int f : trouble_faces(a.out, a.pairs))
            if (a.from_kept[static_cast<std::size_t>(f)]) in_refined = true;
      }
      if (a.ran && a.validity.valid()) {
        unrefined = static_cast<int>(std::count(mode.begin(), mode.end(), FaceRemesh::Keep));
      } else if (in_refined) {
        ++r.stats.rounds;
        a = attempt(mesh, p, kept, 0);
        refined = false;
      }
    }
    if (!a.ran) break;
    if (a.validity.valid()) {
      r.mesh = std::move(a.out);
      r.validity = a.validity;
      r.stats.remeshed = true;
      r.stats.kept_faces = kept_faces;
      r.stats.keep_radius_mm = kept_faces > 0 ? radius / 1.5 : 0;
      r.stats.refined_kept = refined;
      r.stats.unrefined_kept_faces = refined ? unrefined : kept_faces;
      return r;
    }
    const MeshValidity& v = a.validity;
    if (!(v.closed() && v.manifold() && v.oriented() && v.outward)) break;  // not a local defect
    if (v.self_intersecting_pairs < 0) break;  // not a halfedge mesh: no location to protect
    const auto faces = trouble_faces(a.out, a.pairs);
    if (faces.empty()) break;
    for (int f : faces)
      for (int vtx : a.out.triangles[static_cast<std::size_t>(f)])
        trouble.push_back(a.out.vertices[static_cast<std::size_t>(vtx)]);
    // Keep every input face with a vertex near a trouble point.
    const auto near = faces_near(mesh, trouble, radius);
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
      if (near[f]) kept[f] = FaceRemesh::KeepThenRefine;
    radius *= 1.5;
  }
  r.mesh = mesh;
  r.stats.remeshed = false;
  return r;
}

}  // namespace rvbench::recon
