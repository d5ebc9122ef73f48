#pragma once
// Internal to recon/: conversion between TriangleMesh and CGAL's
// Surface_mesh, for the .cpp files that run CGAL mesh operations.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <string>
#include <unordered_map>

#include "rvbench/errors.h"
#include "rvbench/triangle_mesh.h"

namespace rvbench::recon::detail {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;

/// Face i of the result is triangle i. Throws AlgorithmError naming `what`
/// when a face cannot be added (not a consistently oriented 2-manifold).
inline SurfaceMesh to_surface_mesh(const TriangleMesh& m, const std::string& what) {
  SurfaceMesh out;
  out.reserve(static_cast<SurfaceMesh::size_type>(m.vertices.size()),
              static_cast<SurfaceMesh::size_type>(3 * m.triangles.size() / 2),
              static_cast<SurfaceMesh::size_type>(m.triangles.size()));
  std::vector<SurfaceMesh::Vertex_index> v;
  v.reserve(m.vertices.size());
  for (const auto& p : m.vertices)
    v.push_back(out.add_vertex(Kernel::Point_3(p.x(), p.y(), p.z())));
  for (const auto& t : m.triangles)
    if (out.add_face(v[static_cast<std::size_t>(t[0])], v[static_cast<std::size_t>(t[1])],
                     v[static_cast<std::size_t>(t[2])]) == SurfaceMesh::null_face())
      throw AlgorithmError(what +
                           ": the mesh is not a valid 2-manifold (a face could not be added)");
  return out;
}

/// The triangles of `m` (removed elements skipped), in face order;
/// on_face(f) is called for each face written.
template <class OnFace>
TriangleMesh from_surface_mesh(const SurfaceMesh& m, OnFace&& on_face) {
  TriangleMesh out;
  std::unordered_map<SurfaceMesh::Vertex_index, int> idx;
  for (auto v : m.vertices()) {
    idx[v] = static_cast<int>(out.vertices.size());
    const auto& p = m.point(v);
    out.vertices.emplace_back(p.x(), p.y(), p.z());
  }
  for (auto f : m.faces()) {
    std::array<int, 3> t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) {
      if (k < 3) t[static_cast<std::size_t>(k)] = idx[v];
      ++k;
    }
    if (k == 3) {
      out.triangles.push_back(t);
      on_face(f);
    }
  }
  return out;
}

inline TriangleMesh from_surface_mesh(const SurfaceMesh& m) {
  return from_surface_mesh(m, [](SurfaceMesh::Face_index) {});
}

}  // namespace rvbench::recon::detail
