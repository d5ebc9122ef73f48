// Flips, collapses, valence-3 removals, tangential moves and cap pushes
// proposed for a low-angle face (low_angle_cleaner.h).
#include <CGAL/boost/graph/Euler_operations.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "low_angle_cleaner.h"
#include "rvbench/errors.h"

namespace rvbench::recon::low_angle {

void Cleaner::consider_flip(F f, Op& best) const {
  H h = m_.halfedge(f), pick = h;
  double largest = -1;
  for (int k = 0; k < 3; ++k, h = m_.next(h)) {
    // The angle at the corner opposite h.
    const Vector3d c = pos(m_, m_.target(m_.next(h))), a = pos(m_, m_.source(h)),
                   b = pos(m_, m_.target(h));
    const Vector3d u = a - c, w = b - c;
    const double ang = std::acos(std::clamp(u.dot(w) / (u.norm() * w.norm()), -1.0, 1.0));
    if (ang > largest) {
      largest = ang;
      pick = h;
    }
  }
  const H o = m_.opposite(pick);
  if (m_.is_border(o)) return;
  const V s = m_.source(pick), t = m_.target(pick), c = m_.target(m_.next(pick)),
          d = m_.target(m_.next(o));
  if (c == d || CGAL::halfedge(c, d, m_).second) return;
  if (m_.degree(s) <= 3 || m_.degree(t) <= 3) return;
  const Vector3d S = pos(m_, s), T = pos(m_, t), C = pos(m_, c), D = pos(m_, d);
  const double old_min = std::min(min_angle_deg(S, T, C), min_angle_deg(T, S, D));
  const auto n1 = normal(S, D, C), n2 = normal(D, T, C);
  if (!n1 || !n2) return;
  // The pair's area-weighted normal: a cap's own normal means little.
  const Vector3d area = (T - S).cross(C - S) + (S - T).cross(D - T);
  if (!(area.norm() > 0)) return;
  const Vector3d n_old = area.normalized();
  for (const Vector3d& n : {*n1, *n2})
    if (angle_between_deg(n, n_old) > p_.max_normal_change_deg) return;
  // The old and new pairs bound the tetrahedron S T C D; they are farthest
  // apart at the middle of the new and of the old edge.
  if (distance_to(0.5 * (C + D), {Tri{S, T, C}, Tri{T, S, D}}) > p_.max_surface_offset_mm ||
      distance_to(0.5 * (S + T), {Tri{S, D, C}, Tri{D, T, C}}) > p_.max_surface_offset_mm)
    return;
  const double score = std::min(min_angle_deg(S, D, C), min_angle_deg(D, T, C));
  if (score > old_min && score > best.score) best = {Op::Flip, pick, Vector3d::Zero(), score};
}

void Cleaner::consider_collapse(F f, Op& best) const {
  H h = m_.halfedge(f), pick = h;
  double shortest = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k, h = m_.next(h)) {
    const double len = (pos(m_, m_.target(h)) - pos(m_, m_.source(h))).norm();
    if (len < shortest) {
      shortest = len;
      pick = h;
    }
  }
  const H o = m_.opposite(pick);
  if (m_.is_border(o) || m_.is_border(pick)) return;
  if (!CGAL::Euler::does_satisfy_link_condition(m_.edge(pick), m_)) return;
  const V u = m_.source(pick), v = m_.target(pick);
  const V c = m_.target(m_.next(pick)), d = m_.target(m_.next(o));
  if (m_.degree(c) <= 3 || m_.degree(d) <= 3) return;
  // The faces around u and v; the two on the edge disappear.
  std::vector<F> ring;
  for (V x : {u, v})
    for (F g : CGAL::faces_around_target(m_.halfedge(x), m_))
      if (g != SurfaceMesh::null_face() && std::find(ring.begin(), ring.end(), g) == ring.end())
        ring.push_back(g);
  const double old_min = ring_min_angle(ring);
  const Vector3d U = pos(m_, u), Vv = pos(m_, v);
  const Vector3d nu = vertex_normal(m_, u), nv = vertex_normal(m_, v);
  const Vector3d ring_normal = area_normal(ring);
  for (const Vector3d& P : {U, Vv, Vector3d(0.5 * (U + Vv))}) {
    if (std::abs((P - U).dot(nu)) > p_.max_surface_offset_mm ||
        std::abs((P - Vv).dot(nv)) > p_.max_surface_offset_mm)
      continue;
    const auto score = merged_score(ring, u, v, P, ring_normal, m_.face(pick), m_.face(o));
    if (score && *score > old_min && *score > best.score) best = {Op::Collapse, pick, P, *score};
  }
}

std::optional<Cleaner::Fan3> Cleaner::removable_fan(V w) const {
  if (m_.degree(w) != 3) return std::nullopt;
  Fan3 r;
  for (H g : CGAL::halfedges_around_target(m_.halfedge(w), m_)) {
    if (m_.is_border(g)) return std::nullopt;
    r.nb.push_back(m_.source(g));
    r.fan.push_back(m_.face(g));
  }
  if (r.nb.size() != 3) return std::nullopt;
  for (V x : r.nb)
    if (m_.degree(x) <= 3) return std::nullopt;
  // The new face's boundary: the edges opposite w, x -> a for each
  // face a -> w -> x; start with the first.
  const H g0 = m_.halfedge(w);  // a -> w
  r.a = m_.source(g0);
  r.x = m_.target(m_.next(g0));
  r.y = r.a;
  for (V q : r.nb)
    if (q != r.a && q != r.x) r.y = q;
  // The faces beyond the fan's outer edges; none may have all three
  // neighbours (the new face would exist already: the fan and it would
  // close a tetrahedron).
  for (F g : r.fan)
    for (H h : CGAL::halfedges_around_face(m_.halfedge(g), m_)) {
      if (m_.source(h) == w || m_.target(h) == w) continue;
      const H o = m_.opposite(h);
      if (m_.is_border(o)) return std::nullopt;
      const V third = m_.target(m_.next(o));
      if (third == r.x || third == r.a || third == r.y) return std::nullopt;
      r.beyond.push_back(m_.face(o));
    }
  return r;
}

