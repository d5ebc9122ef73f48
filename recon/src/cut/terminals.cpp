#include "cut/terminals.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "boundary.h"
#include "rvbench/polygon.h"

namespace rvbench::recon {
using detail::kFace;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

std::vector<std::vector<PolygonClassifier>> prepare(const std::vector<ConstraintPlane>& planes,
                                                    double margin) {
  std::vector<std::vector<PolygonClassifier>> out(planes.size());
  for (std::size_t i = 0; i < planes.size(); ++i)
    for (const auto& poly : planes[i].contours) out[i].emplace_back(poly, margin);
  return out;
}

// One pass over the tets; the plane tests share the planes' sorted positions
// and their contours prepared for point classification.
class TerminalAssigner {
 public:
  TerminalAssigner(const DensePointSet& ps, const CutDomain& domain, const TetMesh& mesh,
                   const GraphCutParams& params)
      : ps_(ps), pts_(domain.points), plane_(domain.plane), mesh_(mesh), params_(params) {
    // Sorted plane positions: an end plane is only constrained on its inner side.
    for (const auto& p : ps.planes) {
      first_pos_ = std::min(first_pos_, p.position_mm);
      last_pos_ = std::max(last_pos_, p.position_mm);
    }
    order_.resize(ps.planes.size());
    std::iota(order_.begin(), order_.end(), 0);
    std::sort(order_.begin(), order_.end(), [&](int a, int b) {
      return ps.planes[static_cast<std::size_t>(a)].position_mm <
             ps.planes[static_cast<std::size_t>(b)].position_mm;
    });
    for (int i : order_) {
      const ConstraintPlane& plane = ps.planes[static_cast<std::size_t>(i)];
      positions_.push_back(plane.position_mm);
      if (plane.measured) measured_.push_back(plane.position_mm);
    }
    on_plane_ = prepare(ps.planes, 0.0);
    between_ = prepare(ps.planes, params.between_plane_margin_mm);
    for (const auto& sec : ps.long_axis) {
      lax_.emplace_back();
      for (const auto& poly : sec.regions)
        lax_.back().emplace_back(poly, params.between_plane_margin_mm);
    }
  }

  Terminals run() {
    const std::size_t T = mesh_.tets.size();
    Terminals r;
    r.fixed.assign(T, 0);
    r.held_by_measured.assign(T, -1);
    r.box_tet.assign(T, 0);
    r.six_volume.resize(T);
    for (std::size_t t = 0; t < T; ++t) {
      const auto& q = mesh_.tets[t];
      const Vector3d& a = pts_[static_cast<std::size_t>(q[0])];
      r.six_volume[t] = std::abs((pts_[static_cast<std::size_t>(q[1])] - a)
                                     .dot((pts_[static_cast<std::size_t>(q[2])] - a)
                                              .cross(pts_[static_cast<std::size_t>(q[3])] - a)));
    }
    for (std::size_t t = 0; t < T; ++t) {
      bool box = false;
      for (int v : mesh_.tets[t])
        box = box || plane_[static_cast<std::size_t>(v)] == kBoxPointPlane;
      if (box) {
        r.box_tet[t] = 1;
        r.fixed[t] = -1;
        continue;
      }
      if (params_.dome_inside && inside_dome(t)) {
        r.fixed[t] = 1;
        continue;
      }
      constrain_by_face(t, r);
      if (r.fixed[t] == 0 && order_.size() >= 2) constrain_by_votes(t, r);
      if (!lax_.empty()) combine_long_axis(t, r);
    }
    if (params_.apex_axis_inside && ps_.has_apex) constrain_apex_axis(r.fixed);
    return r;
  }

 private:
  double position(const Vector3d& x) const { return ps_.normal.dot(x - ps_.origin); }
  Vector2d in_plane(const Vector3d& x) const {
    const Vector3d d = x - ps_.origin;
    return {d.dot(ps_.u), d.dot(ps_.v)};
  }
  const Vector3d& corner(std::size_t t, int k) const {
    return pts_[static_cast<std::size_t>(mesh_.tets[t][static_cast<std::size_t>(k)])];
  }

