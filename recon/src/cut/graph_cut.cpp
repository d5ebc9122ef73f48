#include "recon/cut/graph_cut.h"
#include "recon/cut/tet_topology.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <boost/sort/spreadsort/integer_sort.hpp>
#include <maxflow.h>
#include <nanoflann.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <map>
#include <set>
#include <span>
#include <unordered_map>

#include "metrics/core/errors.h"
#include "metrics/validity.h"

namespace rvbench::recon {
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

struct Cloud {
  const std::vector<Vector3d>* pts;
  std::size_t kdtree_get_point_count() const { return pts->size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return (*pts)[i][static_cast<int>(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const { return false; }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3>;

double squared(const Vector3d& p, const Vector3d& q) {
  const double dx = p.x() - q.x(), dy = p.y() - q.y(), dz = p.z() - q.z();
  return dx * dx + dy * dy + dz * dz;  // as nanoflann's L2_Simple_Adaptor sums it
}

// Points bucketed in a uniform grid (counting sort), for nearest-point
// queries with a known upper bound on the distance: only the cells that
// meet the ball of that radius are scanned, so the answer is exact.
class PointGrid {
 public:
  PointGrid(const std::vector<Vector3d>& points, double cell) {
    lo_ = Vector3d::Constant(1e300);
    Vector3d hi = Vector3d::Constant(-1e300);
    for (const auto& p : points) {
      lo_ = lo_.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const Vector3d extent = hi - lo_;
    cell_ = cell;
    // At most ~4M cells.
    while ((std::floor(extent.x() / cell_) + 1) * (std::floor(extent.y() / cell_) + 1) * (std::floor(extent.z() / cell_) + 1) > 4e6) cell_ *= 1.5;
    for (int a = 0; a < 3; ++a) n_[a] = static_cast<int>(std::floor(extent[a] / cell_)) + 1;
    start_.assign(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2] + 1, 0);
    std::vector<std::size_t> of(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      of[i] = index(coord(points[i], 0), coord(points[i], 1), coord(points[i], 2));
      ++start_[of[i] + 1];
    }
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    // The points themselves in cell order: a query reads each cell's
    // points from one contiguous run instead of through an index.
    members_.resize(points.size());
    std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < points.size(); ++i) members_[fill[of[i]]++] = points[i];
  }
  double cell() const { return cell_; }
  /// Squared distance from x to the nearest point, given that one lies
  /// within sqrt(bound2) (inclusive).
  double nearest2(const Vector3d& x, double bound2) const {
    const double r = std::sqrt(bound2);
    int a0[3], a1[3];
    for (int a = 0; a < 3; ++a) {
      a0[a] = std::max(0, static_cast<int>(std::floor((x[a] - r - lo_[a]) / cell_)));
      a1[a] = std::min(n_[a] - 1, static_cast<int>(std::floor((x[a] + r - lo_[a]) / cell_)));
    }
    double best = bound2;
    for (int i = a0[0]; i <= a1[0]; ++i)
      for (int j = a0[1]; j <= a1[1]; ++j)
        for (int k = a0[2]; k <= a1[2]; ++k) {
          const std::size_t c = index(i, j, k);
          for (std::size_t m = start_[c]; m < start_[c + 1]; ++m)
            best = std::min(best, squared(x, members_[m]));
        }
    return best;
  }

 private:
  int coord(const Vector3d& p, int a) const {
    return std::clamp(static_cast<int>(std::floor((p[a] - lo_[a]) / cell_)), 0, n_[a] - 1);
  }
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(i) * static_cast<std::size_t>(n_[1]) + static_cast<std::size_t>(j)) * static_cast<std::size_t>(n_[2]) +
           static_cast<std::size_t>(k);
  }
  Vector3d lo_;
  double cell_ = 1;
  int n_[3] = {1, 1, 1};
  std::vector<std::size_t> start_;
  std::vector<Vector3d> members_;
};

std::vector<std::vector<PolygonClassifier>> prepare(const std::vector<ConstraintPlane>& planes, double margin) {
  std::vector<std::vector<PolygonClassifier>> out(planes.size());
  for (std::size_t i = 0; i < planes.size(); ++i)
    for (const auto& poly : planes[i].contours) out[i].emplace_back(poly, margin);
  return out;
}

constexpr int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

struct Labels {
  const TetMesh& mesh;
  std::vector<std::uint8_t> inside;
  std::vector<std::int8_t> fixed;  // +1 source, -1 sink, 0 free
};

// Connected components of tets with the given label through shared faces.
std::vector<int> components(const TetMesh& m, const std::vector<std::uint8_t>& inside, std::uint8_t label, int& count) {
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
        if (n >= 0 && inside[static_cast<std::size_t>(n)] == label && comp[static_cast<std::size_t>(n)] < 0) {
          comp[static_cast<std::size_t>(n)] = count;
          todo.push_back(n);
        }
    }
    ++count;
  }
  return comp;
}

struct BoundaryFace {
  std::array<int, 3> v;  // oriented outward
  int inside_tet;
};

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
      if (CGAL::orientation(P(f[0]), P(f[1]), P(f[2]), P(m.tets[t][static_cast<std::size_t>(j)])) == CGAL::POSITIVE)
        std::swap(f[1], f[2]);
      faces.push_back({f, static_cast<int>(t)});
    }
  }
  return faces;
}

// Genus of a closed, connected, manifold boundary: (2 - V + E - F) / 2.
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

// Vertices and edges where the boundary is not a 2-manifold. Radix-sorted keys
// instead of ordered maps: this runs after every repair step.
void non_manifold(const std::vector<BoundaryFace>& faces, std::vector<std::pair<int, int>>& bad_edges,
                  std::vector<int>& bad_vertices) {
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
    if (j - i != 2) bad_edges.emplace_back(static_cast<int>(edges[i] >> 32), static_cast<int>(edges[i] & 0xffffffffu));
    i = j;
  }
  std::vector<std::array<int, 3>> triangles;
  triangles.reserve(faces.size());
  for (const auto& f : faces) triangles.push_back(f.v);
  bad_vertices = non_manifold_fan_vertices(triangles);
}

}  // namespace

