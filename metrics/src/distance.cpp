// CGAL AABB trees, grid sampling and bounded-error Hausdorff distance.
#include "metrics/distance.h"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/distance.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>
#include <queue>
#include <thread>
#include <unordered_map>

#include "rvbench/errors.h"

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
      out.add_face(v[static_cast<std::size_t>(t[0])], v[static_cast<std::size_t>(t[1])],
                   v[static_cast<std::size_t>(t[2])]);
  return out;
}

std::vector<K::Point_3> samples_of(const Mesh& m, double spacing) {
  std::vector<K::Point_3> pts;
  PMP::sample_triangle_mesh(m, std::back_inserter(pts),
                            CGAL::parameters::use_grid_sampling(true)
                                .grid_spacing(spacing)
                                .do_sample_vertices(true)
                                .do_sample_edges(true));
  return pts;
}

void check(const TriangleMesh& m, const char* what) {
  if (m.empty())
    throw InvalidInputError(std::string("surface distance: ") + what + " mesh is empty");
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
  const std::size_t k =
      static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(all.size()))) - 1;
  std::nth_element(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(k), all.end());
  r.p95_mm = all[k];
}
}  // namespace

namespace {
// One direction, CGAL's algorithm. Face matching (CGAL's default) looks for
// faces the meshes share, which two reconstructions or a reconstruction and
// a reference never do: it is skipped (the result is the same, within the
// bound).
double cgal_one_sided(const Mesh& from, const Mesh& to, double bound) {
  return PMP::bounded_error_Hausdorff_distance<CGAL::Sequential_tag>(
      from, to, bound, CGAL::parameters::match_faces(false), CGAL::parameters::match_faces(false));
}

using Triangle = K::Triangle_3;
using SoupPrimitive = CGAL::AABB_triangle_primitive<K, std::vector<Triangle>::const_iterator>;
using SoupTree = CGAL::AABB_tree<CGAL::AABB_traits<K, SoupPrimitive>>;

K::Point_3 point_of(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// The one-sided maximum distance from a triangle soup to the triangles of
// `to`, by the branch and bound documented at hausdorff_distance().
class OneSidedMaximum {
 public:
  explicit OneSidedMaximum(const TriangleMesh& to) {
    for (const auto& t : to.triangles) {
      const Triangle tri(point_of(to.vertices[static_cast<std::size_t>(t[0])]),
                         point_of(to.vertices[static_cast<std::size_t>(t[1])]),
                         point_of(to.vertices[static_cast<std::size_t>(t[2])]));
      if (!tri.is_degenerate()) triangles_.push_back(tri);
    }
    if (triangles_.empty())
      throw InvalidInputError("Hausdorff distance: a mesh has only degenerate triangles");
    tree_.rebuild(triangles_.cbegin(), triangles_.cend());
    tree_.accelerate_distance_queries();
  }

  double from(const TriangleMesh& mesh, double bound, long long& evaluated) const {
    // Corner distances, once per vertex.
    std::vector<Eval> at_vertex(mesh.vertices.size());
    std::vector<char> used(mesh.vertices.size(), 0);
    for (const auto& t : mesh.triangles)
      for (int v : t) used[static_cast<std::size_t>(v)] = 1;
    double lower = 0;
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
      if (used[v]) {
        at_vertex[v] = eval(point_of(mesh.vertices[v]));
        lower = std::max(lower, at_vertex[v].d);
        ++evaluated;
      }
    // Neighbouring pieces share edges, and the midpoint of an edge has the
    // same bits from either side: each is evaluated once.
    std::unordered_map<MidpointKey, Eval, MidpointHash> midpoints;
    std::priority_queue<Piece, std::vector<Piece>, ByUpper> open;
    for (const auto& t : mesh.triangles) {
      Piece piece;
      for (int i = 0; i < 3; ++i) {
        piece.p[i] = point_of(mesh.vertices[static_cast<std::size_t>(t[i])]);
        piece.e[i] = at_vertex[static_cast<std::size_t>(t[i])];
      }
      bound_piece(piece, -1);
      if (piece.upper > lower + bound) open.push(piece);
    }
    while (!open.empty() && open.top().upper > lower + bound) {
      const Piece t = open.top();
      open.pop();
      Eval mid[3];
      K::Point_3 m[3];
      for (int i = 0; i < 3; ++i) {
        const int j = (i + 1) % 3;
        m[i] = CGAL::midpoint(t.p[i], t.p[j]);
        const auto [it, added] = midpoints.try_emplace(MidpointKey{m[i].x(), m[i].y(), m[i].z()});
        if (added) {
          it->second = eval(m[i], t.e[i].d <= t.e[j].d ? t.e[i] : t.e[j]);
          lower = std::max(lower, it->second.d);
          ++evaluated;
        }
        mid[i] = it->second;
      }
      // Corners 0, 1, 2; midpoints m0 (edge 01), m1 (12), m2 (20).
      const Piece children[4] = {Piece{{t.p[0], m[0], m[2]}, {t.e[0], mid[0], mid[2]}},
                                 Piece{{m[0], t.p[1], m[1]}, {mid[0], t.e[1], mid[1]}},
                                 Piece{{m[2], m[1], t.p[2]}, {mid[2], mid[1], t.e[2]}},
                                 Piece{{m[0], m[1], m[2]}, {mid[0], mid[1], mid[2]}}};
      for (Piece c : children) {
        bound_piece(c, t.best_face);
        if (c.upper > lower + bound) open.push(c);
      }
    }
    return lower;
  }

 private:
  struct Eval {
    double d = 0;
    int face = -1;
    K::Point_3 closest;
  };
  struct Piece {
    K::Point_3 p[3];
    Eval e[3];
    double upper = 0;
    int best_face = -1;
  };
  using MidpointKey = std::array<double, 3>;
  struct MidpointHash {
    std::size_t operator()(const MidpointKey& k) const {
      std::size_t h = 0;
      for (double c : k) h = h * 1000003u ^ std::hash<double>()(c);
      return h;
    }
  };
  struct ByUpper {
    bool operator()(const Piece& x, const Piece& y) const { return x.upper < y.upper; }
  };

  Eval eval(const K::Point_3& q) const { return to_eval(q, tree_.closest_point_and_primitive(q)); }
  Eval eval(const K::Point_3& q, const Eval& hint) const {
    const auto h = std::make_pair(hint.closest, triangles_.cbegin() + hint.face);
    return to_eval(q, tree_.closest_point_and_primitive(q, h));
  }
  Eval to_eval(const K::Point_3& q, const SoupTree::Point_and_primitive_id& pp) const {
    Eval e;
    e.closest = pp.first;
    e.face = static_cast<int>(pp.second - triangles_.cbegin());
    e.d = std::sqrt(CGAL::squared_distance(q, pp.first));
    return e;
  }

  // U_T over the candidate faces (the corners' nearest and `inherited`),
  // and the 1-Lipschitz bound.
  void bound_piece(Piece& t, int inherited) const {
    const int candidates[4] = {t.e[0].face, t.e[1].face, t.e[2].face, inherited};
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 4; ++k) {
      const int f = candidates[k];
      if (f < 0) continue;
      bool seen = false;
      for (int j = 0; j < k; ++j) seen = seen || candidates[j] == f;
      if (seen) continue;
      double worst = 0;
      for (int i = 0; i < 3 && worst < best; ++i)
        worst = std::max(worst, t.e[i].face == f
                                    ? t.e[i].d
                                    : std::sqrt(CGAL::squared_distance(
                                          t.p[i], triangles_[static_cast<std::size_t>(f)])));
      if (worst < best) {
        best = worst;
        t.best_face = f;
      }
    }
    double corner = 0, edge = 0;
    for (int i = 0; i < 3; ++i) {
      corner = std::max(corner, t.e[i].d);
      edge = std::max(edge, CGAL::squared_distance(t.p[i], t.p[(i + 1) % 3]));
    }
    t.upper = std::min(best, corner + std::sqrt(edge));
  }

  std::vector<Triangle> triangles_;
  SoupTree tree_;
};

// Runs a_to_b() and b_to_a() on two threads or one after the other.
template <class AToB, class BToA>
void both_directions(AToB a_to_b, BToA b_to_a, bool concurrent) {
  if (!concurrent) {
    a_to_b();
    b_to_a();
    return;
  }
  std::exception_ptr failure;
  std::thread other([&] {
    try {
      b_to_a();
    } catch (...) {
      failure = std::current_exception();
    }
  });
  try {
    a_to_b();
  } catch (...) {
    other.join();
    throw;
  }
  other.join();
  if (failure) std::rethrow_exception(failure);
}

HausdorffDistance hausdorff_of(const TriangleMesh& a, const TriangleMesh& b, double bound,
                               bool concurrent, HausdorffAlgorithm algorithm) {
  HausdorffDistance h;
  h.bound_mm = bound;
  if (algorithm == HausdorffAlgorithm::Cgal) {
    const Mesh ma = to_cgal(a), mb = to_cgal(b);
    both_directions([&] { h.a_to_b_mm = cgal_one_sided(ma, mb, bound); },
                    [&] { h.b_to_a_mm = cgal_one_sided(mb, ma, bound); }, concurrent);
  } else {
    long long na = 0, nb = 0;
    both_directions([&] { h.a_to_b_mm = OneSidedMaximum(b).from(a, bound, na); },
                    [&] { h.b_to_a_mm = OneSidedMaximum(a).from(b, bound, nb); }, concurrent);
    h.evaluated_points = na + nb;
  }
  h.hausdorff_mm = std::max(h.a_to_b_mm, h.b_to_a_mm);
  return h;
}
}  // namespace

