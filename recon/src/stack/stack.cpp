#include "stack/stack.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "rvbench/errors.h"
#include "rvbench/image_geometry.h"
#include "rvbench/iso_contour.h"
#include "rvbench/json_fields.h"

namespace rvbench::recon {
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {
std::string format_mm(double mm) {
  std::ostringstream os;
  os << mm;
  return os.str();
}
}  // namespace

std::string group_label(const ContourStack& stack) {
  if (stack.structures.empty() || stack.structures.size() == stack.group_structures.size())
    return stack.group;
  std::string present;
  for (const auto& s : stack.group_structures)
    if (std::find(stack.structures.begin(), stack.structures.end(), s) != stack.structures.end())
      present += (present.empty() ? "" : ", ") + s;
  return stack.group + " (contours: " + present + ")";
}

ContourStack build_stack(const Frame& frame, const StructureGroup& group, const std::string& source,
                         const StackParams& params) {
  validate(params);
  ContourStack stack;
  stack.group = group.name;
  stack.group_structures = group.structures;
  auto in_group = [&](const std::string& s) {
    return std::find(group.structures.begin(), group.structures.end(), s) != group.structures.end();
  };
  bool have_frame = false;
  const double cos_tol = std::cos(params.parallel_tolerance_deg * std::numbers::pi / 180.0);
  for (const auto& slice : frame.slices) {
    if (slice.view != SliceView::ShortAxis) continue;
    const std::string at =
        "'" + source + "': frame " + std::to_string(frame.index) + ", slice '" + slice.id + "'";
    std::vector<std::pair<std::string, Polygon2>> contours;
    std::vector<Polygon2> measured;
    for (std::size_t c = 0; c < slice.contours.size(); ++c) {
      const auto& contour = slice.contours[c];
      if (!in_group(contour.structure)) continue;
      if (std::find(stack.structures.begin(), stack.structures.end(), contour.structure) ==
          stack.structures.end())
        stack.structures.push_back(contour.structure);
      const std::string cat =
          at + ", contour " + std::to_string(c) + " (" + contour.structure + ")";
      std::vector<Vector3d> patient;
      for (const auto& px : contour.points_px) {
        if (!px.allFinite()) throw InvalidInputError(cat + ": a point is not finite");
        patient.push_back(pixel_to_patient(slice.geometry, px));
      }
      if (!have_frame) {
        stack.normal = slice.geometry.normal();
        stack.u = slice.geometry.row_direction.normalized();
        stack.v = stack.normal.cross(stack.u);
        stack.origin = slice.geometry.image_position_patient;
        stack.slice_thickness_mm = slice.geometry.slice_thickness_mm;
        have_frame = true;
      }
      const double cosang = std::abs(slice.geometry.normal().dot(stack.normal));
      if (cosang < cos_tol)
        throw InvalidInputError(
            at + ": slice is not parallel to the short-axis stack (" +
            std::to_string(std::acos(std::min(1.0, cosang)) * 180 / std::numbers::pi) +
            " deg from its normal)");
      Polygon2 poly;
      for (const auto& p : patient) {
        const Vector3d d = p - stack.origin;
        poly.emplace_back(d.dot(stack.u), d.dot(stack.v));
      }
      const double thin_mm = std::max(params.duplicate_tolerance_mm, params.min_point_spacing_mm);
      poly = remove_duplicate_points(poly, thin_mm);
      if (poly.size() < 3)
        throw InvalidInputError(cat + ": fewer than 3 distinct points (at least " +
                                format_mm(thin_mm) + " mm apart)");
      const auto [i, j] = find_self_intersection(poly);
      if (i >= 0) {
        if (!params.repair_self_intersections)
          throw InvalidInputError(cat + ": the contour intersects itself (edges " +
                                  std::to_string(i) + " and " + std::to_string(j) + ")");
        poly = enclosed_region_outline(poly);
        if (poly.size() < 3)
          throw InvalidInputError(cat + ": the self-intersecting contour encloses no region");
        stack.warnings.push_back(cat + ": the contour intersects itself (edges " +
                                 std::to_string(i) + " and " + std::to_string(j) +
                                 "); replaced by the outline of the region it encloses");
      }
      const double area = signed_area(poly);
      if (std::abs(area) < 1e-6)
        throw InvalidInputError(cat + ": the contour encloses no area (collinear points)");
      if (area < 0) std::reverse(poly.begin(), poly.end());
      measured.push_back(poly);
      contours.emplace_back(contour.structure, resample_spacing(poly, params.resample_spacing_mm));
    }
    if (contours.empty()) continue;
    for (std::size_t a = 0; a < contours.size(); ++a)
      for (std::size_t b = a + 1; b < contours.size(); ++b)
        if (contours[a].first == contours[b].first && regions_overlap(measured[a], measured[b]))
          throw InvalidInputError(at + ": two overlapping " + contours[a].first +
                                  " contours on one slice (one region per structure is expected)");
    // Position along the normal from the slice's own geometry (all points lie in its plane).
    StackLayer layer;
    layer.position_mm = stack.normal.dot(slice.geometry.image_position_patient - stack.origin);
    layer.slice_id = slice.id;
    for (auto& [s, poly] : contours) layer.contours.push_back(std::move(poly));
    layer.measured = std::move(measured);
    stack.layers.push_back(std::move(layer));
  }
  std::sort(stack.layers.begin(), stack.layers.end(),
            [](const StackLayer& a, const StackLayer& b) { return a.position_mm < b.position_mm; });
  for (std::size_t k = 1; k < stack.layers.size(); ++k)
    if (stack.layers[k].position_mm - stack.layers[k - 1].position_mm < 1e-3)
      throw InvalidInputError("'" + source + "': frame " + std::to_string(frame.index) +
                              ": slices '" + stack.layers[k - 1].slice_id + "' and '" +
                              stack.layers[k].slice_id + "' lie in the same plane");
  stack.long_axis = build_long_axis_sections(frame, group, stack, source, params, stack.warnings);
  stack.base_landmarks = base_landmarks(frame, group, stack, source, params, stack.warnings);
  return stack;
}

}  // namespace rvbench::recon
