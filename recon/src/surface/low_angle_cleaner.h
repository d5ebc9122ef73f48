#pragma once
// The low-angle clean-up's edits (surface/low_angle_cleanup.h) on a CGAL
// Surface_mesh: geometry helpers, the proposed operation and the Cleaner
// that proposes and applies them, its members defined by subject:
// low_angle_cleanup.cpp (choosing and applying, the runs),
// low_angle_edits.cpp (flips, collapses, valence-3 removals, moves, cap
// pushes) and low_angle_tips.cpp (spikes and tips behind 3-cycles).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <unordered_set>
#include <vector>

#include "cgal_surface_mesh.h"
#include "surface/low_angle_cleanup.h"

namespace rvbench::recon::low_angle {
using detail::SurfaceMesh;
using Eigen::Vector3d;
using V = SurfaceMesh::Vertex_index;
using H = SurfaceMesh::Halfedge_index;
using F = SurfaceMesh::Face_index;

constexpr double kDeg = 180.0 / 3.14159265358979323846;

inline Vector3d pos(const SurfaceMesh& m, V v) {
  const auto& p = m.point(v);
  return {p.x(), p.y(), p.z()};
}

inline double min_angle_deg(const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  auto at = [](const Vector3d& p, const Vector3d& q, const Vector3d& r) {
    const Vector3d u = q - p, w = r - p;
    const double n = u.norm() * w.norm();
    if (!(n > 0)) return 0.0;
    return std::acos(std::clamp(u.dot(w) / n, -1.0, 1.0)) * kDeg;
  };
  return std::min({at(a, b, c), at(b, c, a), at(c, a, b)});
}

// Unit normal, or nullopt for a degenerate triangle.
inline std::optional<Vector3d> normal(const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  const Vector3d n = (b - a).cross(c - a);
  const double len = n.norm();
  const double scale =
      std::max({(b - a).squaredNorm(), (c - a).squaredNorm(), (c - b).squaredNorm()});
  if (!(len > 1e-12 * scale) || !(scale > 0)) return std::nullopt;
  return n / len;
}

inline double angle_between_deg(const Vector3d& n1, const Vector3d& n2) {
  return std::acos(std::clamp(n1.dot(n2), -1.0, 1.0)) * kDeg;
}

inline std::array<V, 3> corners(const SurfaceMesh& m, F f) {
  const H h = m.halfedge(f);
  return {m.source(h), m.target(h), m.target(m.next(h))};
}

inline double face_min_angle(const SurfaceMesh& m, F f) {
  const auto c = corners(m, f);
  return min_angle_deg(pos(m, c[0]), pos(m, c[1]), pos(m, c[2]));
}

inline std::optional<Vector3d> face_normal(const SurfaceMesh& m, F f) {
  const auto c = corners(m, f);
  return normal(pos(m, c[0]), pos(m, c[1]), pos(m, c[2]));
}

// Area-weighted vertex normal.
inline Vector3d vertex_normal(const SurfaceMesh& m, V v) {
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

inline Tri face_points(const SurfaceMesh& m, F f) {
  const auto c = corners(m, f);
  return {pos(m, c[0]), pos(m, c[1]), pos(m, c[2])};
}

// Distance from x to the nearest of `tris` (mm).
inline double distance_to(const Vector3d& x, const std::vector<Tri>& tris) {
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
  Op best_for(F f) const;

  // Applies `op`; records the vertices whose faces changed.
  void apply(const Op& op, std::unordered_set<std::uint32_t>& touched, LowAngleCleanupResult& r);

 private:
  // The normal a face's replacement is held to: its own, unless the face is
  // itself below the minimum angle (a sliver's normal means little); then
  // `ring_normal`.
  std::optional<Vector3d> reference_normal(F g, const Vector3d& ring_normal) const;

  Vector3d area_normal(const std::vector<F>& faces) const;

  // The faces of `ring` (but skip1 and skip2) with corners u and v moved to
  // P: their smallest angle, or nullopt when one turns its normal by more
  // than max_normal_change_deg against its reference normal.
  std::optional<double> merged_score(const std::vector<F>& ring, V u, V v, const Vector3d& P,
                                     const Vector3d& ring_normal,
                                     F skip1 = SurfaceMesh::null_face(),
                                     F skip2 = SurfaceMesh::null_face()) const;

  // Flip the edge opposite f's largest angle.
  void consider_flip(F f, Op& best) const;

  // Collapse f's shortest edge to one of its ends or its midpoint.
  void consider_collapse(F f, Op& best) const;

  // A valence-3 vertex w that can be removed: its neighbours, its fan, and
  // the new face x -> a -> y.
  struct Fan3 {
    std::vector<V> nb;
    std::vector<F> fan;
    std::vector<F> beyond;  ///< the faces across the fan's outer edges
    V x, a, y;
  };
  std::optional<Fan3> removable_fan(V w) const;

  // Remove a valence-3 corner of f: its three faces become one.
  void consider_removals(F f, Op& best) const;

  // Remove a spike tip at a corner of f (see LowAngleCleanupParams::
  // spike_angle_sum_deg): the new face is held, not to the spike's faces,
  // whose normals point every way, but to the faces beyond its edges.
  void consider_spikes(F f, Op& best) const;

  // Excise a tip behind a 3-cycle through an edge of f (see
  // LowAngleCleanupParams::max_tip_faces): the tip's faces, a disc on
  // either side of the cycle, become the one face the cycle bounds. Held, like a
  // spike removal, to the volume it cuts off and to the faces beyond the
  // cycle's edges.
  void consider_excisions(F f, Op& best) const;

  void consider_tip(F start, const std::array<V, 3>& c, Op& best) const;

  // The new face of a tip excision is often a needle itself (the cycle has
  // the short edge that the link condition kept from collapsing): excise,
  // then collapse the new face's shortest edge, evaluated as one operation.
  void consider_tip_collapse(const std::vector<F>& tip,
                             const std::unordered_set<std::uint32_t>& in_tip,
                             const std::unordered_set<std::uint32_t>& tip_verts,
                             const std::array<V, 3>& c, double old_min, Op& best) const;

  // The faces around w (none when w is on a border).
  std::vector<F> ring_of(V w) const;

  // Vertex w of `ring` (its faces) moved to P, the rules of a move: within
  // max_surface_offset_mm of the faces it leaves, no face turned by more
  // than max_normal_change_deg; taken when the smallest angle afterwards
  // beats the ring's and the best so far.
  void consider_move_to(V w, const std::vector<F>& ring, const Vector3d& ring_normal,
                        double old_min, const Vector3d& P, Op& best) const;

  double ring_min_angle(const std::vector<F>& ring) const;

  // Move a corner of f within its tangent plane toward the centroid of its
  // neighbours (the full step and half of it), staying within
  // max_surface_offset_mm of the faces around it.
  void consider_moves(F f, Op& best) const;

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
  void consider_cap_push(F f, Op& best) const;

  SurfaceMesh& m_;
  const LowAngleCleanupParams& p_;
  bool push_caps_;  // consider_cap_push where nothing else applies (the last run)
};

}  // namespace rvbench::recon::low_angle
