// Quality-driven local cleanup of low-angle triangles (see low_angle_cleanup.h).
#include "surface/low_angle_cleanup.h"

#include <CGAL/boost/graph/Euler_operations.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_set>

#include "cgal_surface_mesh.h"
#include "rvbench/errors.h"

namespace rvbench::recon {
using detail::SurfaceMesh;
using Eigen::Vector3d;
using V = SurfaceMesh::Vertex_index;
using H = SurfaceMesh::Halfedge_index;
using F = SurfaceMesh::Face_index;

namespace {
constexpr double kDeg = 180.0 / 3.14159265358979323846;

Vector3d pos(const SurfaceMesh& m, V v) {
  const auto& p = m.point(v);
  return {p.x(), p.y(), p.z()};
}

double min_angle_deg(const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  auto at = [](const Vector3d& p, const Vector3d& q, const Vector3d& r) {
    const Vector3d u = q - p, w = r - p;
    const double n = u.norm() * w.norm();
    if (!(n > 0)) return 0.0;
    return std::acos(std::clamp(u.dot(w) / n, -1.0, 1.0)) * kDeg;
  };
  return std::min({at(a, b, c), at(b, c, a), at(c, a, b)});
}

// Unit normal, or nullopt for a degenerate triangle.
std::optional<Vector3d> normal(const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  const Vector3d n = (b - a).cross(c - a);
  const double len = n.norm();
  const double scale =
      std::max({(b - a).squaredNorm(), (c - a).squaredNorm(), (c - b).squaredNorm()});
  if (!(len > 1e-12 * scale) || !(scale > 0)) return std::nullopt;
  return n / len;
}

double angle_between_deg(const Vector3d& n1, const Vector3d& n2) {
  return std::acos(std::clamp(n1.dot(n2), -1.0, 1.0)) * kDeg;
}

std::array<V, 3> corners(const SurfaceMesh& m, F f) {
  const H h = m.halfedge(f);
  return {m.source(h), m.target(h), m.target(m.next(h))};
}

double face_min_angle(const SurfaceMesh& m, F f) {
  const auto c = corners(m, f);
  return min_angle_deg(pos(m, c[0]), pos(m, c[1]), pos(m, c[2]));
}

std::optional<Vector3d> face_normal(const SurfaceMesh& m, F f) {
  const auto c = corners(m, f);
  return normal(pos(m, c[0]), pos(m, c[1]), pos(m, c[2]));
}

// Area-weighted vertex normal.
Vector3d vertex_normal(const SurfaceMesh& m, V v) {
  Vector3d n = Vector3d::Zero();
  for (F f : CGAL::faces_around_target(m.halfedge(v), m)) {
    if (f == SurfaceMesh::null_face()) continue;
    const auto c = corners(m, f);
    n += (pos(m, c[1]) - pos(m, c[0])).cross(pos(m, c[2]) - pos(m, c[0]));
  }
  const double len = n.norm();
  return len > 0 ? Vector3d(n / len) : n;
}

using Tri = std::array<Vector3d, 3>;

Tri face_points(const SurfaceMesh& m, F f) {
  const auto c = corners(m, f);
  return {pos(m, c[0]), pos(m, c[1]), pos(m, c[2])};
}

// Distance from x to the nearest of `tris` (mm).
double distance_to(const Vector3d& x, const std::vector<Tri>& tris) {
  using K = detail::Kernel;
  double d2 = std::numeric_limits<double>::infinity();
  for (const Tri& t : tris)
    d2 = std::min(d2,
                  CGAL::squared_distance(K::Point_3(x.x(), x.y(), x.z()),
                                         K::Triangle_3(K::Point_3(t[0].x(), t[0].y(), t[0].z()),
                                                       K::Point_3(t[1].x(), t[1].y(), t[1].z()),
                                                       K::Point_3(t[2].x(), t[2].y(), t[2].z()))));
  return std::sqrt(d2);
}

// A proposed operation and the smallest angle of the faces it leaves.
struct Op {
  enum Kind { None, Flip, Collapse, Remove, Move, Spike, Excise, ExciseCollapse } kind = None;
  H h;  // Flip: the edge; Collapse: the edge (source u, target v); Remove, Move: a halfedge into
        // the vertex
  Vector3d p;                   // Collapse: the merged vertex's position; Move: the new position
  double score = -1;            // smallest angle afterwards (degrees)
  std::vector<F> faces{};       // Excise: the tip's faces
  std::array<V, 3> cycle{};     // Excise: the new face, in the tip's orientation
  std::array<V, 2> collapse{};  // ExciseCollapse: the new face's edge collapsed to p
};

class Cleaner {
 public:
  Cleaner(SurfaceMesh& m, const LowAngleCleanupParams& p, bool push_caps)
      : m_(m), p_(p), push_caps_(push_caps) {}

