#include "points/point_set.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numeric>

#include "points/long_axis_extension.h"
#include "points/point_set_builder.h"
#include "rvbench/errors.h"
#include "rvbench/iso_contour.h"

namespace rvbench::recon {
using Eigen::Vector2d;
using Eigen::Vector3d;

PointCloud DensePointSet::to_cloud() const {
  PointCloud c;
  c.points = points;
  auto& kind = c.point_data["kind"];
  auto& plane = c.point_data["plane"];
  for (std::size_t i = 0; i < points.size(); ++i) {
    kind.push_back(static_cast<double>(kinds[i]));
    plane.push_back(plane_of_point[i]);
  }
  return c;
}

DensePointSet PointSetBuilder::run() {
  add_measured_layers();
  match_layers();
  if (params_.interpolate) {
    assign_cut_planes();
    for (std::size_t k = 0; k + 1 < K_; ++k) interpolate_gap(k);
  }
  if (params_.extrapolate) {
    add_base_cap();
    add_branch_ends_and_apex();
  }
  add_long_axis();
  check_finite();
  return std::move(out_);
}

void PointSetBuilder::add_point(const Vector2d& w, double s, PointKind kind, int plane) {
  out_.points.push_back(stack_.to_patient(w, s));
  out_.kinds.push_back(kind);
  out_.plane_of_point.push_back(plane);
}

int PointSetBuilder::add_plane(double s, std::vector<Polygon2> contours, bool measured) {
  out_.planes.push_back({s, std::move(contours), measured});
  return static_cast<int>(out_.planes.size()) - 1;
}

void PointSetBuilder::add_contour_points(const Polygon2& p, double s, PointKind kind, int plane) {
  for (const auto& q : p) add_point(q, s, kind, plane);
}

bool PointSetBuilder::add_long_axis_extension(std::size_t k, int dir, double max_height_mm) {
  if (!params_.long_axis_ends) return false;
  LongAxisExtensionParams ep;
  ep.max_height_mm = max_height_mm;
  ep.step_mm = layer_spacing_;
  ep.resample_spacing_mm = spacing_;
  EndAgreement agreement;
  const auto levels = long_axis_extension(stack_, k, dir, ep, &agreement);
  if (agreement.refused)
    out_.long_axis_end_disagreements.push_back({layers_[k].slice_id, agreement});
  if (levels.empty()) return false;
  for (const auto& level : levels) {
    const int plane = add_plane(level.position_mm, level.contours, false);
    for (const auto& c : level.contours)
      add_contour_points(c, level.position_mm, PointKind::Extrapolated, plane);
  }
  const int top_plane = static_cast<int>(out_.planes.size()) - 1;
  for (const auto& c : levels.back().contours)
    add_cap_grid(c, levels.back().position_mm, top_plane);
  return true;
}

void PointSetBuilder::add_cap_grid(const Polygon2& c, double s, int plane) {
  const double h = params_.cap_grid_mm > 0 ? params_.cap_grid_mm : spacing_;
  Vector2d lo = c[0], hi = c[0];
  bounds_of({c}, lo, hi);
  for (double y = lo.y() + 0.5 * h; y < hi.y(); y += h)
    for (double x = lo.x() + 0.5 * h; x < hi.x(); x += h)
      if (point_in_polygon(Vector2d(x, y), c) && distance_to_boundary(Vector2d(x, y), c) > 0.3 * h)
        add_point(Vector2d(x, y), s, PointKind::Extrapolated, plane);
}

void PointSetBuilder::add_long_axis() {
  out_.long_axis = stack_.long_axis;
  for (const auto& sec : out_.long_axis) {
    for (const auto& p : sec.drawn_points) {
      out_.points.push_back(p);
      out_.kinds.push_back(PointKind::Measured);
      out_.plane_of_point.push_back(kLongAxisPointPlane);
    }
    for (const auto& p : sec.chord_points) {
      out_.points.push_back(p);
      out_.kinds.push_back(PointKind::Extrapolated);
      out_.plane_of_point.push_back(kLongAxisPointPlane);
    }
  }
}

bool PointSetBuilder::base_is_first() const {
  if (params_.base_end == BaseEnd::First) return true;
  if (params_.base_end == BaseEnd::Last) return false;
  auto layer_area = [&](std::size_t k) {
    double a = 0;
    for (const auto& c : layers_[k].contours) a += signed_area(c);
    return a;
  };
  const std::size_t K = K_;
  return layer_area(0) + (K > 2 ? layer_area(1) : 0) >=
         layer_area(K - 1) + (K > 2 ? layer_area(K - 2) : 0);
}

void PointSetBuilder::add_measured_layers() {
  for (std::size_t k = 0; k < K_; ++k) {
    const auto& drawn = layers_[k].drawn();
    const int plane = add_plane(layers_[k].position_mm, drawn, true);
    for (const auto& c : drawn)
      add_contour_points(c, layers_[k].position_mm, PointKind::Measured, plane);
  }
}

void PointSetBuilder::check_finite() const {
  for (std::size_t i = 0; i < out_.points.size(); ++i)
    if (!out_.points[i].allFinite())
      throw AlgorithmError("group " + stack_.group + ": dense point " + std::to_string(i) + " (" +
                           (out_.kinds[i] == PointKind::Measured       ? "measured"
                            : out_.kinds[i] == PointKind::Interpolated ? "interpolated"
                                                                       : "extrapolated") +
                           ") is not finite");
}

DensePointSet build_point_set(const ContourStack& stack, const PointSetParams& params) {
  if (stack.layers.size() < 2)
    throw InvalidInputError(
        "group " + stack.group + ": " + std::to_string(stack.layers.size()) +
        " contoured slice(s); at least two parallel slices are needed for a 3D reconstruction");
  validate(params);
  return PointSetBuilder(stack, params).run();
}

PointSetStats point_set_stats(const ContourStack& stack, const DensePointSet& points) {
  PointSetStats s;
  s.layers = static_cast<int>(stack.layers.size());
  s.points = static_cast<int>(points.points.size());
  s.cut_planes = static_cast<int>(points.cut_planes.size());
  for (const auto& gap : points.gaps) s.plane_cut_gaps += gap.plane_cut_interpolated;
  s.long_axis_sections = static_cast<int>(points.long_axis.size());
  s.base_from_long_axis = points.base_from_long_axis;
  s.apex_from_long_axis = points.apex_from_long_axis;
  s.base_landmarks = points.base_landmarks;
  s.has_apex = points.has_apex;
  return s;
}

}  // namespace rvbench::recon
