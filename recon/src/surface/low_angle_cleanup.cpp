// Quality-driven local cleanup of low-angle triangles (see low_angle_cleanup.h).
#include "surface/low_angle_cleanup.h"

#include <CGAL/boost/graph/Euler_operations.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_set>

#include "cgal_surface_mesh.h"
#include "low_angle_cleaner.h"
#include "rvbench/errors.h"

namespace rvbench::recon {
namespace low_angle {

Op Cleaner::best_for(F f) const {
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

void Cleaner::apply(const Op& op, std::unordered_set<std::uint32_t>& touched,
                    LowAngleCleanupResult& r) {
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
        throw AlgorithmError("low-angle cleanup: a tip excision left an edge that cannot collapse");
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

std::optional<Vector3d> Cleaner::reference_normal(F g, const Vector3d& ring_normal) const {
  if (face_min_angle(m_, g) >= p_.min_angle_deg) return face_normal(m_, g);
  if (!(ring_normal.norm() > 0)) return std::nullopt;
  return ring_normal;
}

Vector3d Cleaner::area_normal(const std::vector<F>& faces) const {
  Vector3d n = Vector3d::Zero();
  for (F g : faces) {
    const Tri t = face_points(m_, g);
    n += (t[1] - t[0]).cross(t[2] - t[0]);
  }
  return n.norm() > 0 ? Vector3d(n.normalized()) : n;
}

std::optional<double> Cleaner::merged_score(const std::vector<F>& ring, V u, V v, const Vector3d& P,
                                            const Vector3d& ring_normal, F skip1, F skip2) const {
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

int count_below(const TriangleMesh& mesh, double deg) {
  int n = 0;
  for (const auto& t : mesh.triangles)
    n += min_angle_deg(mesh.vertices[static_cast<std::size_t>(t[0])],
                       mesh.vertices[static_cast<std::size_t>(t[1])],
                       mesh.vertices[static_cast<std::size_t>(t[2])]) < deg;
  return n;
}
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

}  // namespace low_angle

LowAngleCleanupResult improve_low_angle_triangles(const TriangleMesh& mesh,
                                                  const MeshValidity& input_validity,
                                                  const LowAngleCleanupParams& p) {
  validate(p);
  if (!input_validity.valid())
    throw InvalidInputError("low-angle cleanup: the input mesh is not valid (" +
                            input_validity.summary() + ")");
  LowAngleCleanupResult r = low_angle::cleanup_once(mesh, input_validity, p);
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
    LowAngleCleanupResult next = low_angle::cleanup_once(r.mesh, r.validity, limits, push_caps);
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