  // The best operation on face f: the one whose faces afterwards have the
  // largest smallest angle, if that beats the faces it replaces.
  Op best_for(F f) const {
    Op best;
    consider_flip(f, best);
    consider_collapse(f, best);
    consider_removals(f, best);
    consider_moves(f, best);
    consider_spikes(f, best);
    consider_excisions(f, best);
    if (best.kind == Op::None && push_caps_) consider_cap_push(f, best);
    return best;
  }

  // Applies `op`; records the vertices whose faces changed.
  void apply(const Op& op, std::unordered_set<std::uint32_t>& touched, LowAngleCleanupResult& r) {
    if (op.kind == Op::Flip) {
      const H h = op.h, o = m_.opposite(op.h);
      for (V v : {m_.source(h), m_.target(h), m_.target(m_.next(h)), m_.target(m_.next(o))})
        touched.insert(v.idx());
      CGAL::Euler::flip_edge(h, m_);
      ++r.stats.flips;
    } else if (op.kind == Op::Collapse) {
      const V kept = CGAL::Euler::collapse_edge(m_.edge(op.h), m_);
      m_.point(kept) = detail::Kernel::Point_3(op.p.x(), op.p.y(), op.p.z());
      touched.insert(kept.idx());
      ++r.stats.collapses;
    } else if (op.kind == Op::Remove || op.kind == Op::Spike) {
      for (H g : CGAL::halfedges_around_target(op.h, m_)) touched.insert(m_.source(g).idx());
      CGAL::Euler::remove_center_vertex(op.h, m_);
      ++r.stats.vertex_removals;
      if (op.kind == Op::Spike) ++r.stats.spikes_removed;
    } else if (op.kind == Op::Excise || op.kind == Op::ExciseCollapse) {
      for (V v : op.cycle) touched.insert(v.idx());
      for (F g : op.faces) CGAL::Euler::remove_face(m_.halfedge(g), m_);
      const F added = CGAL::Euler::add_face(op.cycle, m_);
      if (added == SurfaceMesh::null_face())
        throw AlgorithmError("low-angle cleanup: a tip excision could not close its hole");
      ++r.stats.tips_excised;
      if (op.kind == Op::ExciseCollapse) {
        const auto [h, found] = CGAL::halfedge(op.collapse[0], op.collapse[1], m_);
        if (!found || !CGAL::Euler::does_satisfy_link_condition(m_.edge(h), m_))
          throw AlgorithmError(
              "low-angle cleanup: a tip excision left an edge that cannot collapse");
        const V kept = CGAL::Euler::collapse_edge(m_.edge(h), m_);
        m_.point(kept) = detail::Kernel::Point_3(op.p.x(), op.p.y(), op.p.z());
        touched.insert(kept.idx());
        ++r.stats.collapses;
      }
    } else if (op.kind == Op::Move) {
      const V w = m_.target(op.h);
      m_.point(w) = detail::Kernel::Point_3(op.p.x(), op.p.y(), op.p.z());
      touched.insert(w.idx());
      ++r.stats.moves;
    }
  }

 private:
  // The normal a face's replacement is held to: its own, unless the face is
  // itself below the minimum angle (a sliver's normal means little); then
  // `ring_normal`.
  std::optional<Vector3d> reference_normal(F g, const Vector3d& ring_normal) const {
    if (face_min_angle(m_, g) >= p_.min_angle_deg) return face_normal(m_, g);
    if (!(ring_normal.norm() > 0)) return std::nullopt;
    return ring_normal;
  }

