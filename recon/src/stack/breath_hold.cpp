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

}  // namespace

BreathHoldResult estimate_breath_hold_shifts(const Frame& frame, const std::string& source,
                                             const BreathHoldParams& params) {
  validate(params);
  BreathHoldResult r;
  const std::string where = "'" + source + "': frame " + std::to_string(frame.index);
  auto is_lax_structure = [&](const std::string& s) {
    return std::find(params.lax_structures.begin(), params.lax_structures.end(), s) !=
           params.lax_structures.end();
  };
  // LAX polylines of the structure, in patient space.
  struct Polyline {
    std::vector<Vector3d> points;
    bool closed = true;
    std::string slice;
    Vector3d normal;
  };
  std::vector<Polyline> lax;
  const double cos_limit = std::cos(params.min_plane_angle_deg * std::numbers::pi / 180);
  const Slice* first_sa = nullptr;
  for (const auto& s : frame.slices)
    if (s.view == "SAX" && !s.contours.empty()) {
      first_sa = &s;
      break;
    }
  if (!first_sa) return r;
  const Vector3d sa_normal = first_sa->geometry.normal();
  for (const auto& s : frame.slices) {
    if (s.view != "LAX") continue;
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
      Polyline p;
      p.closed = c.closed;
      p.slice = s.id;
      p.normal = s.geometry.normal();
      for (const auto& ij : c.points_px) p.points.push_back(pixel_to_patient(s.geometry, ij));
      lax.push_back(std::move(p));
    }
  }
  std::map<std::string, int> crossings_of;  // per LAX slice, over every SA plane
  for (const auto& p : lax) crossings_of[p.slice] += 0;
  for (const auto& s : frame.slices) {
    if (s.view != "SAX") continue;
    std::vector<Polygon2> curves;
    for (const auto& c : s.contours)
      if (c.structure == params.structure) curves.push_back(in_plane_mm(s.geometry, c));
    if (curves.empty()) continue;
    SliceShift out;
    out.slice_id = s.id;
    if (lax.empty()) {
      out.note = "no long-axis contour";
      r.slices.push_back(out);
      continue;
    }
    const SliceGeometry& g = s.geometry;
    const Vector3d n = g.normal();
    // Where the LAX polylines cross this plane, in the plane's mm frame.
    std::vector<Vector2d> q;
    std::vector<Vector3d> directions;  // of the intersection lines the crossings lie on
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
        q.emplace_back(d.dot(g.row_direction), d.dot(g.column_direction));
        crossed = true;
        ++crossings_of[p.slice];
      }
      if (crossed) directions.push_back(n.cross(p.normal).normalized());
    }
    out.crossings = static_cast<int>(q.size());
    out.rms_before_mm = rms_distance(curves, q, Vector2d::Zero());
    out.rms_after_mm = out.rms_before_mm;
    // Crossings on lines of two directions (two LAX planes) fix both components.
    bool spread = false;
    for (std::size_t i = 0; i < directions.size() && !spread; ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (std::abs(directions[i].dot(directions[j])) < std::cos(10 * std::numbers::pi / 180))
          spread = true;
    if (out.crossings < params.min_crossings || !spread) {
      out.note = out.crossings < params.min_crossings
                     ? "only " + std::to_string(out.crossings) + " long-axis crossings"
                     : "every long-axis crossing lies on one line";
      r.slices.push_back(out);
      continue;
    }
    // Iteratively reweighted point-to-line least squares (Huber): each
    // crossing pulls along the normal of the contour edge nearest to it.
    Vector2d u(0, 0);
    Eigen::Matrix2d N = Eigen::Matrix2d::Zero();
    for (int it = 0; it < 200; ++it) {
      Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
      Vector2d b(0, 0);
      N.setZero();
      for (const auto& p : q) {
        const Foot f = foot_on(curves, p - u);
        const double e = f.normal.dot(p - u - f.point);
        const double w = std::abs(e) <= params.huber_mm ? 1.0 : params.huber_mm / std::abs(e);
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
    const double after = rms_distance(curves, q, u);
    // The shift is fixed only where the contour's normals at the crossings
    // span both directions (crossings of one line through a contour whose
    // normals there are parallel leave it free along one).
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(N);
    if (!(eig.eigenvalues()(0) >= 0.05 * eig.eigenvalues()(1))) {
      out.note = "the crossings fix the shift in one direction only";
      r.slices.push_back(out);
      continue;
    }
    if (!(u.norm() <= params.max_shift_mm)) {
      r.warnings.push_back(where + ", slice '" + s.id + "': breath-hold shift estimate of " +
                           std::to_string(u.norm()) + " mm exceeds " +
                           std::to_string(params.max_shift_mm) + " mm; not applied");
      out.note = "estimate beyond max_shift_mm";
      r.slices.push_back(out);
      continue;
    }
    if (!(after <= params.max_residual_mm)) {
      r.warnings.push_back(
          where + ", slice '" + s.id + "': the long-axis crossings stay " + std::to_string(after) +
          " mm (RMS) from the shifted contour, more than " +
          std::to_string(params.max_residual_mm) + " mm: not a breath-hold shift; not applied");
      out.rms_after_mm = after;
      out.note = "residual beyond max_residual_mm";
      r.slices.push_back(out);
      continue;
    }
    // u moves the crossings onto the contour; the contour was displaced by -u.
    out.shift_mm = -u;
    out.shift_patient_mm =
        out.shift_mm.x() * g.row_direction + out.shift_mm.y() * g.column_direction;
    out.rms_after_mm = after;
    out.estimated = true;
    r.slices.push_back(out);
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
    if (s.view != "SAX") continue;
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
