#include "metrics/validity.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <boost/sort/spreadsort/integer_sort.hpp>
#include <cstdint>
#include <iterator>
#include <numeric>
#include <sstream>
#include <unordered_map>

#include "rvbench/errors.h"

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
  add(inconsistent_edges > 0,
      std::to_string(inconsistent_edges) + " inconsistently oriented edges");
  add(!outward, "not outward oriented");
  add(degenerate_faces > 0, std::to_string(degenerate_faces) + " degenerate faces");
  add(self_intersecting_pairs > 0,
      std::to_string(self_intersecting_pairs) + " self-intersecting face pairs");
  add(self_intersecting_pairs < 0, "self-intersections not checked");
  return os.str();
}

std::vector<int> non_manifold_fan_vertices(const std::vector<std::array<int, 3>>& triangles) {
  // (vertex, face) as vertex << 32 | face, radix sorted: this runs after
  // every repair step of the graph cut and in every validity check.
  std::vector<std::uint64_t> keys;
  keys.reserve(3 * triangles.size());
  for (std::size_t f = 0; f < triangles.size(); ++f)
    for (int v : triangles[f])
      keys.push_back(static_cast<std::uint64_t>(static_cast<std::uint32_t>(v)) << 32 | f);
  boost::sort::spreadsort::integer_sort(keys.begin(), keys.end());
  auto vertex_of = [&](std::size_t i) { return static_cast<int>(keys[i] >> 32); };
  auto face_of = [&](std::size_t i) { return static_cast<int>(keys[i] & 0xffffffffu); };
  std::vector<int> bad, lp;
  std::vector<std::pair<int, int>> other;  // (other vertex, local face index)
  auto lf = [&](int x) {
    while (lp[static_cast<std::size_t>(x)] != x)
      x = lp[static_cast<std::size_t>(x)] =
          lp[static_cast<std::size_t>(lp[static_cast<std::size_t>(x)])];
    return x;
  };
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i;
    while (j < keys.size() && vertex_of(j) == vertex_of(i)) ++j;
    const int v = vertex_of(i);
    const int n = static_cast<int>(j - i);
    if (n >= 2) {
      lp.resize(static_cast<std::size_t>(n));
      std::iota(lp.begin(), lp.end(), 0);
      other.clear();
      for (int l = 0; l < n; ++l)
        for (int w : triangles[static_cast<std::size_t>(face_of(i + static_cast<std::size_t>(l)))])
          if (w != v) other.emplace_back(w, l);
      std::sort(other.begin(), other.end());
      for (std::size_t k = 1; k < other.size(); ++k)
        if (other[k].first == other[k - 1].first)
          lp[static_cast<std::size_t>(lf(other[k].second))] = lf(other[k - 1].second);
      int roots = 0;
      for (int l = 0; l < n; ++l) roots += lf(l) == l;
      if (roots > 1) bad.push_back(v);
    }
    i = j;
  }
  return bad;
}

