// CGAL AABB trees, grid sampling and bounded-error Hausdorff distance.
#include "metrics/distance.h"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/distance.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <thread>

#include "metrics/errors.h"

namespace rvbench {
namespace PMP = CGAL::Polygon_mesh_processing;

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

// Builds a face-graph mesh from a soup; faces that cannot be added (a
// non-manifold configuration) are skipped: distances only need triangles.
Mesh to_cgal(const TriangleMesh& m) {
  Mesh out;
  std::vector<Mesh::Vertex_index> v;
  for (const auto& p : m.vertices) v.push_back(out.add_vertex(K::Point_3(p.x(), p.y(), p.z())));
  for (const auto& t : m.triangles)
    if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
      out.add_face(v[static_cast<std::size_t>(t[0])], v[static_cast<std::size_t>(t[1])], v[static_cast<std::size_t>(t[2])]);
  return out;
}

std::vector<K::Point_3> samples_of(const Mesh& m, double spacing) {
  std::vector<K::Point_3> pts;
  PMP::sample_triangle_mesh(m, std::back_inserter(pts),
                            CGAL::parameters::use_grid_sampling(true).grid_spacing(spacing).do_sample_vertices(true).do_sample_edges(true));
  return pts;
}

void check(const TriangleMesh& m, const char* what) {
  if (m.empty()) throw InvalidInputError(std::string("surface distance: ") + what + " mesh is empty");
}

void finish(SurfaceDistance& r, std::vector<double>& all) {
  r.samples = static_cast<int>(all.size());
  double sum = 0, sum2 = 0;
  for (double d : all) {
    sum += d;
    sum2 += d * d;
  }
  r.mean_mm = sum / static_cast<double>(all.size());
  r.rms_mm = std::sqrt(sum2 / static_cast<double>(all.size()));
  const std::size_t k = static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(all.size()))) - 1;
  std::nth_element(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(k), all.end());
  r.p95_mm = all[k];
}
}  // namespace

namespace {
// One direction. Face matching (CGAL's default) looks for faces the meshes
// share, which two reconstructions or a reconstruction and a reference never
// do: it is skipped (the result is the same, within the bound).
double one_sided(const Mesh& from, const Mesh& to, double bound) {
  return PMP::bounded_error_Hausdorff_distance<CGAL::Sequential_tag>(from, to, bound,
                                                                     CGAL::parameters::match_faces(false),
                                                                     CGAL::parameters::match_faces(false));
}

HausdorffDistance hausdorff_of(const Mesh& ma, const Mesh& mb, double bound, bool concurrent) {
  HausdorffDistance h;
  h.bound_mm = bound;
  auto b_to_a = [&] { h.b_to_a_mm = one_sided(mb, ma, bound); };
  if (concurrent) {
    std::exception_ptr failure;
    std::thread other([&] {
      try {
        b_to_a();
      } catch (...) {
        failure = std::current_exception();
      }
    });
    try {
      h.a_to_b_mm = one_sided(ma, mb, bound);
    } catch (...) {
      other.join();
      throw;
    }
    other.join();
    if (failure) std::rethrow_exception(failure);
  } else {
    h.a_to_b_mm = one_sided(ma, mb, bound);
    b_to_a();
  }
  h.hausdorff_mm = std::max(h.a_to_b_mm, h.b_to_a_mm);
  return h;
}
}  // namespace

HausdorffDistance hausdorff_distance(const TriangleMesh& a, const TriangleMesh& b, double bound_mm, bool concurrent) {
  check(a, "the first");
  check(b, "the second");
  if (!(bound_mm > 0)) throw InvalidInputError("Hausdorff distance: the error bound must be > 0");
  const Mesh ma = to_cgal(a), mb = to_cgal(b);
  return hausdorff_of(ma, mb, bound_mm, concurrent);
}

SurfaceDistance surface_distance(const TriangleMesh& a, const TriangleMesh& b, const SurfaceDistanceParams& p) {
  check(a, "the first");
  check(b, "the second");
  if (!(p.sample_spacing_mm > 0) || !(p.hausdorff_bound_mm > 0))
    throw InvalidInputError("surface distance: spacing and bound must be > 0");
  const Mesh ma = to_cgal(a), mb = to_cgal(b);
  Tree ta(faces(ma).first, faces(ma).second, ma), tb(faces(mb).first, faces(mb).second, mb);
  ta.accelerate_distance_queries();
  tb.accelerate_distance_queries();
  SurfaceDistance r;
  const HausdorffDistance h = hausdorff_of(ma, mb, p.hausdorff_bound_mm, true);
  r.a_to_b_max_mm = h.a_to_b_mm;
  r.b_to_a_max_mm = h.b_to_a_mm;
  r.hausdorff_mm = h.hausdorff_mm;
  r.bound_mm = p.hausdorff_bound_mm;
  std::vector<double> all;
  for (const auto& q : samples_of(ma, p.sample_spacing_mm)) all.push_back(std::sqrt(tb.squared_distance(q)));
  for (const auto& q : samples_of(mb, p.sample_spacing_mm)) all.push_back(std::sqrt(ta.squared_distance(q)));
  finish(r, all);
  for (const auto& v : a.vertices) r.vertex_distance_mm.push_back(std::sqrt(tb.squared_distance(K::Point_3(v.x(), v.y(), v.z()))));
  return r;
}

SurfaceDistance surface_distance_to_truth(const TriangleMesh& a,
                                          const std::function<double(const Eigen::Vector3d&)>& signed_distance,
                                          double truth_bound_mm, const std::vector<Eigen::Vector3d>& truth_points,
                                          double truth_spacing_mm, const SurfaceDistanceParams& p) {
  check(a, "the measured");
  if (truth_points.empty()) throw InvalidInputError("surface distance: no truth points");
  if (!(p.sample_spacing_mm > 0)) throw InvalidInputError("surface distance: spacing must be > 0");
  const Mesh ma = to_cgal(a);
  Tree ta(faces(ma).first, faces(ma).second, ma);
  ta.accelerate_distance_queries();
  SurfaceDistance r;
  std::vector<double> all;
  for (const auto& q : samples_of(ma, p.sample_spacing_mm)) {
    const double d = std::abs(signed_distance(Eigen::Vector3d(q.x(), q.y(), q.z())));
    all.push_back(d);
    r.a_to_b_max_mm = std::max(r.a_to_b_max_mm, d);
  }
  for (const auto& v : a.vertices) {
    const double d = signed_distance(v);
    r.vertex_distance_mm.push_back(d);
    r.a_to_b_max_mm = std::max(r.a_to_b_max_mm, std::abs(d));
  }
  for (const auto& t : truth_points) {
    const double d = std::sqrt(ta.squared_distance(K::Point_3(t.x(), t.y(), t.z())));
    all.push_back(d);
    r.b_to_a_max_mm = std::max(r.b_to_a_max_mm, d);
  }
  r.hausdorff_mm = std::max(r.a_to_b_max_mm, r.b_to_a_max_mm);
  r.bound_mm = truth_bound_mm + std::max(p.sample_spacing_mm, truth_spacing_mm);
  finish(r, all);
  return r;
}

}  // namespace rvbench