HausdorffDistance hausdorff_distance(const TriangleMesh& a, const TriangleMesh& b, double bound_mm,
                                     bool concurrent, HausdorffAlgorithm algorithm) {
  check(a, "the first");
  check(b, "the second");
  if (!(bound_mm > 0)) throw InvalidInputError("Hausdorff distance: the error bound must be > 0");
  return hausdorff_of(a, b, bound_mm, concurrent, algorithm);
}

SurfaceDistance surface_distance(const TriangleMesh& a, const TriangleMesh& b,
                                 const SurfaceDistanceParams& p) {
  check(a, "the first");
  check(b, "the second");
  if (!(p.sample_spacing_mm > 0) || !(p.hausdorff_bound_mm > 0))
    throw InvalidInputError("surface distance: spacing and bound must be > 0");
  const Mesh ma = to_cgal(a), mb = to_cgal(b);
  Tree ta(faces(ma).first, faces(ma).second, ma), tb(faces(mb).first, faces(mb).second, mb);
  ta.accelerate_distance_queries();
  tb.accelerate_distance_queries();
  SurfaceDistance r;
  const HausdorffDistance h = hausdorff_of(a, b, p.hausdorff_bound_mm, true, p.hausdorff_algorithm);
  r.a_to_b_max_mm = h.a_to_b_mm;
  r.b_to_a_max_mm = h.b_to_a_mm;
  r.hausdorff_mm = h.hausdorff_mm;
  r.bound_mm = p.hausdorff_bound_mm;
  std::vector<double> all;
  for (const auto& q : samples_of(ma, p.sample_spacing_mm))
    all.push_back(std::sqrt(tb.squared_distance(q)));
  for (const auto& q : samples_of(mb, p.sample_spacing_mm))
    all.push_back(std::sqrt(ta.squared_distance(q)));
  finish(r, all);
  for (const auto& v : a.vertices)
    r.vertex_distance_mm.push_back(std::sqrt(tb.squared_distance(K::Point_3(v.x(), v.y(), v.z()))));
  return r;
}