namespace {
// The faces whose bounding boxes overlap that of a face in `changed`
// (including those), in increasing order. A uniform grid of the changed
// boxes, cell = their largest extent, answers each face's box.
std::vector<int> faces_near(const TriangleMesh& m, const std::vector<int>& changed) {
  using Box = std::pair<Eigen::Vector3d, Eigen::Vector3d>;
  auto box_of = [&](int f) {
    const auto& t = m.triangles[static_cast<std::size_t>(f)];
    Eigen::Vector3d lo = m.vertices[static_cast<std::size_t>(t[0])], hi = lo;
    for (int k = 1; k < 3; ++k) {
      lo = lo.cwiseMin(m.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])]);
      hi = hi.cwiseMax(m.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])]);
    }
    return Box{lo, hi};
  };
  std::vector<Box> boxes;
  double cell = 0;
  for (int f : changed) {
    if (f < 0 || f >= static_cast<int>(m.triangles.size()))
      throw InvalidInputError("validity: a changed face index is out of range");
    boxes.push_back(box_of(f));
    cell = std::max(cell, (boxes.back().second - boxes.back().first).maxCoeff());
  }
  std::vector<int> out;
  if (boxes.empty()) return out;
  cell = std::max(cell, 1e-9);
  auto key = [](long long i, long long j, long long k) {
    return (i * 73856093LL) ^ (j * 19349663LL) ^ (k * 83492791LL);
  };
  auto index = [cell](double x) { return static_cast<long long>(std::floor(x / cell)); };
  std::unordered_map<long long, std::vector<int>> grid;
  for (std::size_t b = 0; b < boxes.size(); ++b)
    for (long long i = index(boxes[b].first.x()); i <= index(boxes[b].second.x()); ++i)
      for (long long j = index(boxes[b].first.y()); j <= index(boxes[b].second.y()); ++j)
        for (long long k = index(boxes[b].first.z()); k <= index(boxes[b].second.z()); ++k)
          grid[key(i, j, k)].push_back(static_cast<int>(b));
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    const Box fb = box_of(static_cast<int>(f));
    bool hit = false;
    for (long long i = index(fb.first.x()); i <= index(fb.second.x()) && !hit; ++i)
      for (long long j = index(fb.first.y()); j <= index(fb.second.y()) && !hit; ++j)
        for (long long k = index(fb.first.z()); k <= index(fb.second.z()) && !hit; ++k) {
          auto it = grid.find(key(i, j, k));
          if (it == grid.end()) continue;
          for (int b : it->second) {
            const Box& cb = boxes[static_cast<std::size_t>(b)];
            if ((fb.first.array() <= cb.second.array()).all() &&
                (cb.first.array() <= fb.second.array()).all()) {
              hit = true;
              break;
            }
          }
        }
    if (hit) out.push_back(static_cast<int>(f));
  }
  return out;
}

// Whether faces f and g (three distinct corners each) intersect other than
// in what they share, with CGAL's exact predicates and the rule of CGAL's
// PMP::self_intersections (5.5, internal::do_faces_intersect): sharing two
// corners (the edge between them), only when the four points are coplanar
// and the two far corners lie on the same side of the edge (a fold); sharing
// one corner, when either face's opposite edge meets the other face;
// otherwise when the triangles meet.
template <class K>
bool faces_intersect(const std::vector<typename K::Point_3>& pt, const std::array<int, 3>& a,
                     const std::array<int, 3>& b, const K& kernel) {
  auto P = [&pt](int v) -> const typename K::Point_3& { return pt[static_cast<std::size_t>(v)]; };
  auto in_b = [&b](int v) { return v == b[0] || v == b[1] || v == b[2]; };
  const auto do_intersect = kernel.do_intersect_3_object();
  for (std::size_t k = 0; k < 3; ++k) {
    const int p = a[k], q = a[(k + 1) % 3], r = a[(k + 2) % 3];
    if (!(in_b(p) && in_b(q))) continue;
    int s = b[0];
    for (int v : b)
      if (v != p && v != q) s = v;
    return CGAL::coplanar(P(p), P(q), P(r), P(s)) &&
           CGAL::coplanar_orientation(P(p), P(q), P(r), P(s)) == CGAL::POSITIVE;
  }
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j)
      if (a[i] == b[j]) {
        const typename K::Triangle_3 ta(P(a[0]), P(a[1]), P(a[2])), tb(P(b[0]), P(b[1]), P(b[2]));
        return do_intersect(ta, typename K::Segment_3(P(b[(j + 1) % 3]), P(b[(j + 2) % 3]))) ||
               do_intersect(tb, typename K::Segment_3(P(a[(i + 1) % 3]), P(a[(i + 2) % 3])));
      }
  return do_intersect(typename K::Triangle_3(P(a[0]), P(a[1]), P(a[2])),
                      typename K::Triangle_3(P(b[0]), P(b[1]), P(b[2])));
}