  Vector3d area_normal(const std::vector<F>& faces) const {
    Vector3d n = Vector3d::Zero();
    for (F g : faces) {
      const Tri t = face_points(m_, g);
      n += (t[1] - t[0]).cross(t[2] - t[0]);
    }
    return n.norm() > 0 ? Vector3d(n.normalized()) : n;
  }

  // The faces of `ring` (but skip1 and skip2) with corners u and v moved to
  // P: their smallest angle, or nullopt when one turns its normal by more
  // than max_normal_change_deg against its reference normal.
  std::optional<double> merged_score(const std::vector<F>& ring, V u, V v, const Vector3d& P,
                                     const Vector3d& ring_normal,
                                     F skip1 = SurfaceMesh::null_face(),
                                     F skip2 = SurfaceMesh::null_face()) const {
    double score = 180;
    for (F g : ring) {
      if (g == skip1 || g == skip2) continue;
      const auto cs = corners(m_, g);
      std::array<Vector3d, 3> q;
      for (std::size_t k = 0; k < 3; ++k) q[k] = (cs[k] == u || cs[k] == v) ? P : pos(m_, cs[k]);
      const auto n_new = normal(q[0], q[1], q[2]);
      const auto n_old = reference_normal(g, ring_normal);
      if (!n_new || !n_old || angle_between_deg(*n_new, *n_old) > p_.max_normal_change_deg)
        return std::nullopt;
      score = std::min(score, min_angle_deg(q[0], q[1], q[2]));
    }
    return score;
  }