void Cleaner::consider_removals(F f, Op& best) const {
  for (V w : corners(m_, f)) {
    const auto fan = removable_fan(w);
    if (!fan) continue;
    const Vector3d X = pos(m_, fan->x), A = pos(m_, fan->a), Y = pos(m_, fan->y), W = pos(m_, w);
    const auto n_new = normal(X, A, Y);
    if (!n_new) continue;
    if (std::abs((W - X).dot(*n_new)) > p_.max_surface_offset_mm) continue;
    double old_min = 180;
    bool ok = true;
    const Vector3d fan_normal = area_normal(fan->fan);
    for (F g : fan->fan) {
      old_min = std::min(old_min, face_min_angle(m_, g));
      const auto n_old = reference_normal(g, fan_normal);
      if (!n_old || angle_between_deg(*n_new, *n_old) > p_.max_normal_change_deg) ok = false;
    }
    const double score = min_angle_deg(X, A, Y);
    if (ok && score > old_min && score > best.score)
      best = {Op::Remove, m_.halfedge(w), Vector3d::Zero(), score};
  }
}

std::vector<F> Cleaner::ring_of(V w) const {
  std::vector<F> ring;
  for (H g : CGAL::halfedges_around_target(m_.halfedge(w), m_)) {
    if (m_.is_border(g)) return {};
    ring.push_back(m_.face(g));
  }
  return ring;
}

void Cleaner::consider_move_to(V w, const std::vector<F>& ring, const Vector3d& ring_normal,
                               double old_min, const Vector3d& P, Op& best) const {
  // Distance from P to the faces it leaves: how far the surface moves.
  std::vector<Tri> old;
  for (F g : ring) old.push_back(face_points(m_, g));
  if (distance_to(P, old) > p_.max_surface_offset_mm) return;
  double score = 180;
  for (F g : ring) {
    auto cs = corners(m_, g);
    std::array<Vector3d, 3> q;
    for (int j = 0; j < 3; ++j)
      q[static_cast<std::size_t>(j)] =
          cs[static_cast<std::size_t>(j)] == w ? P : pos(m_, cs[static_cast<std::size_t>(j)]);
    const auto n_new = normal(q[0], q[1], q[2]), n_old = reference_normal(g, ring_normal);
    if (!n_new || !n_old || angle_between_deg(*n_new, *n_old) > p_.max_normal_change_deg) return;
    score = std::min(score, min_angle_deg(q[0], q[1], q[2]));
  }
  if (score > old_min && score > best.score) best = {Op::Move, m_.halfedge(w), P, score};
}

double Cleaner::ring_min_angle(const std::vector<F>& ring) const {
  double old_min = 180;
  for (F g : ring) old_min = std::min(old_min, face_min_angle(m_, g));
  return old_min;
}

void Cleaner::consider_moves(F f, Op& best) const {
  for (V w : corners(m_, f)) {
    const std::vector<F> ring = ring_of(w);
    if (ring.empty()) return;
    if (ring.size() < 3) continue;
    Vector3d centroid = Vector3d::Zero();
    for (H g : CGAL::halfedges_around_target(m_.halfedge(w), m_)) centroid += pos(m_, m_.source(g));
    centroid /= static_cast<double>(ring.size());
    const Vector3d W = pos(m_, w), n = vertex_normal(m_, w);
    const Vector3d step = (centroid - W) - (centroid - W).dot(n) * n;
    const Vector3d ring_normal = area_normal(ring);
    const double old_min = ring_min_angle(ring);
    for (double t : {1.0, 0.5}) consider_move_to(w, ring, ring_normal, old_min, W + t * step, best);
  }
}

void Cleaner::consider_cap_push(F f, Op& best) const {
  const auto c = corners(m_, f);
  for (std::size_t k = 0; k < 3; ++k) {
    const V w = c[k];
    const Vector3d W = pos(m_, w), A = pos(m_, c[(k + 1) % 3]), B = pos(m_, c[(k + 2) % 3]);
    if ((A - W).dot(B - W) >= 0) continue;  // not the obtuse corner
    const Vector3d e = B - A;
    if (!(e.squaredNorm() > 0)) return;
    const Vector3d foot = A + ((W - A).dot(e) / e.squaredNorm()) * e;
    const double h = (W - foot).norm();
    if (!(h > 0)) return;
    const std::vector<F> ring = ring_of(w);
    if (ring.size() < 3) return;
    const Vector3d d = (W - foot) / h, ring_normal = area_normal(ring);
    const double old_min = ring_min_angle(ring);
    for (double t : {0.25, 0.5, 1.0, 2.0})
      consider_move_to(w, ring, ring_normal, old_min, W + t * h * d, best);
    return;
  }
}

}  // namespace rvbench::recon::low_angle