  // A face lying in a constraint plane, on the side toward another one.
  void constrain_by_face(std::size_t t, Terminals& r) const {
    const auto& tet = mesh_.tets[t];
    for (int j = 0; j < 4 && r.fixed[t] == 0; ++j) {
      const int a = tet[kFace[j][0]], b = tet[kFace[j][1]], c = tet[kFace[j][2]];
      const int pa = plane_[static_cast<std::size_t>(a)];
      if (pa < 0 || pa != plane_[static_cast<std::size_t>(b)] ||
          pa != plane_[static_cast<std::size_t>(c)])
        continue;
      const ConstraintPlane& cp = ps_.planes[static_cast<std::size_t>(pa)];
      const double side = position(corner(t, j)) - cp.position_mm;
      const bool toward = (side > 0 && cp.position_mm < last_pos_ - 1e-9) ||
                          (side < 0 && cp.position_mm > first_pos_ + 1e-9);
      if (!toward) continue;
      const Vector3d centroid =
          (pts_[static_cast<std::size_t>(a)] + pts_[static_cast<std::size_t>(b)] +
           pts_[static_cast<std::size_t>(c)]) /
          3.0;
      const Vector2d w = in_plane(centroid);
      bool in = false;
      const auto& contours = on_plane_[static_cast<std::size_t>(pa)];
      for (std::size_t k = 0; k < contours.size() && !in; ++k)
        if (contours[k].classify(w) > 0) {
          in = true;
          if (cp.measured) r.held_by_measured[t] = measured_contour_id(pa, k);
        }
      r.fixed[t] = in ? 1 : -1;
    }
  }

  // Planes that cut the tet: the centroid of the cross-section, tested
  // against that plane's contours. A tet lying between two consecutive
  // planes (touching both) is tested with its centroid on both. Votes
  // closer than the margin to a contour abstain; conflicting votes leave
  // the tet free for the energy to decide.
  void constrain_by_votes(std::size_t t, Terminals& r) const {
    std::array<double, 4> sv{};
    Vector3d centroid = Vector3d::Zero();
    for (int q = 0; q < 4; ++q) {
      sv[static_cast<std::size_t>(q)] = position(corner(t, q));
      centroid += 0.25 * corner(t, q);
    }
    const double s_lo = *std::min_element(sv.begin(), sv.end()),
                 s_hi = *std::max_element(sv.begin(), sv.end());
    int votes_in = 0, votes_out = 0;
    long long measured_in = -1;
    auto vote = [&](std::size_t q, const Vector3d& x) {
      const Vector2d w = in_plane(x);
      bool in = false;
      std::size_t inside_of = 0;
      const auto& contours = between_[static_cast<std::size_t>(order_[q])];
      for (std::size_t c = 0; c < contours.size(); ++c) {
        const int k = contours[c].classify(w);
        if (k == 0) return;  // too close to a contour to vote
        if (k > 0 && !in) inside_of = c;
        in = in || k > 0;
      }
      (in ? votes_in : votes_out)++;
      if (in && ps_.planes[static_cast<std::size_t>(order_[q])].measured)
        measured_in = measured_contour_id(order_[q], inside_of);
    };
    const auto first = std::upper_bound(positions_.begin(), positions_.end(), s_lo + 1e-9);
    const auto last = std::lower_bound(positions_.begin(), positions_.end(), s_hi - 1e-9);
    for (auto it = first; it < last; ++it) {
      // Strictly inside the tet's range: intersect its six edges with the plane.
      const double sp = *it;
      Vector3d sum = Vector3d::Zero();
      int n = 0;
      for (int a = 0; a < 4; ++a)
        for (int c = a + 1; c < 4; ++c) {
          const double sa = sv[static_cast<std::size_t>(a)] - sp,
                       sc = sv[static_cast<std::size_t>(c)] - sp;
          if ((sa < 0) == (sc < 0) || sa == sc) continue;
          const double f = sa / (sa - sc);
          sum += corner(t, a) + f * (corner(t, c) - corner(t, a));
          ++n;
        }
      if (n > 0) vote(static_cast<std::size_t>(it - positions_.begin()), sum / n);
    }
    if (first == last && first != positions_.begin() && first != positions_.end()) {
      // No plane strictly inside: between the two consecutive planes around it.
      const std::size_t k = static_cast<std::size_t>(first - positions_.begin()) - 1;
      if (s_hi <= positions_[k + 1] + 1e-9) {
        vote(k, centroid);
        vote(k + 1, centroid);
      }
    }
    if (votes_in > 0 && votes_out == 0) {
      r.fixed[t] = 1;
      r.held_by_measured[t] = measured_in;
    } else if (votes_out > 0 && votes_in == 0) {
      r.fixed[t] = -1;
    }
  }

