// The ends of the stack: the base cap, branch ends and the apical dome on
// the medial axis (PointSetBuilder).
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numeric>

#include "points/correspondence.h"
#include "points/cut_planes.h"
#include "points/long_axis_extension.h"
#include "points/medial_axis.h"
#include "points/point_set_builder.h"
#include "points/sweep_interpolation.h"
#include "rvbench/errors.h"
#include "rvbench/iso_contour.h"

namespace rvbench::recon {
using Eigen::Vector2d;
using Eigen::Vector3d;

int PointSetBuilder::base_dir() const {
  return out_.base_is_first ? -1 : +1;
}  // from the stack toward outside the base

void PointSetBuilder::add_base_cap() {
  const std::size_t base_k = base_layer();
  const int dir = base_dir();
  double ext = params_.base_extension_fraction * out_.slice_spacing_mm;
  // Valve points bound the base: no farther than the farthest of them
  // beyond the basal slice; a flat cap stands at their mean.
  double bound = std::numeric_limits<double>::infinity();
  if (params_.long_axis_ends && !stack_.base_landmarks.empty()) {
    double sum = 0, far = -std::numeric_limits<double>::infinity();
    for (const auto& l : stack_.base_landmarks) {
      const double r =
          dir * (stack_.normal.dot(l.point - stack_.origin) - layers_[base_k].position_mm);
      sum += std::max(r, 0.0);
      far = std::max(far, r);
    }
    if (far > 0) {
      bound = far;
      ext = sum / static_cast<double>(stack_.base_landmarks.size());
      out_.base_landmarks = static_cast<int>(stack_.base_landmarks.size());
    } else {
      // Every valve point at or inside the basal slice: the short-axis
      // contours reach past the valve, and they are kept.
      out_.base_landmarks_inside_mm = -far;
    }
  }
  // Long-axis contours that reach beyond the basal slice give the base.
  if (add_long_axis_extension(base_k, dir, bound)) {
    out_.base_from_long_axis = true;
    return;
  }
  const double s_cap = layers_[base_k].position_mm + dir * ext;
  const int cap_plane =
      ext > 0 && params_.base_cap_plane ? add_plane(s_cap, layers_[base_k].contours, false) : -1;
  for (const auto& c : layers_[base_k].contours) {
    const double s_base = layers_[base_k].position_mm;
    const int rings = static_cast<int>(std::ceil(ext / layer_spacing_));
    for (int r = 1; r <= rings; ++r)
      add_contour_points(c, s_base + dir * ext * r / rings, PointKind::Extrapolated,
                         r == rings ? cap_plane : -1);
    if (ext > 0) add_cap_grid(c, s_base + dir * ext, cap_plane);
  }
}

bool PointSetBuilder::partnered(std::size_t k, std::size_t i, int dir) const {
  if (dir > 0) {
    if (k + 1 >= K_) return false;
    if (up_[k][i] >= 0) return true;
    for (const auto& [ia, ib] : branch_groups_[k])
      if (std::find(ia.begin(), ia.end(), static_cast<int>(i)) != ia.end()) return true;
    return false;
  }
  if (k == 0) return false;
  if (down_[k][i] >= 0) return true;
  for (const auto& [ia, ib] : branch_groups_[k - 1])
    if (std::find(ib.begin(), ib.end(), static_cast<int>(i)) != ib.end()) return true;
  return false;
}

void PointSetBuilder::add_branch_ends_and_apex() {
  const std::size_t apex_k = out_.base_is_first ? K_ - 1 : 0;
  const int apex_dir = -base_dir();
  // Long-axis contours beyond the apical slice give the apex.
  const bool apex_by_long_axis =
      params_.long_axis_apex && add_long_axis_extension(apex_k, apex_dir);
  out_.apex_from_long_axis = apex_by_long_axis;
  for (std::size_t k = 0; k < K_; ++k)
    for (std::size_t i = 0; i < layers_[k].contours.size(); ++i)
      for (int dir : {-1, +1}) {
        if (partnered(k, i, dir)) continue;
        if (k == base_layer() && dir == base_dir()) continue;  // the base cap handles it
        const Polygon2& contour = layers_[k].contours[i];
        const double s0 = layers_[k].position_mm;
        const auto axis = medial_axis(contour, 0.5);
        const MedialPoint pole = medial_pole(axis);
        if (k == apex_k && dir == apex_dir) {
          if (!apex_by_long_axis) add_apex(k, i, dir, axis, pole);
          continue;
        }
        // Another branch end: a dome of half a slice spacing over it.
        const double d = 0.5 * out_.slice_spacing_mm;
        add_dome(contour, s0, dir, d);
        add_point(pole.point, s0 + dir * d, PointKind::Extrapolated, -1);
      }
}

double PointSetBuilder::apex_height(std::size_t k, std::size_t i, int dir) const {
  double d = 0.5 * out_.slice_spacing_mm;
  const double s0 = layers_[k].position_mm;
  std::vector<std::pair<double, double>> sa{{s0, signed_area(layers_[k].contours[i])}};
  std::size_t kk = k, ii = i;
  for (int step = 0; step < 2; ++step) {
    const int prev = dir > 0 ? down_[kk][ii] : (kk + 1 < K_ ? up_[kk][ii] : -1);
    if (prev < 0 || (dir > 0 && kk == 0)) break;
    kk = dir > 0 ? kk - 1 : kk + 1;
    ii = static_cast<std::size_t>(prev);
    sa.emplace_back(layers_[kk].position_mm, signed_area(layers_[kk].contours[ii]));
  }
  if (sa.size() >= 2 && sa[1].second > sa[0].second) {
    const double dist1 = std::abs(sa[1].first - sa[0].first);
    double est = sa[0].second * dist1 / (sa[1].second - sa[0].second);
    if (sa.size() == 3) {
      const double x0 = 0, x1 = -dist1, x2 = -std::abs(sa[2].first - sa[0].first);
      const double y0 = sa[0].second, y1 = sa[1].second, y2 = sa[2].second;
      // Lagrange quadratic A(x), x measured outward from s0.
      const double a = y0 / ((x0 - x1) * (x0 - x2)) + y1 / ((x1 - x0) * (x1 - x2)) +
                       y2 / ((x2 - x0) * (x2 - x1));
      const double bq = -y0 * (x1 + x2) / ((x0 - x1) * (x0 - x2)) -
                        y1 * (x0 + x2) / ((x1 - x0) * (x1 - x2)) -
                        y2 * (x0 + x1) / ((x2 - x0) * (x2 - x1));
      const double c = y0;
      const double disc = bq * bq - 4 * a * c;
      if (std::abs(a) > 1e-12 && disc >= 0) {
        const double r1 = (-bq - std::sqrt(disc)) / (2 * a), r2 = (-bq + std::sqrt(disc)) / (2 * a);
        double root = 1e300;
        for (double r : {r1, r2})
          if (r > 0 && r < root) root = r;
        if (root < 1e300) est = root;
      }
    }
    d = est;
  }
  return std::clamp(d, params_.apex_min_fraction * out_.slice_spacing_mm,
                    params_.apex_max_fraction * out_.slice_spacing_mm);
}

void PointSetBuilder::add_apex(std::size_t k, std::size_t i, int dir,
                               const std::vector<MedialPoint>& axis, const MedialPoint& pole) {
  const Polygon2& contour = layers_[k].contours[i];
  const double s0 = layers_[k].position_mm;
  const double d = apex_height(k, i, dir);
  const double w = std::clamp((medial_elongation(axis) - 2.0) / 2.0, 0.0, 1.0);
  const Vector2d tip =
      pole.point + w * (medial_tip_centre(axis, params_.apex_tip_fraction) - pole.point);

  out_.has_apex = true;
  out_.apex = stack_.to_patient(tip, s0 + dir * d);
  for (const auto& m : axis) out_.apex_medial_axis.push_back(stack_.to_patient(m.point, s0));
  out_.apex_foot = stack_.to_patient(pole.point, s0);
  const std::size_t dome = out_.domes.size();
  add_dome(contour, s0, dir, d, tip - pole.point);
  if (out_.domes.size() > dome) out_.domes.back().apex = true;
  add_point(tip, s0 + dir * d, PointKind::Extrapolated, -1);
}

void PointSetBuilder::add_dome(const Polygon2& contour, double s0, int dir, double d,
                               const Vector2d& lean) {
  const double h = params_.cap_grid_mm > 0 ? params_.cap_grid_mm : spacing_;
  Vector2d lo = contour.front(), hi = contour.front();
  bounds_of({contour}, lo, hi);
  std::vector<std::pair<Vector2d, double>> inner;
  double dmax = 0;
  for (double y = lo.y() + 0.5 * h; y < hi.y(); y += h)
    for (double x = lo.x() + 0.5 * h; x < hi.x(); x += h) {
      const Vector2d w(x, y);
      if (!point_in_polygon(w, contour)) continue;
      const double delta = distance_to_boundary(w, contour);
      if (delta < 0.3 * h) continue;  // too close to the rim: the rim points cover it
      inner.emplace_back(w, delta);
      dmax = std::max(dmax, delta);
    }
  if (inner.empty() || dmax <= 0) return;
  out_.domes.push_back({contour, s0, dir, d, dmax, lean, false});
  for (const auto& [w, delta] : inner) {
    const double r = delta / dmax;
    const double height = d * r * (2 - r);
    add_point(w + lean * (height / d), s0 + dir * height, PointKind::Extrapolated, -1);
  }
}

double EndDome::depth_below(const Vector2d& w, double h) const {
  if (h <= 0) return 0.0;
  if (h >= height_mm) return height_mm - h;
  const Vector2d base = w - lean * (h / height_mm);
  if (!point_in_polygon(base, contour)) return 0.0;
  const double r = std::min(distance_to_boundary(base, contour) / depth_mm, 1.0);
  return height_mm * r * (2 - r) - h;
}

}  // namespace rvbench::recon