// Which vertices have a "flat star": their faces form one consistently
// oriented fan (the link a single cycle of distinct vertices) whose
// projection along a coordinate axis is a fan of strictly positively
// oriented triangles winding once around the vertex. Dropping a coordinate
// is exact, so CGAL's exact orientation_2 decides this exactly. In a flat
// star the projected triangles fill disjoint angular sectors around the
// vertex, so two of its faces that share only the vertex meet only there,
// and two that share an edge lie on opposite sides of it (no coplanar
// fold): neither is a self-intersection under PMP's rule, whatever the
// exact tests would compute, and those tests (most candidate pairs of a
// smooth mesh are neighbours around a vertex) are skipped.
class FlatStars {
 public:
  FlatStars(const TriangleMesh& m)
      : m_(m), first_(m.vertices.size() + 1, 0), state_(m.vertices.size(), -1) {
    for (const auto& t : m.triangles)
      for (int v : t) ++first_[static_cast<std::size_t>(v) + 1];
    for (std::size_t v = 0; v < m.vertices.size(); ++v) first_[v + 1] += first_[v];
    faces_.resize(3 * m.triangles.size());
    std::vector<int> fill(first_.begin(), first_.end() - 1);
    for (std::size_t f = 0; f < m.triangles.size(); ++f)
      for (int v : m.triangles[f])
        faces_[static_cast<std::size_t>(fill[static_cast<std::size_t>(v)]++)] = static_cast<int>(f);
  }

  // Whether faces a and b (distinct, three distinct corners each) share a
  // vertex with a flat star.
  bool share_flat_star(const std::array<int, 3>& a, const std::array<int, 3>& b) {
    for (int v : a)
      if ((v == b[0] || v == b[1] || v == b[2]) && flat(v)) return true;
    return false;
  }

 private:
  bool flat(int v) {
    auto& s = state_[static_cast<std::size_t>(v)];
    if (s < 0) s = compute(v) ? 1 : 0;
    return s == 1;
  }

  bool compute(int v) const {
    const int begin = first_[static_cast<std::size_t>(v)],
              k = first_[static_cast<std::size_t>(v) + 1] - begin;
    constexpr int kMax = 32;
    if (k < 3 || k > kMax) return false;
    // Link edges a -> b of the faces (v, a, b) in their own orientation.
    std::array<int, kMax> src{}, dst{};
    for (int i = 0; i < k; ++i) {
      const auto& t =
          m_.triangles[static_cast<std::size_t>(faces_[static_cast<std::size_t>(begin + i)])];
      const int c = t[0] == v ? 0 : t[1] == v ? 1 : 2;
      src[static_cast<std::size_t>(i)] = t[static_cast<std::size_t>((c + 1) % 3)];
      dst[static_cast<std::size_t>(i)] = t[static_cast<std::size_t>((c + 2) % 3)];
    }
    // The link in cyclic order; a single cycle through k distinct vertices.
    std::array<int, kMax> ring{};
    std::array<bool, kMax> used{};
    ring[0] = src[0];
    used[0] = true;
    int cur = dst[0];
    for (int n = 1; n < k; ++n) {
      int next = -1;
      for (int i = 0; i < k; ++i)
        if (src[static_cast<std::size_t>(i)] == cur) {
          if (next >= 0 || used[static_cast<std::size_t>(i)]) return false;
          next = i;
        }
      if (next < 0) return false;
      used[static_cast<std::size_t>(next)] = true;
      ring[static_cast<std::size_t>(n)] = cur;
      cur = dst[static_cast<std::size_t>(next)];
    }
    if (cur != ring[0]) return false;
    for (int i = 1; i < k; ++i)
      if (src[static_cast<std::size_t>(i)] == src[0]) return false;
    // The axis: the largest component of the summed face normals (any axis
    // is correct; this one makes the test pass where it can).
    const Eigen::Vector3d& pv = m_.vertices[static_cast<std::size_t>(v)];
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    for (int i = 0; i < k; ++i)
      n += (m_.vertices[static_cast<std::size_t>(ring[static_cast<std::size_t>(i)])] - pv)
               .cross(m_.vertices[static_cast<std::size_t>(
                          ring[static_cast<std::size_t>((i + 1) % k)])] -
                      pv);
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    // (u, w) with e_u x e_w = +e_axis, swapped when the normal points down,
    // so that the fan must turn counter-clockwise in the (u, w) plane.
    int u = (axis + 1) % 3, w = (axis + 2) % 3;
    if (n[axis] < 0) std::swap(u, w);
    using P2 = CGAL::Exact_predicates_inexact_constructions_kernel::Point_2;
    auto proj = [&](int x) {
      const Eigen::Vector3d& p = m_.vertices[static_cast<std::size_t>(x)];
      return P2(p[u], p[w]);
    };
    const P2 o = proj(v), r0 = proj(ring[0]);
    int windings = 0;
    CGAL::Orientation side_prev = CGAL::COLLINEAR;  // ring[0] lies on its own ray
    for (int i = 0; i < k; ++i) {
      const int j = (i + 1) % k;
      const P2 pi = proj(ring[static_cast<std::size_t>(i)]),
               pj = proj(ring[static_cast<std::size_t>(j)]);
      if (CGAL::orientation(o, pi, pj) != CGAL::LEFT_TURN) return false;
      // Each step turns by less than pi counter-clockwise, so it passes the
      // ray from o through ring[0] exactly when it goes from the ray's right
      // to its left or onto it: those passages count the windings.
      const CGAL::Orientation side = j == 0 ? CGAL::COLLINEAR : CGAL::orientation(o, r0, pj);
      if (side_prev == CGAL::RIGHT_TURN && side != CGAL::RIGHT_TURN) ++windings;
      side_prev = side;
    }
    return windings == 1;
  }

