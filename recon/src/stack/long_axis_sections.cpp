#include "stack/long_axis_sections.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "rvbench/errors.h"
#include "rvbench/image_geometry.h"
#include "rvbench/iso_contour.h"
#include "stack/stack.h"

namespace rvbench::recon {
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

std::string format_number(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

// Points along an open polyline at (about) `spacing` of arc length, both
// ends included.
std::vector<Vector2d> resample_open(const Polygon2& line, double spacing) {
  std::vector<double> arc(line.size(), 0.0);
  for (std::size_t i = 1; i < line.size(); ++i)
    arc[i] = arc[i - 1] + (line[i] - line[i - 1]).norm();
  const double total = arc.back();
  const int count = std::max(1, static_cast<int>(std::lround(total / spacing)));
  std::vector<Vector2d> out;
  std::size_t seg = 0;
  for (int k = 0; k <= count; ++k) {
    const double s = total * k / count;
    while (seg + 2 < line.size() && arc[seg + 1] <= s) ++seg;
    const double len = arc[seg + 1] - arc[seg];
    const double t = len > 0 ? std::clamp((s - arc[seg]) / len, 0.0, 1.0) : 0.0;
    out.push_back(line[seg] + t * (line[seg + 1] - line[seg]));
  }
  return out;
}

// The short-axis contours' bounding box in the stack's (u, v, normal) frame.
struct Box {
  Vector3d lo = Vector3d::Constant(1e300), hi = Vector3d::Constant(-1e300);
  void add(const Vector3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  double distance(const Box& o) const {
    const Vector3d gap = (o.lo - hi).cwiseMax(lo - o.hi).cwiseMax(0.0);
    return gap.norm();
  }
};

// One long-axis contour in its section's plane: thinned like the short-axis
// contours (an open polyline keeps both ends), its region (the polygon, a
// self-intersecting one repaired), its drawn and chord points. Returns false
// (with a warning) when it encloses no area.
bool add_section_contour(const Slice& slice, const Contour& contour, const std::string& cat,
                         const StackParams& params, LongAxisSection& sec,
                         std::vector<std::string>& warnings) {
  const double thin_mm = std::max(params.duplicate_tolerance_mm, params.min_point_spacing_mm);
  Polygon2 poly;
  for (const auto& px : contour.points_px) {
    if (!px.allFinite()) throw InvalidInputError(cat + ": a point is not finite");
    poly.push_back(sec.in_plane(pixel_to_patient(slice.geometry, px)));
  }
  // The closing duplicate rule of remove_duplicate_points would drop an
  // open polyline's end lying near the other.
  Polygon2 thinned;
  for (const auto& q : poly)
    if (thinned.empty() || (q - thinned.back()).norm() > thin_mm) thinned.push_back(q);
  if (contour.closed) thinned = remove_duplicate_points(thinned, thin_mm);
  if (thinned.size() < 3)
    throw InvalidInputError(cat + ": fewer than 3 distinct points (at least " +
                            format_number(thin_mm) + " mm apart)");
  Polygon2 region = thinned;
  const auto [i, j] = find_self_intersection(region);
  if (i >= 0) {
    const std::string what =
        cat + ": the contour" + std::string(contour.closed ? "" : ", closed by its chord,") +
        " intersects itself (edges " + std::to_string(i) + " and " + std::to_string(j) + ")";
    if (!params.repair_self_intersections) throw InvalidInputError(what);
    region = enclosed_region_outline(region);
    warnings.push_back(what + "; replaced by the outline of the region it encloses");
  }
  if (region.size() < 3 || std::abs(signed_area(region)) < 1e-6) {
    warnings.push_back(cat + ": the contour encloses no area; not used");
    return false;
  }
  sec.regions.push_back(region);
  auto to_patient = [&](const Eigen::Vector2d& w) {
    return sec.origin + sec.u * w.x() + sec.v * w.y();
  };
  if (contour.closed) {
    for (const auto& w : resample_spacing(thinned, params.resample_spacing_mm))
      sec.drawn_points.push_back(to_patient(w));
    return true;
  }
  for (const auto& w : resample_open(thinned, params.resample_spacing_mm))
    sec.drawn_points.push_back(to_patient(w));
  const Polygon2 chord{thinned.back(), thinned.front()};
  const auto on_chord = resample_open(chord, params.resample_spacing_mm);
  for (std::size_t k = 1; k + 1 < on_chord.size(); ++k)
    sec.chord_points.push_back(to_patient(on_chord[k]));
  return true;
}

}  // namespace

std::vector<LongAxisSection> build_long_axis_sections(
    const Frame& frame, const StructureGroup& group, const ContourStack& stack,
    const std::string& source, const StackParams& params, std::vector<std::string>& warnings) {
  std::vector<LongAxisSection> out;
  if (!params.long_axis || stack.layers.empty()) return out;
  auto in_group = [&](const std::string& s) {
    return std::find(group.structures.begin(), group.structures.end(), s) != group.structures.end();
  };
  auto to_stack = [&](const Vector3d& p) {
    const Vector3d d = p - stack.origin;
    return Vector3d(d.dot(stack.u), d.dot(stack.v), d.dot(stack.normal));
  };
  Box sa_box;
  for (const auto& layer : stack.layers)
    for (const auto& c : layer.drawn())
      for (const auto& w : c) sa_box.add(Vector3d(w.x(), w.y(), layer.position_mm));
  const double cos_limit = std::cos(params.long_axis_min_angle_deg * std::numbers::pi / 180.0);
  for (const auto& slice : frame.slices) {
    if (slice.view != SliceView::LongAxis) continue;
    bool any = false;
    for (const auto& c : slice.contours) any = any || in_group(c.structure);
    if (!any) continue;
    const std::string at =
        "'" + source + "': frame " + std::to_string(frame.index) + ", slice '" + slice.id + "'";
    LongAxisSection sec;
    sec.slice_id = slice.id;
    sec.origin = slice.geometry.image_position_patient;
    sec.normal = slice.geometry.normal();
    sec.u = slice.geometry.row_direction.normalized();
    sec.v = sec.normal.cross(sec.u);
    const double cosang = std::abs(sec.normal.dot(stack.normal));
    if (cosang > cos_limit) {
      warnings.push_back(at + ": a long-axis slice " +
                         format_number(std::acos(std::min(1.0, cosang)) * 180 / std::numbers::pi) +
                         " deg from the short-axis planes (less than " +
                         format_number(params.long_axis_min_angle_deg) +
                         "); not used in the reconstruction of group " + group.name);
      continue;
    }
    Box box;
    for (std::size_t ci = 0; ci < slice.contours.size(); ++ci) {
      const Contour& contour = slice.contours[ci];
      if (!in_group(contour.structure)) continue;
      const std::string cat =
          at + ", contour " + std::to_string(ci) + " (" + contour.structure + ")";
      if (!add_section_contour(slice, contour, cat, params, sec, warnings)) continue;
      for (const auto& w : sec.regions.back())
        box.add(to_stack(sec.origin + sec.u * w.x() + sec.v * w.y()));
    }
    if (sec.regions.empty()) continue;
    const double gap = box.distance(sa_box);
    if (gap > params.long_axis_max_gap_mm) {
      warnings.push_back(at + ": its long-axis contours come no nearer than " +
                         format_number(std::round(gap * 10) / 10) +
                         " mm to the short-axis contours of group " + group.name + " (more than " +
                         format_number(params.long_axis_max_gap_mm) +
                         "); not used in the reconstruction");
      continue;
    }
    out.push_back(std::move(sec));
  }
  return out;
}

std::vector<BaseLandmark> base_landmarks(const Frame& frame, const StructureGroup& group,
                                         const ContourStack& stack, const std::string& source,
                                         const StackParams& params,
                                         std::vector<std::string>& warnings) {
  std::vector<BaseLandmark> out;
  if (!params.long_axis || stack.layers.empty()) return out;
  if (std::find(group.structures.begin(), group.structures.end(),
                params.base_landmarks_structure) == group.structures.end())
    return out;
  for (const auto& slice : frame.slices)
    for (const auto& l : slice.landmarks) {
      if (std::find(params.base_landmarks.begin(), params.base_landmarks.end(), l.name) ==
          params.base_landmarks.end())
        continue;
      const Vector3d p = pixel_to_patient(slice.geometry, l.point_px);
      double nearest = std::numeric_limits<double>::infinity();
      for (const auto& layer : stack.layers)
        for (const auto& c : layer.drawn())
          for (const auto& w : c)
            nearest = std::min(nearest, (stack.to_patient(w, layer.position_mm) - p).norm());
      for (const auto& sec : stack.long_axis)
        for (const auto& q : sec.drawn_points) nearest = std::min(nearest, (q - p).norm());
      if (nearest > params.base_landmark_max_distance_mm) {
        warnings.push_back(
            "'" + source + "': frame " + std::to_string(frame.index) + ", slice '" + slice.id +
            "', landmark " + l.name + ": " + format_number(std::round(nearest * 10) / 10) +
            " mm from every contour of group " + group.name + " (more than " +
            format_number(params.base_landmark_max_distance_mm) + "); not used to bound the base");
        continue;
      }
      out.push_back({l.name, slice.id, p});
    }
  return out;
}

}  // namespace rvbench::recon
