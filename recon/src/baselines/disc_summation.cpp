#include "recon/baselines/disc_summation.h"

#include <algorithm>
#include <cmath>

#include "rvbench/errors.h"
#include "rvbench/iso_contour.h"
#include "rvbench/polygon.h"

namespace rvbench::recon {

double contour_area_mm2(const Contour& c, const SliceGeometry& g) {
  double a = 0;
  const std::size_t n = c.points_px.size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = c.points_px[i];
    const auto& q = c.points_px[(i + 1) % n];
    a += p.x() * q.y() - p.y() * q.x();
  }
  // (i, j) scale by (column spacing, row spacing) = (PixelSpacing[1], PixelSpacing[0]).
  return 0.5 * std::abs(a) * g.pixel_spacing[0] * g.pixel_spacing[1];
}

namespace {
// The contour's area, of its repaired outline where it intersects itself.
double region_area_mm2(const Contour& c, const SliceGeometry& g,
                       const DiscSummationParams& params) {
  if (params.repair_self_intersections) {
    Polygon2 mm;
    for (const auto& p : c.points_px)
      mm.emplace_back(p.x() * g.pixel_spacing[1], p.y() * g.pixel_spacing[0]);
    mm = remove_duplicate_points(mm, params.duplicate_tolerance_mm);
    if (mm.size() >= 3 && find_self_intersection(mm).first >= 0) {
      const Polygon2 outline = enclosed_region_outline(mm);
      return outline.empty() ? 0.0 : signed_area(outline);
    }
  }
  return contour_area_mm2(c, g);
}
}  // namespace

DiscSummationResult disc_summation_volume(const Frame& frame, const DiscSummationParams& params) {
  DiscSummationResult r;
  std::vector<double> locations;
  double area_sum = 0;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> origins;
  for (const auto& s : frame.slices) {
    if (s.view != SliceView::ShortAxis) continue;
    double area = 0;
    for (const auto& c : s.contours)
      if (std::find(params.structures.begin(), params.structures.end(), c.structure) !=
          params.structures.end())
        area += region_area_mm2(c, s.geometry, params);
    if (area <= 0) continue;
    area_sum += area;
    ++r.contoured_slices;
    if (normal.isZero()) normal = s.geometry.normal();
    origins.push_back(s.geometry.image_position_patient);
  }
  if (r.contoured_slices == 0)
    throw InvalidInputError("disc summation: frame " + std::to_string(frame.index) +
                            " has no contoured short-axis slice");
  double spacing = params.slice_spacing_mm;
  if (spacing <= 0) {
    std::vector<double> s;
    for (const auto& o : origins) s.push_back(normal.dot(o));
    std::sort(s.begin(), s.end());
    std::vector<double> gaps;
    for (std::size_t k = 1; k < s.size(); ++k)
      if (s[k] - s[k - 1] > 1e-3) gaps.push_back(s[k] - s[k - 1]);
    if (!gaps.empty()) {
      std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
      spacing = gaps[gaps.size() / 2];
    } else {
      for (const auto& sl : frame.slices)
        if (sl.geometry.slice_thickness_mm > 0) spacing = sl.geometry.slice_thickness_mm;
    }
  }
  if (!(spacing > 0))
    throw InvalidInputError("disc summation: frame " + std::to_string(frame.index) +
                            ": no slice spacing can be determined");
  r.slice_spacing_mm = spacing;
  r.volume_ml = area_sum * spacing / 1000.0;
  return r;
}

}  // namespace rvbench::recon

#include <map>
#include <set>

namespace rvbench::recon {

std::vector<int> incomplete_frames(const ContourSet& set,
                                   const std::vector<std::string>& structures) {
  std::map<int, std::set<std::string>> contoured;
  std::map<std::string, double> position;  // along the stack normal, per slice id
  std::vector<int> order;
  for (const auto& f : set.frames) {
    order.push_back(f.index);
    auto& ids = contoured[f.index];
    for (const auto& s : f.slices) {
      if (s.view != SliceView::ShortAxis) continue;
      const Eigen::Vector3d n = s.geometry.row_direction.cross(s.geometry.column_direction);
      if (!position.count(s.id)) position[s.id] = n.dot(s.geometry.image_position_patient);
      for (const auto& c : s.contours)
        if (std::find(structures.begin(), structures.end(), c.structure) != structures.end())
          ids.insert(s.id);
    }
  }
  std::sort(order.begin(), order.end());
  std::vector<int> out;
  if (order.size() < 3) return out;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto& prev = contoured[order[(k + order.size() - 1) % order.size()]];
    const auto& next = contoured[order[(k + 1) % order.size()]];
    const auto& here = contoured[order[k]];
    double lo = 1e300, hi = -1e300;
    for (const auto& id : here) {
      lo = std::min(lo, position[id]);
      hi = std::max(hi, position[id]);
    }
    int below = 0, above = 0, inside = 0;
    for (const auto& id : prev)
      if (next.count(id) && !here.count(id)) {
        const double p = position[id];
        (here.empty() || (p > lo && p < hi) ? inside : p <= lo ? below : above)++;
      }
    if (inside > 0 || below > 1 || above > 1) out.push_back(order[k]);
  }
  return out;
}

}  // namespace rvbench::recon
