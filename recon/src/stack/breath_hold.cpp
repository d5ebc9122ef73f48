#include "stack/breath_hold.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

#include "rvbench/errors.h"
#include "rvbench/image_geometry.h"
#include "rvbench/polygon.h"

namespace rvbench::recon {
using Eigen::Vector2d;
using Eigen::Vector3d;

void to_json(nlohmann::json& j, const BreathHoldResult& r) {
  j = nlohmann::json{
      {"lax_slices", r.lax_slices}, {"warnings", r.warnings}, {"slices", nlohmann::json::array()}};
  for (const auto& s : r.slices)
    j["slices"].push_back(
        {{"slice", s.slice_id},
         {"shift_mm", {s.shift_mm.x(), s.shift_mm.y()}},
         {"shift_patient_mm",
          {s.shift_patient_mm.x(), s.shift_patient_mm.y(), s.shift_patient_mm.z()}},
         {"crossings", s.crossings},
         {"rms_before_mm", s.rms_before_mm},
         {"rms_after_mm", s.rms_after_mm},
         {"estimated", s.estimated},
         {"note", s.note}});
}

namespace {

// A slice's contour points in its own plane, mm along X and Y from the
// image position.
Polygon2 in_plane_mm(const SliceGeometry& g, const Contour& c) {
  Polygon2 out;
  for (const auto& ij : c.points_px)
    out.emplace_back(ij.x() * g.pixel_spacing[1], ij.y() * g.pixel_spacing[0]);
  return out;
}

// Closest point of the polygons' boundaries to p, and the unit normal of
// the edge it lies on.
struct Foot {
  Vector2d point;
  Vector2d normal;
};
Foot foot_on(const std::vector<Polygon2>& curves, const Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  Foot out{p, Vector2d(1, 0)};
  for (const auto& c : curves)
    for (std::size_t i = 0; i < c.size(); ++i) {
      const Vector2d& a = c[i];
      const Vector2d& b = c[(i + 1) % c.size()];
      const Vector2d ab = b - a;
      const double len2 = ab.squaredNorm();
      if (len2 == 0) continue;
      const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
      const Vector2d q = a + t * ab;
      const double d = (p - q).squaredNorm();
      if (d < best) {
        best = d;
        out.point = q;
        out.normal = Vector2d(ab.y(), -ab.x()) / std::sqrt(len2);
      }
    }
  return out;
}
Vector2d closest_on(const std::vector<Polygon2>& curves, const Vector2d& p) {
  return foot_on(curves, p).point;
}

double rms_distance(const std::vector<Polygon2>& curves, const std::vector<Vector2d>& pts,
                    const Vector2d& u) {
  double s = 0;
  for (const auto& q : pts) s += (q - u - closest_on(curves, q - u)).squaredNorm();
  return pts.empty() ? 0.0 : std::sqrt(s / static_cast<double>(pts.size()));
}

// A long-axis polyline of the structure, in patient space.
struct LaxPolyline {
  std::vector<Vector3d> points;
  bool closed = true;
  std::string slice;
  Vector3d normal;
};

// The frame's long-axis polylines of params.lax_structures, from LAX slices
// at least min_plane_angle_deg from the short-axis planes (the others are
// named in r.warnings); r.lax_slices counts the slices used.
std::vector<LaxPolyline> lax_polylines(const Frame& frame, const Vector3d& sa_normal,
                                       const BreathHoldParams& params, const std::string& where,
                                       BreathHoldResult& r) {
  auto is_lax_structure = [&](const std::string& s) {
    return std::find(params.lax_structures.begin(), params.lax_structures.end(), s) !=
           params.lax_structures.end();
  };
  const double cos_limit = std::cos(params.min_plane_angle_deg * std::numbers::pi / 180);
  std::vector<LaxPolyline> lax;
  for (const auto& s : frame.slices) {
    if (s.view != SliceView::LongAxis) continue;
    bool any = false;
    for (const auto& c : s.contours) any = any || is_lax_structure(c.structure);
    if (!any) continue;
    if (std::abs(s.geometry.normal().dot(sa_normal)) > cos_limit) {
      r.warnings.push_back(where + ", slice '" + s.id + "': a long-axis slice within " +
                           std::to_string(params.min_plane_angle_deg) +
                           " deg of the short-axis planes; not used for breath-hold correction");
      continue;
    }
    ++r.lax_slices;
    for (const auto& c : s.contours) {
      if (!is_lax_structure(c.structure)) continue;
      LaxPolyline p;
      p.closed = c.closed;
      p.slice = s.id;
      p.normal = s.geometry.normal();
      for (const auto& ij : c.points_px) p.points.push_back(pixel_to_patient(s.geometry, ij));
      lax.push_back(std::move(p));
    }
  }
  return lax;
}

// Where the long-axis polylines cross the plane of `g`, in the plane's mm
// frame, and the directions of the intersection lines they lie on;
// crossings_of counts them per long-axis slice.
struct PlaneCrossings {
  std::vector<Vector2d> points;
  std::vector<Vector3d> directions;
};
PlaneCrossings plane_crossings(const SliceGeometry& g, const std::vector<LaxPolyline>& lax,
                               std::map<std::string, int>& crossings_of) {
  const Vector3d n = g.normal();
  PlaneCrossings out;
  for (const auto& p : lax) {
    const std::size_t m = p.points.size();
    const std::size_t segments = p.closed ? m : m - 1;
    bool crossed = false;
    for (std::size_t i = 0; i < segments; ++i) {
      const Vector3d& a = p.points[i];
      const Vector3d& b = p.points[(i + 1) % m];
      const double da = (a - g.image_position_patient).dot(n);
      const double db = (b - g.image_position_patient).dot(n);
      if ((da < 0) == (db < 0) || da == db) continue;
      const Vector3d x = a + (da / (da - db)) * (b - a);
      const Vector3d d = x - g.image_position_patient;
      out.points.emplace_back(d.dot(g.row_direction), d.dot(g.column_direction));
      crossed = true;
      ++crossings_of[p.slice];
    }
    if (crossed) out.directions.push_back(n.cross(p.normal).normalized());
  }
  return out;
}

// Crossings on lines of two directions (two LAX planes) fix both components.
bool spread_over_two_lines(const std::vector<Vector3d>& directions) {
  for (std::size_t i = 0; i < directions.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (std::abs(directions[i].dot(directions[j])) < std::cos(10 * std::numbers::pi / 180))
        return true;
  return false;
}

// Iteratively reweighted point-to-line least squares (Huber): each crossing
// pulls along the normal of the contour edge nearest to it. Returns the
// translation u that moves the crossings onto the contour; N gets the
// scatter of the normals at the crossings.
Vector2d huber_translation(const std::vector<Polygon2>& curves, const std::vector<Vector2d>& q,
                           double huber_mm, Eigen::Matrix2d& N) {
  Vector2d u(0, 0);
  N.setZero();
  for (int it = 0; it < 200; ++it) {
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Vector2d b(0, 0);
    N.setZero();
    for (const auto& p : q) {
      const Foot f = foot_on(curves, p - u);
      const double e = f.normal.dot(p - u - f.point);
      const double w = std::abs(e) <= huber_mm ? 1.0 : huber_mm / std::abs(e);
      A += w * f.normal * f.normal.transpose();
      b += w * f.normal * f.normal.dot(p - f.point);
      N += f.normal * f.normal.transpose();
    }
    // Light damping toward the current estimate keeps a nearly singular
    // system from jumping along its free direction.
    A += 1e-9 * Eigen::Matrix2d::Identity();
    const Vector2d next = A.ldlt().solve(b + 1e-9 * u);
    const double step = (next - u).norm();
    u = next;
    if (step < 1e-8) break;
  }
  return u;
}

// The shift of one short-axis slice, or a note why it keeps shift 0 (and a
// warning in r for an estimate refused).
SliceShift slice_shift(const Slice& s, const std::vector<Polygon2>& curves,
                       const PlaneCrossings& crossings, const BreathHoldParams& params,
                       const std::string& where, BreathHoldResult& r) {
  SliceShift out;
  out.slice_id = s.id;
  const auto& q = crossings.points;
  out.crossings = static_cast<int>(q.size());
  out.rms_before_mm = rms_distance(curves, q, Vector2d::Zero());
  out.rms_after_mm = out.rms_before_mm;
  if (out.crossings < params.min_crossings || !spread_over_two_lines(crossings.directions)) {
    out.note = out.crossings < params.min_crossings
                   ? "only " + std::to_string(out.crossings) + " long-axis crossings"
                   : "every long-axis crossing lies on one line";
    return out;
  }
  Eigen::Matrix2d N;
  const Vector2d u = huber_translation(curves, q, params.huber_mm, N);
  const double after = rms_distance(curves, q, u);
  // The shift is fixed only where the contour's normals at the crossings
  // span both directions (crossings of one line through a contour whose
  // normals there are parallel leave it free along one).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(N);
  if (!(eig.eigenvalues()(0) >= 0.05 * eig.eigenvalues()(1))) {
    out.note = "the crossings fix the shift in one direction only";
    return out;
  }
  if (!(u.norm() <= params.max_shift_mm)) {
    r.warnings.push_back(where + ", slice '" + s.id + "': breath-hold shift estimate of " +
                         std::to_string(u.norm()) + " mm exceeds " +
                         std::to_string(params.max_shift_mm) + " mm; not applied");
    out.note = "estimate beyond max_shift_mm";
    return out;
  }
  out.rms_after_mm = after;
  if (!(after <= params.max_residual_mm)) {
    r.warnings.push_back(where + ", slice '" + s.id + "': the long-axis crossings stay " +
                         std::to_string(after) + " mm (RMS) from the shifted contour, more than " +
                         std::to_string(params.max_residual_mm) +
                         " mm: not a breath-hold shift; not applied");
    out.note = "residual beyond max_residual_mm";
    return out;
  }
  // u moves the crossings onto the contour; the contour was displaced by -u.
  const SliceGeometry& g = s.geometry;
  out.shift_mm = -u;
  out.shift_patient_mm = out.shift_mm.x() * g.row_direction + out.shift_mm.y() * g.column_direction;
  out.estimated = true;
  return out;
}

}  // namespace

BreathHoldResult estimate_breath_hold_shifts(const Frame& frame, const std::string& source,
                                             const BreathHoldParams& params) {
  validate(params);
  BreathHoldResult r;
  const std::string where = "'" + source + "': frame " + std::to_string(frame.index);
  const Slice* first_sa = nullptr;
  for (const auto& s : frame.slices)
    if (s.view == SliceView::ShortAxis && !s.contours.empty()) {
      first_sa = &s;
      break;
    }
  if (!first_sa) return r;
  const std::vector<LaxPolyline> lax =
      lax_polylines(frame, first_sa->geometry.normal(), params, where, r);
  std::map<std::string, int> crossings_of;  // per LAX slice, over every SA plane
  for (const auto& p : lax) crossings_of[p.slice] += 0;
  for (const auto& s : frame.slices) {
    if (s.view != SliceView::ShortAxis) continue;
    std::vector<Polygon2> curves;
    for (const auto& c : s.contours)
      if (c.structure == params.structure) curves.push_back(in_plane_mm(s.geometry, c));
    if (curves.empty()) continue;
    if (lax.empty()) {
      SliceShift none;
      none.slice_id = s.id;
      none.note = "no long-axis contour";
      r.slices.push_back(none);
      continue;
    }
    const PlaneCrossings crossings = plane_crossings(s.geometry, lax, crossings_of);
    r.slices.push_back(slice_shift(s, curves, crossings, params, where, r));
  }
  for (const auto& [slice, n] : crossings_of)
    if (n == 0)
      r.warnings.push_back(where + ", slice '" + slice +
                           "': its long-axis contours meet no contoured short-axis plane; they "
                           "constrain nothing");
  return r;
}

Frame apply_breath_hold_shifts(const Frame& frame, const BreathHoldResult& shifts) {
  std::map<std::string, Vector2d> by_slice;
  for (const auto& s : shifts.slices)
    if (s.estimated) by_slice[s.slice_id] = s.shift_mm;
  Frame out = frame;
  for (auto& s : out.slices) {
    if (s.view != SliceView::ShortAxis) continue;
    const auto it = by_slice.find(s.id);
    if (it == by_slice.end()) continue;
    const Vector2d px(it->second.x() / s.geometry.pixel_spacing[1],
                      it->second.y() / s.geometry.pixel_spacing[0]);
    for (auto& c : s.contours)
      for (auto& p : c.points_px) p -= px;
  }
  return out;
}

}  // namespace rvbench::recon
