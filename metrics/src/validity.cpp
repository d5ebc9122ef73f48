#include "metrics/validity.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <functional>
#include <iterator>
#include <map>
#include <numeric>
#include <sstream>

#include "metrics/errors.h"

namespace rvbench {

std::string MeshValidity::summary() const {
  if (valid()) return "ok";
  std::ostringstream os;
  const char* sep = "";
  auto add = [&](bool bad, const std::string& what) {
    if (bad) {
      os << sep << what;
      sep = ", ";
    }
  };
  add(boundary_edges > 0, std::to_string(boundary_edges) + " boundary edges");
  add(non_manifold_edges > 0, std::to_string(non_manifold_edges) + " non-manifold edges");
  add(non_manifold_vertices > 0, std::to_string(non_manifold_vertices) + " non-manifold vertices");
  add(inconsistent_edges > 0, std::to_string(inconsistent_edges) + " inconsistently oriented edges");
  add(!outward, "not outward oriented");
  add(degenerate_faces > 0, std::to_string(degenerate_faces) + " degenerate faces");
  add(self_intersecting_pairs > 0, std::to_string(self_intersecting_pairs) + " self-intersecting face pairs");
  add(self_intersecting_pairs < 0, "self-intersections not checked");
  return os.str();
}

MeshValidity check_validity(const TriangleMesh& m) {
  if (m.empty()) throw InvalidInputError("validity: the mesh has no triangles");
  const int nv = static_cast<int>(m.vertices.size());
  for (const auto& t : m.triangles)
    for (int v : t)
      if (v < 0 || v >= nv) throw InvalidInputError("validity: a triangle index is out of range");
  MeshValidity r;
  r.faces = static_cast<int>(m.triangles.size());
  // Directed edge uses.
  std::map<std::pair<int, int>, std::pair<int, int>> uses;  // undirected -> (forward count, backward count)
  std::vector<char> used(m.vertices.size(), 0);
  auto [lo, hi] = bounding_box(m.vertices);
  const double diag2 = (hi - lo).squaredNorm();
  for (const auto& t : m.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
      used[static_cast<std::size_t>(a)] = 1;
      auto& u = uses[{std::min(a, b), std::max(a, b)}];
      (a < b ? u.first : u.second)++;
    }
    const auto& A = m.vertices[static_cast<std::size_t>(t[0])];
    const double area2 = (m.vertices[static_cast<std::size_t>(t[1])] - A).cross(m.vertices[static_cast<std::size_t>(t[2])] - A).squaredNorm();
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || area2 <= 1e-24 * diag2 * diag2) ++r.degenerate_faces;
  }
  r.edges = static_cast<int>(uses.size());
  for (const auto& [e, c] : uses) {
    const int total = c.first + c.second;
    if (total == 1) ++r.boundary_edges;
    else if (total > 2) ++r.non_manifold_edges;
    else if (c.first != 1) ++r.inconsistent_edges;
  }
  r.vertices = static_cast<int>(std::count(used.begin(), used.end(), 1));
  r.euler_characteristic = r.vertices - r.edges + r.faces;
  // Fans around vertices, and face components, by union-find.
  std::vector<int> parent(m.triangles.size());
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> find = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;
  std::vector<std::vector<int>> vertex_faces(m.vertices.size());
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = m.triangles[f][static_cast<std::size_t>(k)], b = m.triangles[f][static_cast<std::size_t>((k + 1) % 3)];
      edge_faces[{std::min(a, b), std::max(a, b)}].push_back(static_cast<int>(f));
      vertex_faces[static_cast<std::size_t>(a)].push_back(static_cast<int>(f));
    }
  for (const auto& [e, fs] : edge_faces)
    for (std::size_t i = 1; i < fs.size(); ++i) parent[static_cast<std::size_t>(find(fs[i]))] = find(fs[0]);
  for (std::size_t f = 0; f < parent.size(); ++f) r.components += find(static_cast<int>(f)) == static_cast<int>(f);
  for (std::size_t v = 0; v < vertex_faces.size(); ++v) {
    const auto& fs = vertex_faces[v];
    if (fs.size() < 2) continue;
    std::map<int, int> local;  // face -> local index
    std::vector<int> lp(fs.size());
    std::iota(lp.begin(), lp.end(), 0);
    std::function<int(int)> lf = [&](int x) { return lp[static_cast<std::size_t>(x)] == x ? x : lp[static_cast<std::size_t>(x)] = lf(lp[static_cast<std::size_t>(x)]); };
    for (std::size_t i = 0; i < fs.size(); ++i) local[fs[i]] = static_cast<int>(i);
    for (std::size_t i = 0; i < fs.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const int w = m.triangles[static_cast<std::size_t>(fs[i])][static_cast<std::size_t>(k)];
        if (w == static_cast<int>(v)) continue;
        for (int g : edge_faces[{std::min<int>(static_cast<int>(v), w), std::max<int>(static_cast<int>(v), w)}]) {
          auto it = local.find(g);
          if (it != local.end()) lp[static_cast<std::size_t>(lf(static_cast<int>(i)))] = lf(it->second);
        }
      }
    int roots = 0;
    for (std::size_t i = 0; i < fs.size(); ++i) roots += lf(static_cast<int>(i)) == static_cast<int>(i);
    if (roots > 1) ++r.non_manifold_vertices;
  }
  // Outward: every component has positive signed volume.
  {
    std::map<int, double> vol;
    const Eigen::Vector3d c = 0.5 * (lo + hi);
    for (std::size_t f = 0; f < m.triangles.size(); ++f) {
      const auto& t = m.triangles[f];
      vol[find(static_cast<int>(f))] += (m.vertices[static_cast<std::size_t>(t[0])] - c)
                                            .dot((m.vertices[static_cast<std::size_t>(t[1])] - c).cross(m.vertices[static_cast<std::size_t>(t[2])] - c));
    }
    r.outward = true;
    for (const auto& [k, v] : vol) r.outward = r.outward && v > 0;
  }
  if (r.closed() && r.manifold()) r.genus = (2 * r.components - r.euler_characteristic) / 2;
  // Self-intersections with CGAL on a valid halfedge mesh.
  if (r.manifold() && r.inconsistent_edges == 0) {
    using K = CGAL::Exact_predicates_inexact_constructions_kernel;
    CGAL::Surface_mesh<K::Point_3> sm;
    std::vector<CGAL::Surface_mesh<K::Point_3>::Vertex_index> vi;
    for (const auto& p : m.vertices) vi.push_back(sm.add_vertex(K::Point_3(p.x(), p.y(), p.z())));
    bool ok = true;
    for (const auto& t : m.triangles)
      if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        ok = ok && sm.add_face(vi[static_cast<std::size_t>(t[0])], vi[static_cast<std::size_t>(t[1])], vi[static_cast<std::size_t>(t[2])]) !=
                       CGAL::Surface_mesh<K::Point_3>::null_face();
    if (ok) {
      std::vector<std::pair<CGAL::Surface_mesh<K::Point_3>::Face_index, CGAL::Surface_mesh<K::Point_3>::Face_index>> pairs;
      CGAL::Polygon_mesh_processing::self_intersections(sm, std::back_inserter(pairs));
      r.self_intersecting_pairs = static_cast<int>(pairs.size());
    }
  }
  return r;
}

}  // namespace rvbench