  const TriangleMesh& m_;
  std::vector<int> first_, faces_;
  std::vector<std::int8_t> state_;
};

// The self-intersecting face pairs, among the faces near `changed` when it is
// given (see faces_near), else among all. Candidate pairs are the faces whose
// closed bounding boxes overlap, from CGAL's box_self_intersection_d, as in
// PMP::self_intersections; the faces are tested on the triangle list itself:
// building the Surface_mesh that PMP::self_intersections needs was a third
// of this function's time, and it runs several times per reconstruction.
std::vector<std::pair<int, int>> self_intersecting_pairs_impl(const TriangleMesh& m,
                                                              const std::vector<int>* changed) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  const int nv = static_cast<int>(m.vertices.size());
  for (const auto& t : m.triangles) {
    for (int v : t)
      if (v < 0 || v >= nv)
        throw InvalidInputError("self-intersections: a triangle index is out of range");
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      throw InvalidInputError("self-intersections: a triangle has a repeated corner");
  }
  std::vector<K::Point_3> pt;
  pt.reserve(m.vertices.size());
  for (const auto& p : m.vertices) {
    if (!p.allFinite())
      throw InvalidInputError("self-intersections: a vertex coordinate is not finite");
    pt.emplace_back(p.x(), p.y(), p.z());
  }
  using Box =
      CGAL::Box_intersection_d::Box_with_info_d<double, 3, int,
                                                CGAL::Box_intersection_d::ID_FROM_BOX_ADDRESS>;
  std::vector<Box> boxes;
  std::vector<std::pair<int, int>> out;
  // As PMP::self_intersections: a face with collinear corners is reported
  // as the pair (f, f) and takes no part in the pair tests.
  auto add_box = [&](int f) {
    const auto& t = m.triangles[static_cast<std::size_t>(f)];
    const K::Point_3 &p = pt[static_cast<std::size_t>(t[0])],
                     &q = pt[static_cast<std::size_t>(t[1])],
                     &r = pt[static_cast<std::size_t>(t[2])];
    if (CGAL::collinear(p, q, r))
      out.emplace_back(f, f);
    else
      boxes.emplace_back(p.bbox() + q.bbox() + r.bbox(), f);
  };
  if (changed) {
    const auto near = faces_near(m, *changed);
    boxes.reserve(near.size());
    for (int f : near) add_box(f);
  } else {
    boxes.reserve(m.triangles.size());
    for (int f = 0; f < static_cast<int>(m.triangles.size()); ++f) add_box(f);
  }
  std::vector<const Box*> ptr;
  ptr.reserve(boxes.size());
  for (const auto& b : boxes) ptr.push_back(&b);
  const K kernel;
  FlatStars stars(m);
  auto test = [&](const Box* x, const Box* y) {
    const int f = x->info(), g = y->info();
    const auto &a = m.triangles[static_cast<std::size_t>(f)],
               &b = m.triangles[static_cast<std::size_t>(g)];
    if (stars.share_flat_star(a, b)) return;
    if (faces_intersect(pt, a, b, kernel)) out.emplace_back(std::min(f, g), std::max(f, g));
  };
  // Leaves of at most 1000 boxes are scanned directly: measured on 10k and
  // 22k-face reconstructions, 1000 was 5-10 % faster than PMP's 2000.
  CGAL::box_self_intersection_d<CGAL::Sequential_tag>(ptr.begin(), ptr.end(), test,
                                                      std::ptrdiff_t(1000));
  std::sort(out.begin(), out.end());
  return out;
}
}  // namespace

