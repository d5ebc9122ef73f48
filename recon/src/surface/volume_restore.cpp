#include "surface/volume_restore.h"

#include <cmath>

#include "metrics/volume.h"

namespace rvbench::recon {
using Eigen::Vector3d;

namespace {

Vector3d corner(const TriangleMesh& m, const std::array<int, 3>& t, int k) {
  return m.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
}

// Area-weighted vertex normals (unit; zero for an isolated vertex).
std::vector<Vector3d> vertex_normals(const TriangleMesh& m) {
  std::vector<Vector3d> n(m.vertices.size(), Vector3d::Zero());
  for (const auto& t : m.triangles) {
    const Vector3d a = corner(m, t, 0), b = corner(m, t, 1), c = corner(m, t, 2);
    const Vector3d w = (b - a).cross(c - a);  // twice the area, along the face normal
    for (int v : t) n[static_cast<std::size_t>(v)] += w;
  }
  for (auto& x : n)
    if (x.norm() > 0) x.normalize();
  return n;
}

// The PN patch's edge control point near p, toward q: (2p + q - ((q - p).n) n) / 3.
Vector3d edge_point(const Vector3d& p, const Vector3d& q, const Vector3d& n) {
  return (2 * p + q - (q - p).dot(n) * n) / 3;
}

// A face's area and the mean height of its PN patch over it, along the
// face normal (area 0 for a degenerate face): the six edge control points
// against the flat triangle's (the edge's thirds) and the centre one
// against the centroid, each weighted 1/10.
std::pair<double, double> face_patch(const TriangleMesh& m, const std::vector<Vector3d>& normals,
                                     const std::array<int, 3>& t) {
  const Vector3d p[3] = {corner(m, t, 0), corner(m, t, 1), corner(m, t, 2)};
  const Vector3d w = (p[1] - p[0]).cross(p[2] - p[0]);
  const double area = 0.5 * w.norm();
  if (area <= 0) return {0.0, 0.0};
  const Vector3d nf = w.normalized();
  double sum = 0;
  Vector3d e = Vector3d::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j : {(i + 1) % 3, (i + 2) % 3}) {
      const Vector3d b =
          edge_point(p[i], p[j], normals[static_cast<std::size_t>(t[static_cast<std::size_t>(i)])]);
      sum += (b - (2 * p[i] + p[j]) / 3).dot(nf);
      e += b;
    }
  e /= 6;
  const Vector3d v = (p[0] + p[1] + p[2]) / 3;
  sum += (e + (e - v) / 2 - v).dot(nf);
  return {area, sum / 10};
}

}  // namespace

double facet_deficit_mm3(const TriangleMesh& mesh) {
  const auto normals = vertex_normals(mesh);
  double deficit = 0;
  for (const auto& t : mesh.triangles) {
    const auto [area, height] = face_patch(mesh, normals, t);
    deficit += area * height;
  }
  return deficit;
}

std::vector<double> local_restore_offsets(const TriangleMesh& cut, const TriangleMesh& smoothed,
                                          int passes) {
  const auto normals = vertex_normals(smoothed);
  const std::size_t nv = smoothed.vertices.size();
  std::vector<double> offset(nv, 0.0), area(nv, 0.0);
  // Each face's facet deficit as a mean height over the face, to its corners.
  for (const auto& t : smoothed.triangles) {
    const auto [af, height] = face_patch(smoothed, normals, t);
    for (int k : t) {
      offset[static_cast<std::size_t>(k)] += af * height;
      area[static_cast<std::size_t>(k)] += af;
    }
  }
  for (std::size_t v = 0; v < nv; ++v) {
    if (area[v] > 0) offset[v] /= area[v];
    offset[v] += (cut.vertices[v] - smoothed.vertices[v]).dot(normals[v]);
  }
  // Neighbour averages.
  std::vector<std::vector<int>> ring(nv);
  for (const auto& t : smoothed.triangles)
    for (int k = 0; k < 3; ++k) ring[static_cast<std::size_t>(t[k])].push_back(t[(k + 1) % 3]);
  for (int pass = 0; pass < passes; ++pass) {
    std::vector<double> next(nv);
    for (std::size_t v = 0; v < nv; ++v) {
      double s = offset[v];
      for (int w : ring[v]) s += offset[static_cast<std::size_t>(w)];
      next[v] = s / static_cast<double>(ring[v].size() + 1);
    }
    offset.swap(next);
  }
  return offset;
}

void offset_vertices(TriangleMesh& mesh, const std::vector<double>& offsets) {
  const auto normals = vertex_normals(mesh);
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    mesh.vertices[v] += offsets[v] * normals[v];
}

std::pair<double, int> offset_to_volume(TriangleMesh& mesh, double target_mm3, int max_iterations) {
  double offset = 0;
  int it = 0;
  for (; it < max_iterations; ++it) {
    const double volume = 1000 * mesh_volume_ml(mesh, /*allow_open=*/true);
    if (std::abs(volume - target_mm3) <= 1e-9 * std::abs(target_mm3)) break;
    const double area = mesh_area_mm2(mesh);
    if (!(area > 0)) break;
    const double step = (target_mm3 - volume) / area;
    const auto normals = vertex_normals(mesh);
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v) mesh.vertices[v] += step * normals[v];
    offset += step;
  }
  return {offset, it};
}

}  // namespace rvbench::recon
