// Spike tips and the tips behind 3-cycles of edges, proposed for removal
// (low_angle_cleaner.h).
#include <CGAL/boost/graph/Euler_operations.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "low_angle_cleaner.h"
#include "rvbench/errors.h"

namespace rvbench::recon::low_angle {

void Cleaner::consider_spikes(F f, Op& best) const {
  if (!(p_.spike_angle_sum_deg > 0)) return;
  for (V w : corners(m_, f)) {
    const auto fan = removable_fan(w);
    if (!fan) continue;
    const Vector3d W = pos(m_, w);
    double sum = 0, old_min = 180;
    for (F g : fan->fan) {
      const auto c = corners(m_, g);
      for (std::size_t k = 0; k < 3; ++k)
        if (c[k] == w) {
          const Vector3d u = pos(m_, c[(k + 1) % 3]) - W, v = pos(m_, c[(k + 2) % 3]) - W;
          sum += std::acos(std::clamp(u.dot(v) / (u.norm() * v.norm()), -1.0, 1.0)) * kDeg;
        }
      old_min = std::min(old_min, face_min_angle(m_, g));
    }
    if (!(sum < p_.spike_angle_sum_deg)) continue;
    const Vector3d X = pos(m_, fan->x), A = pos(m_, fan->a), Y = pos(m_, fan->y);
    const auto n_new = normal(X, A, Y);
    if (!n_new) continue;
    if (std::abs((W - X).dot((A - X).cross(Y - X))) / 6 > p_.max_spike_volume_mm3) continue;
    const Vector3d around = area_normal(fan->beyond);
    if (!(around.norm() > 0) || angle_between_deg(*n_new, around) > 90) continue;
    const double score = min_angle_deg(X, A, Y);
    if (score > old_min && score > best.score)
      best = {Op::Spike, m_.halfedge(w), Vector3d::Zero(), score};
  }
}

void Cleaner::consider_excisions(F f, Op& best) const {
  if (p_.max_tip_faces < 3 || !(p_.max_spike_volume_mm3 > 0)) return;
  for (H e : CGAL::halfedges_around_face(m_.halfedge(f), m_)) {
    const V u = m_.source(e), v = m_.target(e);
    const V across_f = m_.target(m_.next(e)), across_o = m_.target(m_.next(m_.opposite(e)));
    for (V w : CGAL::vertices_around_target(m_.halfedge(u), m_)) {
      if (w == v || w == across_f || w == across_o || !CGAL::halfedge(w, v, m_).second) continue;
      // The tip on f's side, or on the other (whose new face then has
      // f's edge, for the collapse).
      consider_tip(f, {u, v, w}, best);
      consider_tip(m_.face(m_.opposite(e)), {u, v, w}, best);
    }
  }
}

void Cleaner::consider_tip(F start, const std::array<V, 3>& c, Op& best) const {
  auto on_cycle = [&](V a, V b) {
    int k = 0;
    for (V x : c) k += (x == a || x == b);
    return k == 2;
  };
  // Faces reachable from f without crossing a cycle edge: the tip.
  if (start == SurfaceMesh::null_face()) return;
  std::vector<F> tip{start};
  std::unordered_set<std::uint32_t> in_tip{start.idx()};
  for (std::size_t i = 0; i < tip.size(); ++i)
    for (H h : CGAL::halfedges_around_face(m_.halfedge(tip[i]), m_)) {
      if (on_cycle(m_.source(h), m_.target(h))) continue;
      const F g = m_.face(m_.opposite(h));
      if (g == SurfaceMesh::null_face()) return;
      if (in_tip.insert(g.idx()).second) {
        tip.push_back(g);
        if (static_cast<int>(tip.size()) > p_.max_tip_faces) return;
      }
    }
  if (2 * tip.size() >= m_.number_of_faces()) return;
  // A disc (V - E + F = 1) whose boundary is the cycle, each edge once.
  std::unordered_set<std::uint32_t> verts, edges;
  std::array<V, 3> oriented = c;
  int boundary = 0;
  for (F g : tip)
    for (H h : CGAL::halfedges_around_face(m_.halfedge(g), m_)) {
      verts.insert(m_.target(h).idx());
      edges.insert(m_.edge(h).idx());
      if (on_cycle(m_.source(h), m_.target(h)) && !in_tip.count(m_.face(m_.opposite(h)).idx())) {
        ++boundary;
        // The new face runs along the tip's halfedges: a -> b -> c.
        if (m_.source(h) == c[0])
          oriented = {c[0], m_.target(h), m_.target(h) == c[1] ? c[2] : c[1]};
      }
    }
  if (boundary != 3 || static_cast<long>(verts.size()) - static_cast<long>(edges.size()) +
                               static_cast<long>(tip.size()) !=
                           1)
    return;
  const Vector3d A = pos(m_, oriented[0]), B = pos(m_, oriented[1]), C = pos(m_, oriented[2]);
  // The volume between the tip and the new face (divergence theorem).
  double vol = 0, old_min = 180;
  std::vector<F> beyond;
  for (F g : tip) {
    const Tri t = face_points(m_, g);
    vol += (t[0] - A).dot((t[1] - A).cross(t[2] - A)) / 6;
    old_min = std::min(old_min, face_min_angle(m_, g));
    for (H h : CGAL::halfedges_around_face(m_.halfedge(g), m_))
      if (on_cycle(m_.source(h), m_.target(h)) && !in_tip.count(m_.face(m_.opposite(h)).idx()))
        beyond.push_back(m_.face(m_.opposite(h)));
  }
  if (std::abs(vol) > p_.max_spike_volume_mm3) return;
  // The new face stays: it may not turn against the faces beyond.
  const auto n_new = normal(A, B, C);
  const Vector3d around = area_normal(beyond);
  const double score = min_angle_deg(A, B, C);
  if (n_new && around.norm() > 0 && angle_between_deg(*n_new, around) <= 90 && score > old_min &&
      score > best.score) {
    best = {Op::Excise, H(), Vector3d::Zero(), score};
    best.faces = tip;
    best.cycle = oriented;
  }
  // The new face goes (collapsed): the faces that stay are checked instead.
  consider_tip_collapse(tip, in_tip, verts, oriented, old_min, best);
}

void Cleaner::consider_tip_collapse(const std::vector<F>& tip,
                                    const std::unordered_set<std::uint32_t>& in_tip,
                                    const std::unordered_set<std::uint32_t>& tip_verts,
                                    const std::array<V, 3>& c, double old_min, Op& best) const {
  int k = 0;
  double shortest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const double len = (pos(m_, c[static_cast<std::size_t>((i + 1) % 3)]) -
                        pos(m_, c[static_cast<std::size_t>(i)]))
                           .norm();
    if (len < shortest) {
      shortest = len;
      k = i;
    }
  }
  const V a = c[static_cast<std::size_t>(k)], b = c[static_cast<std::size_t>((k + 1) % 3)],
          w = c[static_cast<std::size_t>((k + 2) % 3)];
  auto interior = [&](V x) {
    return tip_verts.count(x.idx()) && x != c[0] && x != c[1] && x != c[2];
  };
  // The face outside the tip across a -> b: its third vertex x.
  const auto [ab, found] = CGAL::halfedge(a, b, m_);
  if (!found) return;
  const H outer = in_tip.count(m_.face(ab).idx()) ? m_.opposite(ab) : ab;
  if (in_tip.count(m_.face(outer).idx()) || m_.is_border(outer)) return;
  const F across = m_.face(outer);
  const V x = m_.target(m_.next(outer));
  // Link condition after the excision: a and b share exactly w and x.
  auto after = [&](V y) {
    std::vector<V> n;
    for (V z : CGAL::vertices_around_target(m_.halfedge(y), m_))
      if (!interior(z)) n.push_back(z);
    return n;
  };
  const auto na = after(a), nb = after(b);
  int common = 0;
  for (V y : na)
    if (std::find(nb.begin(), nb.end(), y) != nb.end()) {
      if (y != w && y != x) return;
      ++common;
    }
  if (common != 2) return;
  if (static_cast<int>(after(w).size()) <= 3 || m_.degree(x) <= 3) return;
  // The faces outside the tip around a and b that stay (with a, b moved).
  std::vector<F> ring;
  for (V y : {a, b})
    for (F g : CGAL::faces_around_target(m_.halfedge(y), m_))
      if (g != SurfaceMesh::null_face() && !in_tip.count(g.idx()) && g != across &&
          std::find(ring.begin(), ring.end(), g) == ring.end())
        ring.push_back(g);
  double before = old_min;
  for (F g : ring) before = std::min(before, face_min_angle(m_, g));
  before = std::min(before, face_min_angle(m_, across));
  std::vector<F> normal_ring = ring;
  normal_ring.push_back(across);
  const Vector3d ring_normal = area_normal(normal_ring);
  const Vector3d Pa = pos(m_, a), Pb = pos(m_, b);
  for (const Vector3d& P : {Pa, Pb, Vector3d(0.5 * (Pa + Pb))}) {
    if (std::abs((P - Pa).dot(ring_normal)) > p_.max_surface_offset_mm ||
        std::abs((P - Pb).dot(ring_normal)) > p_.max_surface_offset_mm)
      continue;
    const auto score = merged_score(ring, a, b, P, ring_normal);
    if (score && *score > before && *score > best.score) {
      best = {Op::ExciseCollapse, H(), P, *score};
      best.faces = tip;
      best.cycle = c;
      best.collapse = {a, b};
    }
  }
}

}  // namespace rvbench::recon::low_angle