SurfaceDistance surface_distance_to_truth(
    const TriangleMesh& a, const std::function<double(const Eigen::Vector3d&)>& signed_distance,
    double truth_bound_mm, const std::vector<Eigen::Vector3d>& truth_points,
    double truth_spacing_mm, const SurfaceDistanceParams& p) {
  check(a, "the measured");
  if (truth_points.empty()) throw InvalidInputError("surface distance: no truth points");
  if (!(p.sample_spacing_mm > 0)) throw InvalidInputError("surface distance: spacing must be > 0");
  const Mesh ma = to_cgal(a);
  Tree ta(faces(ma).first, faces(ma).second, ma);
  ta.accelerate_distance_queries();
  if (p.region_count < 0 || (p.region_count > 0 && !p.region_of))
    throw InvalidInputError("surface distance: regions need a count >= 0 and a region function");
  SurfaceDistance r;
  std::vector<double> all;
  std::vector<std::vector<double>> by_region(static_cast<std::size_t>(p.region_count));
  auto add_to_region = [&](const Eigen::Vector3d& x, double d) {
    if (p.region_count == 0) return;
    const int k = p.region_of(x);
    if (k >= 0 && k < p.region_count) by_region[static_cast<std::size_t>(k)].push_back(d);
  };
  for (const auto& q : samples_of(ma, p.sample_spacing_mm)) {
    const Eigen::Vector3d x(q.x(), q.y(), q.z());
    const double d = std::abs(signed_distance(x));
    all.push_back(d);
    add_to_region(x, d);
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
    add_to_region(t, d);
    r.b_to_a_max_mm = std::max(r.b_to_a_max_mm, d);
  }
  r.hausdorff_mm = std::max(r.a_to_b_max_mm, r.b_to_a_max_mm);
  r.bound_mm = truth_bound_mm + std::max(p.sample_spacing_mm, truth_spacing_mm);
  finish(r, all);
  for (auto& v : by_region) {
    RegionDistance rd;
    if (!v.empty()) {
      SurfaceDistance part;
      for (double d : v) rd.max_mm = std::max(rd.max_mm, d);
      finish(part, v);
      rd.mean_mm = part.mean_mm;
      rd.p95_mm = part.p95_mm;
      rd.samples = part.samples;
    }
    r.regions.push_back(rd);
  }
  return r;
}

}  // namespace rvbench