  // The long-axis sections' vote on tet t: +1 inside, -1 outside, 0 none
  // (no section cuts it, or every vote abstains), 2 conflicting. A section
  // votes when its plane cuts the tet (corners strictly on both sides) or
  // holds one of its faces, with the centroid of the cross-section (the
  // face), inside the section's regions (even-odd) or outside them, farther
  // than the margin from every region's boundary; closer, it abstains.
  int long_axis_vote(std::size_t t) const {
    constexpr double kOnPlane = 1e-6;  // mm: points computed in the plane lie within 1e-12
    int in = 0, out = 0;
    for (std::size_t k = 0; k < lax_.size(); ++k) {
      const LongAxisSection& sec = ps_.long_axis[k];
      std::array<double, 4> d{};
      int below = 0, above = 0, on = 0;
      for (int q = 0; q < 4; ++q) {
        d[static_cast<std::size_t>(q)] = sec.signed_distance(corner(t, q));
        const double dq = d[static_cast<std::size_t>(q)];
        (dq < -kOnPlane ? below : dq > kOnPlane ? above : on)++;
      }
      if (on == 4 || (on < 3 && (below == 0 || above == 0))) continue;
      Vector3d sum = Vector3d::Zero();
      int n = 0;
      for (int a = 0; a < 4; ++a) {
        const double da = d[static_cast<std::size_t>(a)];
        if (std::abs(da) <= kOnPlane) {
          sum += corner(t, a);
          ++n;
          continue;
        }
        if (on == 3) continue;
        for (int c = a + 1; c < 4; ++c) {
          const double dc = d[static_cast<std::size_t>(c)];
          if (std::abs(dc) <= kOnPlane || (da < 0) == (dc < 0)) continue;
          sum += corner(t, a) + (da / (da - dc)) * (corner(t, c) - corner(t, a));
          ++n;
        }
      }
      const Vector2d w = sec.in_plane(sum / n);
      int parity = 0;
      bool abstain = false;
      for (const auto& region : lax_[k]) {
        const int c = region.classify(w);
        if (c == 0) abstain = true;
        if (c > 0) parity ^= 1;
      }
      if (abstain) continue;
      (parity ? in : out)++;
    }
    if (in > 0 && out > 0) return 2;
    return in > 0 ? 1 : out > 0 ? -1 : 0;
  }

  // A tet whose centroid lies inside an end dome, farther than the margin
  // below its surface, and that neither touches nor crosses a measured
  // plane. The interpolated planes a branch end's dome reaches into hold
  // only the other contours' interpolants, which leave the dome out: the
  // dome overrides them, the measured planes it does not.
  bool inside_dome(std::size_t t) const {
    if (ps_.domes.empty()) return false;
    Vector3d centroid = Vector3d::Zero();
    double s_lo = 1e300, s_hi = -1e300;
    for (int q = 0; q < 4; ++q) {
      centroid += 0.25 * corner(t, q);
      s_lo = std::min(s_lo, position(corner(t, q)));
      s_hi = std::max(s_hi, position(corner(t, q)));
    }
    const double s = position(centroid);
    const Vector2d w = in_plane(centroid);
    const double m = params_.dome_margin_mm;
    for (const auto& dome : ps_.domes) {
      if (!dome.apex && !params_.branch_dome_inside) continue;
      const double h = dome.dir * (s - dome.position_mm);
      if (h <= m || h >= dome.height_mm || dome.depth_below(w, h) <= m) continue;
      const auto hit = std::lower_bound(measured_.begin(), measured_.end(), s_lo - 1e-9);
      return hit == measured_.end() || *hit > s_hi + 1e-9;
    }
    return false;
  }