  // Flip the edge opposite f's largest angle.
  void consider_flip(F f, Op& best) const {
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

  // Collapse f's shortest edge to one of its ends or its midpoint.
  void consider_collapse(F f, Op& best) const {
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

  // A valence-3 vertex w that can be removed: its neighbours, its fan, and
  // the new face x -> a -> y.
  struct Fan3 {
    std::vector<V> nb;
    std::vector<F> fan;
    std::vector<F> beyond;  ///< the faces across the fan's outer edges
    V x, a, y;
  };
  std::optional<Fan3> removable_fan(V w) const {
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

  // Remove a valence-3 corner of f: its three faces become one.
  void consider_removals(F f, Op& best) const {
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

  // Remove a spike tip at a corner of f (see LowAngleCleanupParams::
  // spike_angle_sum_deg): the new face is held, not to the spike's faces,
  // whose normals point every way, but to the faces beyond its edges.
  void consider_spikes(F f, Op& best) const {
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

  // Excise a tip behind a 3-cycle through an edge of f (see
  // LowAngleCleanupParams::max_tip_faces): the tip's faces, a disc on
  // either side of the cycle, become the one face the cycle bounds. Held, like a
  // spike removal, to the volume it cuts off and to the faces beyond the
  // cycle's edges.
  void consider_excisions(F f, Op& best) const {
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

  void consider_tip(F start, const std::array<V, 3>& c, Op& best) const {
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

  // The new face of a tip excision is often a needle itself (the cycle has
  // the short edge that the link condition kept from collapsing): excise,
  // then collapse the new face's shortest edge, evaluated as one operation.
  void consider_tip_collapse(const std::vector<F>& tip,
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

  // The faces around w (none when w is on a border).
  std::vector<F> ring_of(V w) const {
    std::vector<F> ring;
    for (H g : CGAL::halfedges_around_target(m_.halfedge(w), m_)) {
      if (m_.is_border(g)) return {};
      ring.push_back(m_.face(g));
    }
    return ring;
  }

  // Vertex w of `ring` (its faces) moved to P, the rules of a move: within
  // max_surface_offset_mm of the faces it leaves, no face turned by more
  // than max_normal_change_deg; taken when the smallest angle afterwards
  // beats the ring's and the best so far.
  void consider_move_to(V w, const std::vector<F>& ring, const Vector3d& ring_normal,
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

  double ring_min_angle(const std::vector<F>& ring) const {
    double old_min = 180;
    for (F g : ring) old_min = std::min(old_min, face_min_angle(m_, g));
    return old_min;
  }

  // Move a corner of f within its tangent plane toward the centroid of its
  // neighbours (the full step and half of it), staying within
  // max_surface_offset_mm of the faces around it.
  void consider_moves(F f, Op& best) const {
    for (V w : corners(m_, f)) {
      const std::vector<F> ring = ring_of(w);
      if (ring.empty()) return;
      if (ring.size() < 3) continue;
      Vector3d centroid = Vector3d::Zero();
      for (H g : CGAL::halfedges_around_target(m_.halfedge(w), m_))
        centroid += pos(m_, m_.source(g));
      centroid /= static_cast<double>(ring.size());
      const Vector3d W = pos(m_, w), n = vertex_normal(m_, w);
      const Vector3d step = (centroid - W) - (centroid - W).dot(n) * n;
      const Vector3d ring_normal = area_normal(ring);
      const double old_min = ring_min_angle(ring);
      for (double t : {1.0, 0.5})
        consider_move_to(w, ring, ring_normal, old_min, W + t * step, best);
    }
  }

  // Where nothing else applies, a cap (a corner above 90 degrees) whose
  // corner sits on a sharp ridge: its faces across the ridge turn any
  // flip, collapse or removal by more than the normal limit, and the
  // centroid of its neighbours lies across the ridge, so the tangential
  // move leaves the cap as it is. Push the corner straight away from the
  // opposite edge, within the cap's own plane, by a quarter, half, one
  // and two times its height over that edge: the cap's two small angles
  // grow, the ridge stays where it is, and the move's rules hold (a
  // sensitivity-study frame, crescent with 3 mm breath-hold shifts, kept
  // a 9.5 degree cap, 159.7 degrees at the corner, on a fold of 159 degrees).
  void consider_cap_push(F f, Op& best) const {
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

  SurfaceMesh& m_;
  const LowAngleCleanupParams& p_;
  bool push_caps_;  // consider_cap_push where nothing else applies (the last run)
};

int count_below(const TriangleMesh& mesh, double deg) {
  int n = 0;
  for (const auto& t : mesh.triangles)
    n += min_angle_deg(mesh.vertices[static_cast<std::size_t>(t[0])],
                       mesh.vertices[static_cast<std::size_t>(t[1])],
                       mesh.vertices[static_cast<std::size_t>(t[2])]) < deg;
  return n;
}
}  // namespace

namespace {
// One run of the edits with p's limits (parameters checked).
LowAngleCleanupResult cleanup_once(const TriangleMesh& mesh, const MeshValidity& input_validity,
                                   const LowAngleCleanupParams& p, bool push_caps = false) {
  LowAngleCleanupResult r;
  r.mesh = mesh;
  r.validity = input_validity;
  r.stats.below_before = r.stats.below_after = count_below(mesh, p.min_angle_deg);
  if (r.stats.below_before == 0 || p.max_passes == 0) return r;

  // Points near which an earlier attempt's edits made faces intersect:
  // faces with a corner within keep_out_mm of one are left alone.
  std::vector<Vector3d> keep_out;
  constexpr double keep_out_mm = 3.0;
  for (int attempt = 0; attempt < 3; ++attempt) {
    SurfaceMesh m = detail::to_surface_mesh(mesh, "low-angle cleanup");
    Cleaner cleaner(m, p, push_caps);
    LowAngleCleanupResult tr;
    std::unordered_set<std::uint32_t> touched;
    auto kept_out = [&](F f) {
      for (V v : corners(m, f))
        for (const Vector3d& q : keep_out)
          if ((pos(m, v) - q).norm() <= keep_out_mm) return true;
      return false;
    };
    for (int pass = 0; pass < p.max_passes; ++pass) {
      std::vector<F> low;
      for (F f : m.faces())
        if (face_min_angle(m, f) < p.min_angle_deg && !kept_out(f)) low.push_back(f);
      bool any = false;
      for (F f : low) {
        if (m.is_removed(f) || face_min_angle(m, f) >= p.min_angle_deg) continue;
        const Op op = cleaner.best_for(f);
        if (op.kind == Op::None) continue;
        cleaner.apply(op, touched, tr);
        any = true;
      }
      if (!any) break;
    }
    if (tr.stats.flips + tr.stats.collapses + tr.stats.vertex_removals + tr.stats.moves +
            tr.stats.tips_excised ==
        0)
      return r;
    std::vector<int> changed;
    int index = 0;
    TriangleMesh out = detail::from_surface_mesh(m, [&](F f) {
      for (V v : corners(m, f))
        if (touched.count(v.idx())) {
          changed.push_back(index);
          break;
        }
      ++index;
    });
    std::vector<std::pair<int, int>> pairs;
    const MeshValidity v = check_validity_after_edit(out, changed, &pairs);
    if (v.valid() && v.genus == input_validity.genus && v.components == input_validity.components) {
      tr.mesh = std::move(out);
      tr.validity = v;
      tr.stats.below_before = r.stats.below_before;
      tr.stats.below_after = count_below(tr.mesh, p.min_angle_deg);
      tr.stats.attempts = attempt + 1;
      return tr;
    }
    // Only intersections are local; anything else (which local edits with
    // the link condition should not produce) ends the attempts.
    if (pairs.empty() ||
        !(v.closed() && v.manifold() && v.oriented() && v.outward && v.degenerate_faces == 0))
      break;
    for (const auto& [f, g] : pairs)
      for (int face : {f, g})
        for (int c : out.triangles[static_cast<std::size_t>(face)])
          keep_out.push_back(out.vertices[static_cast<std::size_t>(c)]);
  }
  r.stats.reverted = true;
  return r;
}
}  // namespace

LowAngleCleanupResult improve_low_angle_triangles(const TriangleMesh& mesh,
                                                  const MeshValidity& input_validity,
                                                  const LowAngleCleanupParams& p) {
  validate(p);
  if (!input_validity.valid())
    throw InvalidInputError("low-angle cleanup: the input mesh is not valid (" +
                            input_validity.summary() + ")");
  LowAngleCleanupResult r = cleanup_once(mesh, input_validity, p);
  // What a run left, once more from its result with wider limits: the
  // normal limit step by step, then also the spike volume, then also the
  // surface offset; last, with the widest limits, caps may be pushed open
  // (consider_cap_push). Each is kept only when it leaves fewer; a limit
  // that is not wider than the one before adds no run.
  std::vector<std::pair<LowAngleCleanupParams, bool>> wider;
  LowAngleCleanupParams q = p;
  for (double n : p.retry_normal_change_deg)
    if (n > q.max_normal_change_deg) {
      q.max_normal_change_deg = n;
      wider.emplace_back(q, false);
    }
  if (p.retry_spike_volume_mm3 > q.max_spike_volume_mm3) {
    q.max_spike_volume_mm3 = p.retry_spike_volume_mm3;
    wider.emplace_back(q, false);
  }
  if (p.retry_surface_offset_mm > q.max_surface_offset_mm) {
    q.max_surface_offset_mm = p.retry_surface_offset_mm;
    wider.emplace_back(q, false);
  }
  if (p.cap_push_retry) wider.emplace_back(q, true);
  for (const auto& [limits, push_caps] : wider) {
    if (r.stats.below_after == 0 || p.max_passes == 0) break;
    LowAngleCleanupResult next = cleanup_once(r.mesh, r.validity, limits, push_caps);
    if (next.stats.reverted || next.stats.below_after >= r.stats.below_after) continue;
    next.stats.below_before = r.stats.below_before;
    next.stats.flips += r.stats.flips;
    next.stats.collapses += r.stats.collapses;
    next.stats.vertex_removals += r.stats.vertex_removals;
    next.stats.moves += r.stats.moves;
    next.stats.spikes_removed += r.stats.spikes_removed;
    next.stats.tips_excised += r.stats.tips_excised;
    next.stats.attempts += r.stats.attempts;
    next.stats.reverted = r.stats.reverted;
    next.stats.retries_kept = r.stats.retries_kept + 1;
    r = std::move(next);
  }
  return r;
}

}  // namespace rvbench::recon