std::vector<std::pair<int, int>> self_intersecting_face_pairs(const TriangleMesh& m) {
  return self_intersecting_pairs_impl(m, nullptr);
}

std::vector<std::pair<int, int>> self_intersecting_face_pairs_near(
    const TriangleMesh& m, const std::vector<int>& changed) {
  return self_intersecting_pairs_impl(m, &changed);
}

std::vector<int> degenerate_face_indices(const TriangleMesh& m) {
  std::vector<int> out;
  if (m.vertices.empty()) return out;
  auto [lo, hi] = bounding_box(m.vertices);
  const double diag2 = (hi - lo).squaredNorm();
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    const auto& t = m.triangles[f];
    const auto& A = m.vertices[static_cast<std::size_t>(t[0])];
    const double area2 = (m.vertices[static_cast<std::size_t>(t[1])] - A)
                             .cross(m.vertices[static_cast<std::size_t>(t[2])] - A)
                             .squaredNorm();
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || area2 <= 1e-24 * diag2 * diag2)
      out.push_back(static_cast<int>(f));
  }
  return out;
}

namespace {
void check_indices(const TriangleMesh& m, const std::vector<int>* changed) {
  if (m.empty()) throw InvalidInputError("validity: the mesh has no triangles");
  if (changed)
    for (int f : *changed)
      if (f < 0 || f >= static_cast<int>(m.triangles.size()))
        throw InvalidInputError("validity: a changed face index is out of range");
  const int nv = static_cast<int>(m.vertices.size());
  for (const auto& t : m.triangles)
    for (int v : t)
      if (v < 0 || v >= nv) throw InvalidInputError("validity: a triangle index is out of range");
}

MeshValidity check_validity_impl(const TriangleMesh& m,
                                 std::vector<std::pair<int, int>>* intersecting_pairs,
                                 const std::vector<int>* changed) {
  if (intersecting_pairs) intersecting_pairs->clear();
  check_indices(m, changed);
  MeshValidity r;
  r.faces = static_cast<int>(m.triangles.size());
  // Edge records sorted by undirected edge: one run per edge. Sorting flat
  // keys instead of ordered maps: this runs several times per reconstruction.
  struct EdgeUse {
    std::uint64_t key;  // min << 32 | max
    int face;
    bool forward;  // a < b in the face's orientation
  };
  std::vector<EdgeUse> uses;
  uses.reserve(3 * m.triangles.size());
  std::vector<char> used(m.vertices.size(), 0);
  auto [lo, hi] = bounding_box(m.vertices);
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    const auto& t = m.triangles[f];
    for (int k = 0; k < 3; ++k) {
      const int a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
      used[static_cast<std::size_t>(a)] = 1;
      const auto lo_v = static_cast<std::uint64_t>(std::min(a, b)),
                 hi_v = static_cast<std::uint64_t>(std::max(a, b));
      uses.push_back({(lo_v << 32) | hi_v, static_cast<int>(f), a < b});
    }
  }
  r.degenerate_faces = static_cast<int>(degenerate_face_indices(m).size());
  // Radix sort by edge key. The order of the uses of one edge is left
  // open: nothing below depends on it (counts, and unions whose roots only
  // name components).
  boost::sort::spreadsort::integer_sort(
      uses.begin(), uses.end(), [](const EdgeUse& x, unsigned shift) { return x.key >> shift; },
      [](const EdgeUse& x, const EdgeUse& y) { return x.key < y.key; });
  // Face components by union-find through shared edges.
  std::vector<int> parent(m.triangles.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x)
      x = parent[static_cast<std::size_t>(x)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    int forward = 0;
    while (j < uses.size() && uses[j].key == uses[i].key) {
      forward += uses[j].forward ? 1 : 0;
      parent[static_cast<std::size_t>(find(uses[j].face))] = find(uses[i].face);
      ++j;
    }
    const int total = static_cast<int>(j - i);
    ++r.edges;
    if (total == 1)
      ++r.boundary_edges;
    else if (total > 2)
      ++r.non_manifold_edges;
    else if (forward != 1)
      ++r.inconsistent_edges;
    i = j;
  }
  r.vertices = static_cast<int>(std::count(used.begin(), used.end(), 1));
  r.euler_characteristic = r.vertices - r.edges + r.faces;
  for (std::size_t f = 0; f < parent.size(); ++f)
    r.components += find(static_cast<int>(f)) == static_cast<int>(f);
  r.non_manifold_vertices = static_cast<int>(non_manifold_fan_vertices(m.triangles).size());
  // Outward: every component has positive signed volume.
  {
    std::vector<double> vol(m.triangles.size(), 0.0);
    const Eigen::Vector3d c = 0.5 * (lo + hi);
    for (std::size_t f = 0; f < m.triangles.size(); ++f) {
      const auto& t = m.triangles[f];
      vol[static_cast<std::size_t>(find(static_cast<int>(f)))] +=
          (m.vertices[static_cast<std::size_t>(t[0])] - c)
              .dot((m.vertices[static_cast<std::size_t>(t[1])] - c)
                       .cross(m.vertices[static_cast<std::size_t>(t[2])] - c));
    }
    r.outward = true;
    for (std::size_t f = 0; f < parent.size(); ++f)
      if (find(static_cast<int>(f)) == static_cast<int>(f)) r.outward = r.outward && vol[f] > 0;
  }
  if (r.closed() && r.manifold()) r.genus = (2 * r.components - r.euler_characteristic) / 2;
  // Self-intersections with CGAL on a valid halfedge mesh.
  if (r.manifold() && r.inconsistent_edges == 0) {
    try {
      auto pairs = self_intersecting_pairs_impl(m, changed);
      r.self_intersecting_pairs = static_cast<int>(pairs.size());
      if (intersecting_pairs) *intersecting_pairs = std::move(pairs);
    } catch (const InvalidInputError&) {
      r.self_intersecting_pairs = -1;
    }
  }
  return r;
}

}  // namespace

MeshValidity check_validity(const TriangleMesh& m,
                            std::vector<std::pair<int, int>>* intersecting_pairs) {
  return check_validity_impl(m, intersecting_pairs, nullptr);
}

MeshValidity check_validity_after_edit(const TriangleMesh& m, const std::vector<int>& changed_faces,
                                       std::vector<std::pair<int, int>>* intersecting_pairs) {
  return check_validity_impl(m, intersecting_pairs, &changed_faces);
}

}  // namespace rvbench