GraphCutResult graph_cut_surface(const DensePointSet& ps, const GraphCutParams& params) {
  if (!(params.alpha_mm >= 0)) throw InvalidInputError("graph cut: alpha_mm must be >= 0");
  if (!(params.box_padding_mm > 0)) throw InvalidInputError("graph cut: box_padding_mm must be > 0");
  if (!(params.apex_axis_end_fraction > 0.05 && params.apex_axis_end_fraction <= 1))
    throw InvalidInputError("graph cut: apex_axis_end_fraction must be in (0.05, 1]");
  if (ps.points.size() < 4) throw AlgorithmError("graph cut: fewer than 4 points");
  GraphCutResult result;
  auto t0 = Clock::now();

  // Merge near-duplicate points (keeping the first, which carries the plane tag).
  std::vector<Vector3d> pts;
  std::vector<int> plane;
  {
    // A point is dropped when an earlier kept point lies within the
    // tolerance. Such pairs are found by a sweep along a direction that no
    // axis or slice plane shares (points of one slice can share an x, never
    // a projection on it; near-duplicates are rare, and a hash grid of the
    // points took 7 ms of a 10k-point frame), then decided in input order:
    // whether a point is kept depends only on pairs with earlier points,
    // which are decided before it.
    const double tol = params.merge_tolerance_mm;
    const std::size_t n = ps.points.size();
    const Vector3d sweep = Vector3d(1, std::sqrt(2.0), std::sqrt(3.0)).normalized();
    std::vector<double> key(n, 0.0);
    std::vector<std::uint32_t> order;
    order.reserve(n);
    for (std::size_t i = 0; i < n; ++i)
      if (ps.points[i].allFinite()) {  // others are kept: the Delaunay step names them
        key[i] = sweep.dot(ps.points[i]);
        order.push_back(static_cast<std::uint32_t>(i));
      }
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b] || (key[a] == key[b] && a < b); });
    std::vector<std::pair<std::uint32_t, std::uint32_t>> close;  // (later, earlier) in input order
    const double window = tol + 1e-9;  // the projections' rounding must not hide a pair; the distance decides
    for (std::size_t a = 0; a < order.size(); ++a)
      for (std::size_t b = a + 1; b < order.size() && key[order[b]] - key[order[a]] < window; ++b)
        if ((ps.points[order[a]] - ps.points[order[b]]).norm() < tol)
          close.emplace_back(std::max(order[a], order[b]), std::min(order[a], order[b]));
    std::sort(close.begin(), close.end());
    std::vector<std::uint8_t> kept(n, 1);
    for (const auto& [later, earlier] : close)
      if (kept[earlier]) kept[later] = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!kept[i]) continue;
      pts.push_back(ps.points[i]);
      plane.push_back(ps.plane_of_point[i]);
    }
  }
  const std::size_t n_data = pts.size();
  // Padded box, in the stack frame so it hugs the stack.
  Eigen::Matrix3d frame;
  frame.col(0) = ps.u;
  frame.col(1) = ps.v;
  frame.col(2) = ps.normal;
  Vector3d lo = Vector3d::Constant(1e300), hi = Vector3d::Constant(-1e300);
  for (const auto& p : pts) {
    const Vector3d q = frame.transpose() * (p - ps.origin);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  lo -= Vector3d::Constant(params.box_padding_mm);
  hi += Vector3d::Constant(params.box_padding_mm);
  constexpr int kBoxGrid = 4;
  for (int i = 0; i <= kBoxGrid; ++i)
    for (int j = 0; j <= kBoxGrid; ++j)
      for (int k = 0; k <= kBoxGrid; ++k) {
        if (i != 0 && i != kBoxGrid && j != 0 && j != kBoxGrid && k != 0 && k != kBoxGrid) continue;
        const Vector3d q = lo + (hi - lo).cwiseProduct(Vector3d(i, j, k) / kBoxGrid);
        pts.push_back(ps.origin + frame * q);
        plane.push_back(-2);
      }

  const TetMesh mesh = delaunay_tetrahedralize(pts, params.backend);
  result.delaunay_ms = ms_since(t0);
  auto t1 = Clock::now();
  const std::size_t T = mesh.tets.size();
  result.tetrahedra = static_cast<int>(T);

  std::vector<Vector3d> data(pts.begin(), pts.begin() + static_cast<std::ptrdiff_t>(n_data));
  Cloud cloud{&data};

  // Sorted plane positions: an end plane is only constrained on its inner side.
  double first_pos = 1e300, last_pos = -1e300;
  for (const auto& p : ps.planes) {
    first_pos = std::min(first_pos, p.position_mm);
    last_pos = std::max(last_pos, p.position_mm);
  }
  auto position = [&](const Vector3d& x) { return ps.normal.dot(x - ps.origin); };
  std::vector<int> order(ps.planes.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return ps.planes[static_cast<std::size_t>(a)].position_mm < ps.planes[static_cast<std::size_t>(b)].position_mm;
  });
  std::vector<double> positions;
  for (int i : order) positions.push_back(ps.planes[static_cast<std::size_t>(i)].position_mm);
  const auto on_plane = prepare(ps.planes, 0.0);
  const auto between = prepare(ps.planes, params.between_plane_margin_mm);

  using Graph = maxflow::Graph_DDD;
  Graph g(static_cast<int>(T), static_cast<int>(2 * T));
  g.add_node(static_cast<int>(T));
  std::vector<std::int8_t> fixed(T, 0);
  // The measured contour that holds a tet inside (plane * 65536 + contour
  // index; -1: none), to name the slices of a contour the cut leaves out.
  std::vector<long long> held_by_measured(T, -1);
  auto contour_id = [](int plane, std::size_t contour) { return static_cast<long long>(plane) * 65536 + static_cast<long long>(contour); };
  // Tets with a corner on the padded box (always sink), and six times each
  // tet's volume: both are asked for again after every repair step.
  std::vector<std::uint8_t> box_tet(T, 0);
  std::vector<double> six_volume(T);
  for (std::size_t t = 0; t < T; ++t) {
    const auto& q = mesh.tets[t];
    const Vector3d& a = pts[static_cast<std::size_t>(q[0])];
    six_volume[t] = std::abs((pts[static_cast<std::size_t>(q[1])] - a).dot(
        (pts[static_cast<std::size_t>(q[2])] - a).cross(pts[static_cast<std::size_t>(q[3])] - a)));
  }
  for (std::size_t t = 0; t < T; ++t) {
    const auto& tet = mesh.tets[t];
    bool box = false;
    for (int v : tet) box = box || plane[static_cast<std::size_t>(v)] == -2;
    if (box) {
      box_tet[t] = 1;
      fixed[t] = -1;
      continue;
    }
    for (int j = 0; j < 4 && fixed[t] == 0; ++j) {
      const int a = tet[kFace[j][0]], b = tet[kFace[j][1]], c = tet[kFace[j][2]];
      const int pa = plane[static_cast<std::size_t>(a)];
      if (pa < 0 || pa != plane[static_cast<std::size_t>(b)] || pa != plane[static_cast<std::size_t>(c)]) continue;
      const ConstraintPlane& cp = ps.planes[static_cast<std::size_t>(pa)];
      const double side = position(pts[static_cast<std::size_t>(tet[static_cast<std::size_t>(j)])]) - cp.position_mm;
      const bool toward = (side > 0 && cp.position_mm < last_pos - 1e-9) || (side < 0 && cp.position_mm > first_pos + 1e-9);
      if (!toward) continue;
      const Vector3d centroid = (pts[static_cast<std::size_t>(a)] + pts[static_cast<std::size_t>(b)] + pts[static_cast<std::size_t>(c)]) / 3.0;
      const Vector3d d = centroid - ps.origin;
      const Vector2d w(d.dot(ps.u), d.dot(ps.v));
      bool in = false;
      const auto& contours = on_plane[static_cast<std::size_t>(pa)];
      for (std::size_t k = 0; k < contours.size() && !in; ++k)
        if (contours[k].classify(w) > 0) {
          in = true;
          if (cp.measured) held_by_measured[t] = contour_id(pa, k);
        }
      fixed[t] = in ? 1 : -1;
    }
    if (fixed[t] != 0 || order.size() < 2) continue;
    // Planes that cut the tet: the centroid of the cross-section, tested
    // against that plane's contours. A tet lying between two consecutive
    // planes (touching both) is tested with its centroid on both. Votes
    // closer than the margin to a contour abstain; conflicting votes leave
    // the tet free for the energy to decide.
    std::array<double, 4> sv{};
    Vector3d centroid = Vector3d::Zero();
    for (int q = 0; q < 4; ++q) {
      sv[static_cast<std::size_t>(q)] = position(pts[static_cast<std::size_t>(tet[static_cast<std::size_t>(q)])]);
      centroid += 0.25 * pts[static_cast<std::size_t>(tet[static_cast<std::size_t>(q)])];
    }
    const double s_lo = *std::min_element(sv.begin(), sv.end()), s_hi = *std::max_element(sv.begin(), sv.end());
    int votes_in = 0, votes_out = 0;
    long long measured_in = -1;
    auto vote = [&](std::size_t q, const Vector3d& x) {
      const Vector3d d = x - ps.origin;
      const Vector2d w(d.dot(ps.u), d.dot(ps.v));
      bool in = false;
      std::size_t inside_of = 0;
      const auto& contours = between[static_cast<std::size_t>(order[q])];
      for (std::size_t c = 0; c < contours.size(); ++c) {
        const int k = contours[c].classify(w);
        if (k == 0) return;  // too close to a contour to vote
        if (k > 0 && !in) inside_of = c;
        in = in || k > 0;
      }
      (in ? votes_in : votes_out)++;
      if (in && ps.planes[static_cast<std::size_t>(order[q])].measured) measured_in = contour_id(order[q], inside_of);
    };
    const auto first = std::upper_bound(positions.begin(), positions.end(), s_lo + 1e-9);
    const auto last = std::lower_bound(positions.begin(), positions.end(), s_hi - 1e-9);
    for (auto it = first; it < last; ++it) {
      // Strictly inside the tet's range: intersect its six edges with the plane.
      const double sp = *it;
      Vector3d sum = Vector3d::Zero();
      int n = 0;
      for (int a = 0; a < 4; ++a)
        for (int c = a + 1; c < 4; ++c) {
          const double sa = sv[static_cast<std::size_t>(a)] - sp, sc = sv[static_cast<std::size_t>(c)] - sp;
          if ((sa < 0) == (sc < 0) || sa == sc) continue;
          const double f = sa / (sa - sc);
          sum += pts[static_cast<std::size_t>(tet[static_cast<std::size_t>(a)])] +
                 f * (pts[static_cast<std::size_t>(tet[static_cast<std::size_t>(c)])] - pts[static_cast<std::size_t>(tet[static_cast<std::size_t>(a)])]);
          ++n;
        }
      if (n > 0) vote(static_cast<std::size_t>(it - positions.begin()), sum / n);
    }
    if (first == last && first != positions.begin() && first != positions.end()) {
      // No plane strictly inside: between the two consecutive planes around it.
      const std::size_t k = static_cast<std::size_t>(first - positions.begin()) - 1;
      if (s_hi <= positions[k + 1] + 1e-9) {
        vote(k, centroid);
        vote(k + 1, centroid);
      }
    }
    if (votes_in > 0 && votes_out == 0) {
      fixed[t] = 1;
      held_by_measured[t] = measured_in;
    } else if (votes_out > 0 && votes_in == 0) {
      fixed[t] = -1;
    }
  }
  if (params.apex_axis_inside && ps.has_apex) {
    // Every free tet the axis passes through becomes source (plane
    // constraints are not overridden): the segment clipped against the tet's
    // four face planes (Cyrus-Beck) keeps a part of [0.05, end] of it. Tets
    // along a segment share faces, so the constrained chain is connected.
    const Vector3d a = ps.apex_foot, ab = ps.apex - ps.apex_foot;
    const double end = params.apex_axis_end_fraction;
    const Vector3d slo = (a + 0.05 * ab).cwiseMin(a + end * ab), shi = (a + 0.05 * ab).cwiseMax(a + end * ab);
    auto orient = [](const Vector3d& p, const Vector3d& q, const Vector3d& r, const Vector3d& x) {
      return (q - p).cross(r - p).dot(x - p);
    };
    for (std::size_t t = 0; t < T; ++t) {
      if (fixed[t] != 0) continue;
      const auto& q = mesh.tets[t];
      Vector3d lo = pts[static_cast<std::size_t>(q[0])], hi = lo;
      for (int v : q) {
        lo = lo.cwiseMin(pts[static_cast<std::size_t>(v)]);
        hi = hi.cwiseMax(pts[static_cast<std::size_t>(v)]);
      }
      if ((lo.array() > shi.array()).any() || (hi.array() < slo.array()).any()) continue;
      double u0 = 0.05, u1 = end;
      for (int j = 0; j < 4 && u0 <= u1; ++j) {
        const Vector3d& p0 = pts[static_cast<std::size_t>(q[kFace[j][0]])];
        const Vector3d& p1 = pts[static_cast<std::size_t>(q[kFace[j][1]])];
        const Vector3d& p2 = pts[static_cast<std::size_t>(q[kFace[j][2]])];
        const double side = orient(p0, p1, p2, pts[static_cast<std::size_t>(q[static_cast<std::size_t>(j)])]);
        if (side == 0) {
          u1 = -1;  // flat tet
          break;
        }
        // Inside: f(u) = f0 + u * df >= 0.
        const double f0 = orient(p0, p1, p2, a) / side, df = orient(p0, p1, p2, a + ab) / side - f0;
        if (df == 0) {
          if (f0 < 0) u1 = -1;
        } else if (df > 0) {
          u0 = std::max(u0, -f0 / df);
        } else {
          u1 = std::min(u1, -f0 / df);
        }
      }
      if (u0 <= u1) fixed[t] = 1;
    }
  }
  // d_ij: the distance from a facet's centroid to the nearest data point.
  // The nearest of the facet's own data vertices bounds it; within three
  // grid cells a uniform grid answers, beyond that (facets near the padded
  // box) the k-d tree, pruned by the bound. Both are exact and give the same
  // value. (A greedy descent on the Delaunay graph is exact too but was 10x
  // slower: cap and apex vertices have thousands of neighbours.)
  struct Nearest {
    double best;
    bool full() const { return true; }
    bool addPoint(double d2, unsigned int) {
      best = std::min(best, d2);
      return true;
    }
    double worstDist() const { return best; }
  };
  struct Facet {
    int t, n;
    double area;
    Vector3d centroid;
    double bound2;
    bool held;  // both tets held to the same terminal
  };
  std::vector<Facet> facets;
  facets.reserve(2 * T);
  for (std::size_t t = 0; t < T; ++t)
    for (int j = 0; j < 4; ++j) {
      const int n = mesh.neighbors[t][static_cast<std::size_t>(j)];
      if (n <= static_cast<int>(t)) continue;  // hull face, or counted from the other side
      const auto& tet = mesh.tets[t];
      const std::array<int, 3> corner{tet[kFace[j][0]], tet[kFace[j][1]], tet[kFace[j][2]]};
      const Vector3d& a = pts[static_cast<std::size_t>(corner[0])];
      const Vector3d& b = pts[static_cast<std::size_t>(corner[1])];
      const Vector3d& c = pts[static_cast<std::size_t>(corner[2])];
      Facet f{static_cast<int>(t), n, 0.5 * (b - a).cross(c - a).norm(), (a + b + c) / 3.0, std::numeric_limits<double>::infinity(),
              fixed[t] != 0 && fixed[t] == fixed[static_cast<std::size_t>(n)]};
      for (int v : corner)
        if (static_cast<std::size_t>(v) < n_data) f.bound2 = std::min(f.bound2, squared(f.centroid, pts[static_cast<std::size_t>(v)]));
      facets.push_back(f);
    }
  // Cell size: the median bound, so that most queries scan a 2x2x2 block.
  double cell = 1.0;
  {
    std::vector<double> b;
    for (std::size_t i = 0; i < facets.size(); i += 16)
      if (std::isfinite(facets[i].bound2)) b.push_back(facets[i].bound2);
    if (!b.empty()) {
      std::nth_element(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(b.size() / 2), b.end());
      cell = std::max(2 * std::sqrt(b[b.size() / 2]), 1e-3);
    }
  }
  const PointGrid grid(data, cell);
  // Squared distance from x to the nearest data point, one lying within
  // sqrt(bound2).
  std::optional<KdTree> tree;  // built on the first query beyond the grid's reach
  auto nearest2 = [&](const Vector3d& x, double bound2) {
    if (bound2 <= 9 * grid.cell() * grid.cell()) return grid.nearest2(x, bound2);
    if (!tree) {
      tree.emplace(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(12));
      tree->buildIndex();
    }
    Nearest rs{bound2};
    tree->findNeighbors(rs, x.data(), nanoflann::SearchParams());
    return rs.best;
  };
  auto capacity_of = [&](const Facet& f) { return (std::sqrt(nearest2(f.centroid, f.bound2)) + params.alpha_mm) * f.area; };
  // An edge between two tets held to the same terminal is never cut, and
  // the labels (the nodes the source reaches at the end) do not depend on
  // it: it is left out of the graph. (In exact arithmetic; in doubles the
  // flow's rounding could differ, but every case of the five shipped
  // studies came out value for value the same.) Most such facets lie in
  // the padded box, far from the data, where d_ij costs most: 71 % of the
  // facets and two thirds of this stage's instructions on a cohort frame.
  // Their capacities are computed only if the energy of a relabelling
  // below needs them (NaN until then).
  double total_capacity = 0;
  std::vector<double> capacity(facets.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < facets.size(); ++i) {
    if (facets[i].held) continue;
    capacity[i] = capacity_of(facets[i]);
    g.add_edge(facets[i].t, facets[i].n, capacity[i], capacity[i]);
    total_capacity += capacity[i];
    ++result.graph_edges;
  }
  const double inf = 1e3 * (total_capacity + 1.0);
  for (std::size_t t = 0; t < T; ++t) {
    if (fixed[t] > 0) {
      g.add_tweights(static_cast<int>(t), inf, 0);
      ++result.source_tets;
    } else if (fixed[t] < 0) {
      g.add_tweights(static_cast<int>(t), 0, inf);
      ++result.sink_tets;
    }
  }
  result.graph_ms = ms_since(t1);
  auto t2 = Clock::now();
  if (result.source_tets == 0) throw AlgorithmError("graph cut: no tetrahedron is constrained inside (no contour face)");
  result.flow = g.maxflow();
  std::vector<std::uint8_t> inside(T, 0);
  for (std::size_t t = 0; t < T; ++t) inside[t] = g.what_segment(static_cast<int>(t)) == Graph::SOURCE ? 1 : 0;
  result.maxflow_ms = ms_since(t2);
  auto t3 = Clock::now();

  // Keep the largest inside component; fill enclosed outside cavities. Run
  // again after every repair step: growing can enclose a new cavity.
  // Between repair steps only a few labels change: when CleanLabelCheck
  // shows that the last clean-up's result still holds (one inside
  // component, no cavity), the global search, which would change nothing,
  // is skipped.
  int count = 0;
  std::vector<std::uint8_t> cleaned;  // the labels after the last clean-up
  CleanLabelCheck clean_check(T);
  bool report_drops = true;
  auto clean_components = [&] {
  if (!cleaned.empty() && clean_check.holds(mesh, inside, cleaned, box_tet)) {
    cleaned = inside;
    return;
  }
  auto comp = components(mesh, inside, 1, count);
  if (count == 0) throw AlgorithmError("graph cut: the minimum cut is empty");
  {
    std::vector<double> volume(static_cast<std::size_t>(count), 0.0);
    for (std::size_t t = 0; t < T; ++t)
      if (inside[t]) volume[static_cast<std::size_t>(comp[t])] += six_volume[t];
    const int keep = static_cast<int>(std::max_element(volume.begin(), volume.end()) - volume.begin());
    std::map<long long, std::pair<double, double>> held;  // contour -> (held volume, dropped)
    double dropped = 0;
    for (std::size_t t = 0; t < T; ++t) {
      const bool drop = inside[t] && comp[t] != keep;
      if (report_drops && held_by_measured[t] >= 0 && fixed[t] > 0) {
        auto& h = held[held_by_measured[t]];
        h.first += six_volume[t];
        if (drop) h.second += six_volume[t];
      }
      if (drop) {
        inside[t] = 0;
        dropped += six_volume[t];
      }
    }
    if (report_drops) {
      // Only what the cut itself left apart: later drops are pieces the
      // repair's emptying splits off. A contour counts as left out when
      // most of what it holds inside is dropped; fragments (a crescent's
      // horn tips on an apical slice: 1-40 mm^3 on most paper-cohort
      // frames) leave the contour in the surface.
      result.dropped_inside_ml = dropped / 6000.0;
      std::set<int> planes;
      for (const auto& [id, h] : held)
        if (h.second > 0.5 * h.first) planes.insert(static_cast<int>(id / 65536));
      for (int pl : planes) result.dropped_plane_positions_mm.push_back(ps.planes[static_cast<std::size_t>(pl)].position_mm);
      std::sort(result.dropped_plane_positions_mm.begin(), result.dropped_plane_positions_mm.end());
      report_drops = false;
    }
  }
  {
    auto out_comp = components(mesh, inside, 0, count);
    std::vector<bool> touches_box(static_cast<std::size_t>(count), false);
    for (std::size_t t = 0; t < T; ++t)
      if (!inside[t] && box_tet[t]) touches_box[static_cast<std::size_t>(out_comp[t])] = true;
    for (std::size_t t = 0; t < T; ++t)
      if (!inside[t] && !touches_box[static_cast<std::size_t>(out_comp[t])]) inside[t] = 1;
  }
  cleaned = inside;
  };
  // Tunnels through thin parts (the crescent's horns) make handles; the
  // outside is grown as a ball and what it cannot reach is inside.
  std::vector<std::uint8_t> sink(T, 0);
  for (std::size_t t = 0; t < T; ++t) sink[t] = fixed[t] < 0;
  TunnelGrowth growth = TunnelGrowth::Simple;
  auto fill_tunnels = [&] {
    const std::vector<std::uint8_t> before = inside;
    result.tunnel_tets += fill_outside_tunnels(mesh, inside, sink, growth);
    for (std::size_t t = 0; t < T; ++t) result.tunnel_sink_tets += sink[t] && inside[t] && !before[t];
  };
  // (Filled only when the manifold surface turns out to have handles: see below.)
  // Manifold repair, local and smallest first. Around a non-manifold edge
  // (vertex), the tets sharing it split into inside and outside fans joined
  // through their faces that contain the edge (vertex). The cheapest of
  // these, by tet volume, is applied: fill every outside fan but the
  // largest, fill all of them, empty every inside fan but the largest, or
  // empty all of them. Box tets are never filled; other constrained tets
  // count ten times their volume. Filling or emptying everything around a
  // vertex with thousands of tets (an apex) was what inflated real frames.
  // After kLocal rounds, or as soon as it stalls, the blunt rule takes over.
  // The tets around each vertex, ascending, in one array (counting sort).
  std::vector<int> vt_start(pts.size() + 1, 0), vt_tets(4 * T);
  for (std::size_t t = 0; t < T; ++t)
    for (int v : mesh.tets[t]) ++vt_start[static_cast<std::size_t>(v) + 1];
  for (std::size_t v = 0; v < pts.size(); ++v) vt_start[v + 1] += vt_start[v];
  {
    std::vector<int> fill(vt_start.begin(), vt_start.end() - 1);
    for (std::size_t t = 0; t < T; ++t)
      for (int v : mesh.tets[t]) vt_tets[static_cast<std::size_t>(fill[static_cast<std::size_t>(v)]++)] = static_cast<int>(t);
  }
  auto vertex_tets = [&](int v) {
    const auto b = static_cast<std::size_t>(vt_start[static_cast<std::size_t>(v)]);
    const auto e = static_cast<std::size_t>(vt_start[static_cast<std::size_t>(v) + 1]);
    return std::span<const int>(vt_tets.data() + b, e - b);
  };
  auto is_box_tet = [&](int t) { return box_tet[static_cast<std::size_t>(t)] != 0; };
  auto tet_volume = [&](int t) { return six_volume[static_cast<std::size_t>(t)] / 6; };
  // `around`: sorted tets containing every vertex of `key` (one or two).
  auto repair_locally = [&](std::span<const int> around, std::array<int, 2> key, int key_size) {
    auto contains_key = [&](int t, int j) {  // face j of tet t (opposite corner j) holds the key
      const auto& q = mesh.tets[static_cast<std::size_t>(t)];
      for (int k = 0; k < key_size; ++k)
        if (q[static_cast<std::size_t>(j)] == key[static_cast<std::size_t>(k)]) return false;
      return true;
    };
    std::vector<int> comp(around.size(), -1);
    std::vector<std::vector<int>> fans[2];  // [label] -> fans (indices into around)
    for (std::size_t s0 = 0; s0 < around.size(); ++s0) {
      if (comp[s0] >= 0) continue;
      const std::uint8_t label = inside[static_cast<std::size_t>(around[s0])];
      std::vector<int> fan{static_cast<int>(s0)}, todo{static_cast<int>(s0)};
      comp[s0] = 1;
      while (!todo.empty()) {
        const int i = todo.back();
        todo.pop_back();
        const int t = around[static_cast<std::size_t>(i)];
        for (int j = 0; j < 4; ++j) {
          if (!contains_key(t, j)) continue;
          const int n = mesh.neighbors[static_cast<std::size_t>(t)][static_cast<std::size_t>(j)];
          if (n < 0 || inside[static_cast<std::size_t>(n)] != label) continue;
          const auto it = std::lower_bound(around.begin(), around.end(), n);
          if (it == around.end() || *it != n) continue;
          const auto k = static_cast<std::size_t>(it - around.begin());
          if (comp[k] >= 0) continue;
          comp[k] = 1;
          fan.push_back(static_cast<int>(k));
          todo.push_back(static_cast<int>(k));
        }
      }
      fans[label].push_back(std::move(fan));
    }
    if (fans[0].size() <= 1 && fans[1].size() <= 1) return;  // manifold here now
    constexpr double kInf = std::numeric_limits<double>::infinity();
    auto fan_cost = [&](const std::vector<int>& fan, bool to_inside) {
      double c = 0;
      for (int i : fan) {
        const int t = around[static_cast<std::size_t>(i)];
        if (to_inside && is_box_tet(t)) return kInf;
        c += tet_volume(t) * (fixed[static_cast<std::size_t>(t)] != 0 ? 10.0 : 1.0);
      }
      return c;
    };
    // Options: (label to flip, keep the largest fan of that label?)
    double best = kInf;
    int best_label = -1;
    bool best_keep = false;
    for (int label = 0; label < 2; ++label) {
      std::vector<double> costs;
      for (const auto& fan : fans[label]) costs.push_back(fan_cost(fan, label == 0));
      const double all = std::accumulate(costs.begin(), costs.end(), 0.0);
      if (all < best) best = all, best_label = label, best_keep = false;
      if (costs.size() >= 2) {
        const double but_largest = all - *std::max_element(costs.begin(), costs.end());
        if (but_largest < best) best = but_largest, best_label = label, best_keep = true;
      }
    }
    if (best_label < 0) return;  // nothing allowed (box tets all around): the iteration limit reports it
    auto& chosen = fans[best_label];
    std::size_t keep = chosen.size();
    if (best_keep) {
      double largest = -1;
      for (std::size_t f = 0; f < chosen.size(); ++f) {
        const double c = fan_cost(chosen[f], best_label == 0);
        if (c > largest) largest = c, keep = f;
      }
    }
    for (std::size_t f = 0; f < chosen.size(); ++f) {
      if (f == keep) continue;
      for (int i : chosen[f]) {
        inside[static_cast<std::size_t>(around[static_cast<std::size_t>(i)])] = best_label == 0 ? 1 : 0;
        ++result.repaired_tets;
      }
    }
  };
  constexpr int kLocal = 12, kGrow = 20, kShrink = 10;
  std::vector<BoundaryFace> faces;
  std::size_t fewest = std::numeric_limits<std::size_t>::max();
  int since_fewer = 0;
  int blunt_from = kLocal;  // first iteration of the blunt rule
  bool fill_held = false;   // the blunt rule may fill tets held outside (the fallback, see below)
  // The repair's fan flips can open a handle again (filling the outside fan
  // at a pinch joins two inside fans): then the tunnels are filled again
  // and the repair repeated, up to kTopologyRounds times.
  constexpr int kTopologyRounds = 4;
  // Defects are found in full once, then updated where labels changed: the
  // status of a vertex (an edge) depends only on the tets that contain it
  // (both ends), so only the vertices of relabelled tets need a new look.
  // The lists are the full detection's, in its order.
  std::vector<std::uint8_t> vertex_bad(pts.size(), 0), candidate(pts.size(), 0);
  std::set<std::uint64_t> edge_bad;
  std::vector<std::uint8_t> detected;  // labels at the last detection
  auto edge_key = [](int a, int b) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(std::min(a, b))) << 32) | static_cast<std::uint32_t>(std::max(a, b));
  };
  // The boundary fan around v from the tets that contain it.
  std::vector<std::array<int, 2>> fan;  // the other two vertices of each face
  std::vector<int> fan_parent;
  std::vector<std::pair<int, int>> ends;  // (other vertex, fan face)
  auto recheck_vertex = [&](int v) {
    fan.clear();
    for (int t : vertex_tets(v)) {
      if (!inside[static_cast<std::size_t>(t)]) continue;
      const auto& q = mesh.tets[static_cast<std::size_t>(t)];
      for (int j = 0; j < 4; ++j) {
        if (q[static_cast<std::size_t>(j)] == v) continue;  // the face opposite v does not contain it
        const int n = mesh.neighbors[static_cast<std::size_t>(t)][static_cast<std::size_t>(j)];
        if (n >= 0 && inside[static_cast<std::size_t>(n)]) continue;
        std::array<int, 2> o{};
        int k = 0;
        for (int c = 0; c < 3; ++c) {
          const int w = q[static_cast<std::size_t>(kFace[j][c])];
          if (w != v) o[static_cast<std::size_t>(k++)] = w;
        }
        fan.push_back(o);
      }
    }
    ends.clear();
    for (std::size_t f = 0; f < fan.size(); ++f)
      for (int w : fan[f]) ends.emplace_back(w, static_cast<int>(f));
    std::sort(ends.begin(), ends.end());
    fan_parent.resize(fan.size());
    std::iota(fan_parent.begin(), fan_parent.end(), 0);
    auto root = [&](int x) {
      while (fan_parent[static_cast<std::size_t>(x)] != x)
        x = fan_parent[static_cast<std::size_t>(x)] = fan_parent[static_cast<std::size_t>(fan_parent[static_cast<std::size_t>(x)])];
      return x;
    };
    for (std::size_t i = 0; i < ends.size();) {
      std::size_t j = i;
      while (j < ends.size() && ends[j].first == ends[i].first) ++j;
      const auto key = edge_key(v, ends[i].first);
      if (j - i != 2) edge_bad.insert(key);
      else edge_bad.erase(key);
      for (std::size_t k = i + 1; k < j; ++k) fan_parent[static_cast<std::size_t>(root(ends[k].second))] = root(ends[i].second);
      i = j;
    }
    int roots = 0;
    for (std::size_t f = 0; f < fan.size(); ++f) roots += root(static_cast<int>(f)) == static_cast<int>(f);
    vertex_bad[static_cast<std::size_t>(v)] = fan.size() >= 2 && roots > 1;
  };
  // The labels and the topology counts of the result, saved and put back.
  struct Outcome {
    std::vector<std::uint8_t> inside;
    int tunnel = 0, sink = 0, repaired = 0, cut = 0;
    bool undone = false;
    TunnelGrowth growth = TunnelGrowth::Simple;
  };
  auto save = [&] {
    return Outcome{inside, result.tunnel_tets, result.tunnel_sink_tets, result.repaired_tets, result.handle_cut_tets,
                   result.tunnel_fill_undone, result.tunnel_growth};
  };
  auto restore = [&](const Outcome& o) {
    inside = o.inside;
    result.tunnel_tets = o.tunnel;
    result.tunnel_sink_tets = o.sink;
    result.repaired_tets = o.repaired;
    result.handle_cut_tets = o.cut;
    result.tunnel_fill_undone = o.undone;
    result.tunnel_growth = o.growth;
  };
  Outcome before_fill;
  double volume_before_fill = 0;
  // Back to the labels (and counts) from before the last fill.
  auto undo_fill = [&] {
    restore(before_fill);
    result.tunnel_fill_undone = true;
  };
  // A plug through the padded box's tets (the box is sink; only a fill can
  // set them inside) puts a box corner on the surface, tens of mm from the
  // data: on the outflow phantom at 6 mm slices a tunnel fill plugged the
  // slit between tube and body with 7 box tets, one corner 38 mm off the
  // truth, and smoothing left a 15 mm spike.
  auto box_inside = [&] {
    for (std::size_t t = 0; t < T; ++t)
      if (inside[t] && box_tet[t]) return true;
    return false;
  };
  auto inside_volume = [&] {
    double v = 0;
    for (std::size_t t = 0; t < T; ++t)
      if (inside[t]) v += tet_volume(static_cast<int>(t));
    return v;
  };
  // The labels after the first repair (before any fill), for a retry with
  // another growth.
  std::vector<std::uint8_t> after_repair;
  int repaired_after_repair = 0;
  auto run_rounds = [&](int first_round) {
  for (int topology_round = first_round;; ++topology_round) {
  fewest = std::numeric_limits<std::size_t>::max();
  since_fewer = 0;
  blunt_from = kLocal;
  // After a fill the defect lists (empty: the repair had finished) are
  // brought up to date where labels changed, as in any later iteration.
  bool undone = false;
  try {
  for (int iteration = topology_round == 0 ? 0 : 1;; ++iteration) {
    if (iteration > 0) clean_components();
    std::vector<std::pair<int, int>> bad_edges;
    std::vector<int> bad_vertices;
    if (iteration == 0) {
      faces = boundary_faces(mesh, inside, pts);
      non_manifold(faces, bad_edges, bad_vertices);
      for (const auto& [a, b] : bad_edges) edge_bad.insert(edge_key(a, b));
      for (int v : bad_vertices) vertex_bad[static_cast<std::size_t>(v)] = 1;
    } else {
      std::vector<int> touched;
      for (std::size_t t = 0; t < T; ++t)
        if (inside[t] != detected[t])
          for (int v : mesh.tets[t])
            if (!candidate[static_cast<std::size_t>(v)]) {
              candidate[static_cast<std::size_t>(v)] = 1;
              touched.push_back(v);
            }
      for (int v : touched) {
        // Edges at v that no longer bound anything are not revisited by the
        // fan: drop v's edges (as the smaller end) first. An edge can only
        // change when both its ends are touched, so each is looked at again.
        const auto from = static_cast<std::uint64_t>(static_cast<std::uint32_t>(v)) << 32;
        edge_bad.erase(edge_bad.lower_bound(from), edge_bad.lower_bound(from + (std::uint64_t{1} << 32)));
        recheck_vertex(v);
        candidate[static_cast<std::size_t>(v)] = 0;
      }
      for (const auto key : edge_bad) bad_edges.emplace_back(static_cast<int>(key >> 32), static_cast<int>(key & 0xffffffffu));
      for (std::size_t v = 0; v < pts.size(); ++v)
        if (vertex_bad[v]) bad_vertices.push_back(static_cast<int>(v));
    }
    detected = inside;
    if (bad_edges.empty() && bad_vertices.empty()) break;
    // The local rule can stall (clean_components refills an enclosed fan it
    // emptied, or a fix moves the defect next door): two rounds without
    // fewer defects end it.
    const std::size_t defects = bad_edges.size() + bad_vertices.size();
    if (defects < fewest) fewest = defects, since_fewer = 0;
    else ++since_fewer;
    if (iteration < blunt_from && since_fewer >= 2) blunt_from = iteration;
    if (iteration >= blunt_from + kGrow + kShrink)
      throw AlgorithmError("graph cut: the surface could not be made manifold (" + std::to_string(bad_edges.size()) +
                           " edges, " + std::to_string(bad_vertices.size()) + " vertices left)");
    if (iteration < blunt_from) {
      for (const auto& [a, b] : bad_edges) {
        std::vector<int> around;
        const auto ta = vertex_tets(a);
        const auto tb = vertex_tets(b);
        std::set_intersection(ta.begin(), ta.end(), tb.begin(), tb.end(), std::back_inserter(around));
        repair_locally(around, {a, b}, 2);
      }
      for (int v : bad_vertices) repair_locally(vertex_tets(v), {v, v}, 1);
      continue;
    }
    // The local rule can cycle between two states; then the blunt rule
    // takes over: around each defect, every outside tet is filled or every
    // inside tet emptied, whichever costs less (tet volumes, tets held to a
    // terminal ten times, as in the local rule; box tets are never filled),
    // and after emptying the largest inside component is kept. Until
    // 2026-12-20 it filled every outside tet but box tets for 20 rounds and
    // then emptied: on the outflow phantom at 6 mm slices (ED) a pinch where
    // the tube's wall meets the body's then filled 180 tets held outside
    // along 20 mm of the crease, a fin whose faces reached 10.7 mm outside
    // the truth (the raw cut's Hausdorff distance 15.3 mm; 3.8 mm now).
    // That rule is still the fallback (fill_held) where this one fails.
    const bool grow = iteration < blunt_from + kGrow;
    bool emptied = false, force_fill = false;
    auto flip_around = [&](std::span<const int> tets) {
      bool fill = grow;
      if (!fill_held) {
        double fill_cost = 0, empty_cost = 0;
        for (int t : tets) {
          const auto ut = static_cast<std::size_t>(t);
          const double w = tet_volume(t) * (fixed[ut] != 0 ? 10.0 : 1.0);
          if (inside[ut]) empty_cost += w;
          else if (is_box_tet(t)) fill_cost = std::numeric_limits<double>::infinity();
          else fill_cost += w;
        }
        fill = force_fill || fill_cost <= empty_cost;
      } else if (!grow) {
        emptied = true;  // the old rule keeps the largest component after every emptying round
      }
      for (int t : tets) {
        const auto ut = static_cast<std::size_t>(t);
        if (fill && !inside[ut] && !is_box_tet(t)) {
          inside[ut] = 1;
          ++result.repaired_tets;
        } else if (!fill && inside[ut]) {
          inside[ut] = 0;
          emptied = true;
          ++result.repaired_tets;
        }
      }
    };
    auto flip_all = [&] {
      for (const auto& [a, b] : bad_edges) {
        std::vector<int> around;
        const auto ta = vertex_tets(a);
        const auto tb = vertex_tets(b);
        std::set_intersection(ta.begin(), ta.end(), tb.begin(), tb.end(), std::back_inserter(around));
        flip_around(around);
      }
      for (int v : bad_vertices) flip_around(vertex_tets(v));
      if (emptied) {
        // Emptying may split the inside: keep its largest component again.
        auto c2 = components(mesh, inside, 1, count);
        if (count == 0) throw AlgorithmError("graph cut: manifold repair removed the whole surface");
        std::vector<int> sizes(static_cast<std::size_t>(count), 0);
        for (std::size_t t = 0; t < T; ++t)
          if (inside[t]) ++sizes[static_cast<std::size_t>(c2[t])];
        const int keep = static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
        for (std::size_t t = 0; t < T; ++t)
          if (inside[t] && c2[t] != keep) inside[t] = 0;
      }
    };
    const std::vector<std::uint8_t> before_blunt = fill_held ? std::vector<std::uint8_t>{} : inside;
    const double volume_before_blunt = fill_held ? 0.0 : inside_volume();
    const int repaired_before_blunt = result.repaired_tets;
    flip_all();
    // An emptying that cuts off more than max_tunnel_fill_volume_fraction
    // of the inside (a part held only through the defect, dropped as a
    // smaller component) gives way to filling at every defect of the round.
    if (!fill_held && emptied && inside_volume() < (1 - params.max_tunnel_fill_volume_fraction) * volume_before_blunt) {
      inside = before_blunt;
      result.repaired_tets = repaired_before_blunt;
      emptied = false;
      force_fill = true;
      flip_all();
    }
  }
  } catch (const AlgorithmError&) {
    // A repair after a fill that fails gives way to the manifold surface
    // before that fill (handles and all); the first repair's failure is
    // the frame's.
    if (topology_round == 0) throw;
    undo_fill();
    undone = true;
  }
  if (!undone && topology_round > 0) {
    // The repair after a fill may grow far beyond the plugs (its blunt
    // rule fills everything around a stubborn defect), or the plug may
    // reach the padded box: then the handle is the smaller error, and the
    // surface before the fill is kept (the other fills and the handle cut
    // below are tried from there).
    const double now = inside_volume();
    if (box_inside() ||
        std::abs(now - volume_before_fill) > params.max_tunnel_fill_volume_fraction * volume_before_fill) {
      undo_fill();
      undone = true;
    }
  }
  if (undone || !params.fill_tunnels || topology_round + 1 >= kTopologyRounds) break;
  faces = boundary_faces(mesh, inside, pts);
  if (boundary_genus(faces) == 0) break;
  if (topology_round == 0) {
    after_repair = inside;
    repaired_after_repair = result.repaired_tets;
  }
  before_fill = save();
  volume_before_fill = inside_volume();
  fill_tunnels();
  }
  };
  // The labelling from the cut's labels: clean-up, manifold repair, tunnel
  // filling and its retries.
  const std::vector<std::uint8_t> cut_labels = inside;
  auto label = [&] {
  clean_components();
  run_rounds(0);
  if (!after_repair.empty() && boundary_genus(boundary_faces(mesh, inside, pts)) > 0) {
    // Handles are left: the repair after a simple fill opened them again,
    // or the fill was undone. From the first repair's labels, try again:
    // plug the tunnels by shelling until it is stuck and simple steps after
    // that, or by shelling alone (a fill that needs no repair); or cut the
    // handles instead, growing the inside from its deepest tet (by shelling
    // and then simple steps: shelling alone leaves rim tets behind, 1.4 %
    // of the volume on a cohort frame).
    // Of those that leave no handle, the one of least energy (the cut's
    // objective, sum of (d + alpha) s over the surface) is kept, else the
    // simple fill's result. A plug of a wide handle is a membrane one tet
    // thick spanning it; cutting the handle across its narrowest part
    // costs less where the handle is thin.
    // The cut energy of the current labels: a fill or a handle cut may
    // relabel held tets, so held facets count too.
    auto energy = [&] {
      double e = 0;
      for (std::size_t i = 0; i < facets.size(); ++i) {
        const Facet& f = facets[i];
        if (inside[static_cast<std::size_t>(f.t)] == inside[static_cast<std::size_t>(f.n)]) continue;
        if (std::isnan(capacity[i])) capacity[i] = capacity_of(f);
        e += capacity[i];
      }
      return e;
    };
    // Depth of a tet for the cut: its centroid's distance to the point set.
    std::vector<double> depth(T, 0.0);
    for (std::size_t t = 0; t < T; ++t) {
      if (!after_repair[t]) continue;
      Vector3d c = Vector3d::Zero();
      double bound2 = std::numeric_limits<double>::infinity();
      for (int v : mesh.tets[t]) c += 0.25 * pts[static_cast<std::size_t>(v)];
      for (int v : mesh.tets[t])
        if (static_cast<std::size_t>(v) < n_data) bound2 = std::min(bound2, squared(c, pts[static_cast<std::size_t>(v)]));
      if (!std::isfinite(bound2)) continue;  // a box tet: not inside
      depth[t] = std::sqrt(nearest2(c, bound2));
    }
    const Outcome simple_outcome = save();
    std::optional<Outcome> best;
    double best_energy = std::numeric_limits<double>::infinity();
    struct Candidate {
      bool cut;
      TunnelGrowth growth;
    };
    for (const Candidate k : {Candidate{false, TunnelGrowth::ShellingThenSimple}, Candidate{false, TunnelGrowth::Shelling},
                              Candidate{true, TunnelGrowth::ShellingThenSimple}}) {
      inside = after_repair;
      detected = after_repair;
      edge_bad.clear();
      std::fill(vertex_bad.begin(), vertex_bad.end(), 0);
      std::fill(candidate.begin(), candidate.end(), 0);
      result.tunnel_tets = result.tunnel_sink_tets = result.handle_cut_tets = 0;
      result.repaired_tets = repaired_after_repair;
      result.tunnel_fill_undone = false;
      result.tunnel_growth = k.growth;
      growth = k.growth;
      before_fill = save();
      volume_before_fill = inside_volume();
      if (k.cut) result.handle_cut_tets = cut_inside_handles(mesh, inside, depth, k.growth);
      else fill_tunnels();
      run_rounds(1);
      if (box_inside() || boundary_genus(boundary_faces(mesh, inside, pts)) != 0) continue;
      const double e = energy();
      if (e < best_energy) {
        best_energy = e;
        best = save();
      }
    }
    restore(best ? *best : simple_outcome);
  }
  };
  try {
    label();
  } catch (const AlgorithmError&) {
    // Where the repair cannot make the surface manifold without them, the
    // blunt rule may fill tets held outside as well (the rule of before
    // 2026-12-20), from the cut's labels: two frames of the sensitivity
    // study's no-interpolation ablation need it.
    inside = cut_labels;
    cleaned.clear();
    after_repair.clear();
    repaired_after_repair = 0;
    edge_bad.clear();
    std::fill(vertex_bad.begin(), vertex_bad.end(), 0);
    std::fill(candidate.begin(), candidate.end(), 0);
    detected.clear();
    growth = TunnelGrowth::Simple;
    result.repaired_tets = result.tunnel_tets = result.tunnel_sink_tets = result.handle_cut_tets = 0;
    result.tunnel_fill_undone = false;
    result.tunnel_growth = TunnelGrowth::Simple;
    fill_held = true;
    result.repair_filled_held = true;
    label();
  }
  faces = boundary_faces(mesh, inside, pts);
  // Compact into a triangle mesh.
  std::unordered_map<int, int> remap;
  TriangleMesh& surface = result.surface;
  for (const auto& f : faces) {
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      const int v = f.v[static_cast<std::size_t>(k)];
      auto it = remap.find(v);
      if (it == remap.end()) {
        it = remap.emplace(v, static_cast<int>(surface.vertices.size())).first;
        surface.vertices.push_back(pts[static_cast<std::size_t>(v)]);
      }
      tri[static_cast<std::size_t>(k)] = it->second;
    }
    surface.triangles.push_back(tri);
  }
  if (surface.triangles.empty()) throw AlgorithmError("graph cut: no surface");
  result.extract_ms = ms_since(t3);
  return result;
}

}  // namespace rvbench::recon