  // The rule where short-axis and long-axis constraints meet on a tet: a
  // tet the short-axis rules fix (measured and interpolated layers, the
  // ends, which the long-axis contours shaped where they reach beyond)
  // keeps its terminal; long-axis votes fix only the tets those leave free,
  // and conflicting long-axis votes leave them free. Misregistered slices
  // then cost no volume: letting the long-axis votes override interpolated
  // layers, or freeing the tets where they disagree, lost 1.6-4 points of
  // volume on phantoms with 2 mm breath-hold shifts (recon/docs/long-axis.md).
  void combine_long_axis(std::size_t t, Terminals& r) const {
    if (r.fixed[t] != 0) return;
    const int lax = long_axis_vote(t);
    if (lax == 1 || lax == -1) r.fixed[t] = static_cast<std::int8_t>(lax);
  }

  // Every free tet the apex axis passes through becomes source (plane
  // constraints are not overridden): the segment clipped against the tet's
  // four face planes (Cyrus-Beck) keeps a part of [0.05, end] of it. Tets
  // along a segment share faces, so the constrained chain is connected.
  void constrain_apex_axis(std::vector<std::int8_t>& fixed) const {
    const Vector3d a = ps_.apex_foot, ab = ps_.apex - ps_.apex_foot;
    const double end = params_.apex_axis_end_fraction;
    const Vector3d slo = (a + 0.05 * ab).cwiseMin(a + end * ab),
                   shi = (a + 0.05 * ab).cwiseMax(a + end * ab);
    auto orient = [](const Vector3d& p, const Vector3d& q, const Vector3d& r, const Vector3d& x) {
      return (q - p).cross(r - p).dot(x - p);
    };
    for (std::size_t t = 0; t < mesh_.tets.size(); ++t) {
      if (fixed[t] != 0) continue;
      const auto& q = mesh_.tets[t];
      Vector3d lo = pts_[static_cast<std::size_t>(q[0])], hi = lo;
      for (int v : q) {
        lo = lo.cwiseMin(pts_[static_cast<std::size_t>(v)]);
        hi = hi.cwiseMax(pts_[static_cast<std::size_t>(v)]);
      }
      if ((lo.array() > shi.array()).any() || (hi.array() < slo.array()).any()) continue;
      double u0 = 0.05, u1 = end;
      for (int j = 0; j < 4 && u0 <= u1; ++j) {
        const Vector3d& p0 = pts_[static_cast<std::size_t>(q[kFace[j][0]])];
        const Vector3d& p1 = pts_[static_cast<std::size_t>(q[kFace[j][1]])];
        const Vector3d& p2 = pts_[static_cast<std::size_t>(q[kFace[j][2]])];
        const double side =
            orient(p0, p1, p2, pts_[static_cast<std::size_t>(q[static_cast<std::size_t>(j)])]);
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

  const DensePointSet& ps_;
  const std::vector<Vector3d>& pts_;
  const std::vector<int>& plane_;
  const TetMesh& mesh_;
  const GraphCutParams& params_;
  double first_pos_ = 1e300, last_pos_ = -1e300;
  std::vector<int> order_;         // plane indices by position
  std::vector<double> positions_;  // their positions, ascending
  std::vector<double> measured_;   // the measured planes' positions, ascending
  std::vector<std::vector<PolygonClassifier>> on_plane_, between_;
  std::vector<std::vector<PolygonClassifier>> lax_;  // per long-axis section, its regions
};

}  // namespace

Terminals assign_terminals(const DensePointSet& points, const CutDomain& domain,
                           const TetMesh& mesh, const GraphCutParams& params) {
  return TerminalAssigner(points, domain, mesh, params).run();
}

}  // namespace rvbench::recon
