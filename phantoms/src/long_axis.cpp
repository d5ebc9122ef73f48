#include "phantoms/long_axis.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "phantoms/noise.h"
#include "rvbench/errors.h"
#include "rvbench/polygon.h"

namespace rvbench::phantoms {
using Eigen::Vector3d;

namespace {

Plane plane_of(const SliceGeometry& g) {
  Plane p;
  p.normal = g.normal();
  p.origin = g.image_position_patient;
  p.u = g.row_direction;
  p.v = g.column_direction;
  return p;
}

// Area and area centroid of a section's loops (holes, clockwise, count negative).
std::pair<double, Vector3d> section_centroid(const Shape& shape, const SliceGeometry& g) {
  const Plane p = plane_of(g);
  double area = 0;
  Eigen::Vector2d moment(0, 0);
  for (const auto& loop : shape.section(p, 1.0)) {
    Polygon2 q;
    for (const auto& x : loop.points)
      q.emplace_back((x - p.origin).dot(p.u), (x - p.origin).dot(p.v));
    const double a = signed_area(q);
    if (std::abs(a) < 1e-12) continue;  // area_centroid needs an area
    area += a;
    moment += a * area_centroid(q);
  }
  if (std::abs(area) < 1e-9) return {0, p.origin};
  const Eigen::Vector2d c = moment / area;
  return {std::abs(area), p.origin + c.x() * p.u + c.y() * p.v};
}

}  // namespace

std::vector<LongAxisPlane> plan_long_axis_planes(const Shape& ed,
                                                 const std::vector<SliceGeometry>& stack,
                                                 const AcquisitionParams& a,
                                                 const LongAxisParams& params, std::uint64_t seed,
                                                 int subject) {
  if (stack.empty()) throw InvalidInputError("long axis: no short-axis stack to plan on");
  if (!(params.shift_sd_mm >= 0) || !(params.through_plane_sd_mm >= 0) ||
      !std::isfinite(params.shift_sd_mm) || !std::isfinite(params.through_plane_sd_mm))
    throw InvalidInputError("long axis: shift SDs must be finite and >= 0");
  for (std::size_t i = 0; i < params.angles_deg.size(); ++i) {
    if (!std::isfinite(params.angles_deg[i]))
      throw InvalidInputError("long axis: angle " + std::to_string(i) + " is not finite");
    for (std::size_t j = 0; j < i; ++j) {
      const double d = std::remainder(params.angles_deg[i] - params.angles_deg[j], 180.0);
      if (std::abs(d) < 1.0)
        throw InvalidInputError("long axis: planes " + std::to_string(j) + " and " +
                                std::to_string(i) + " are less than 1 deg apart (one plane)");
    }
  }
  // The axis: the stack normal through the centroid of the largest section.
  const SliceGeometry& first = stack.front();
  const Vector3d n = first.normal();
  double best = -1;
  Vector3d centre = first.image_position_patient;
  for (const auto& g : stack) {
    const auto [area, c] = section_centroid(ed, g);
    if (area > best) best = area, centre = c;
  }
  const auto [lo, hi] = ed.extent_along(n);
  centre += (0.5 * (lo + hi) - centre.dot(n)) * n;
  const double dx = a.pixel_spacing_mm[1], dy = a.pixel_spacing_mm[0];
  std::vector<LongAxisPlane> out;
  for (std::size_t k = 0; k < params.angles_deg.size(); ++k) {
    const double t = params.angles_deg[k] * std::numbers::pi / 180;
    const Vector3d d =
        (std::cos(t) * first.row_direction + std::sin(t) * first.column_direction).normalized();
    LongAxisPlane p;
    auto& g = p.geometry;
    g.row_direction = d;
    g.column_direction = n;  // down the image: from the base toward the apex
    g.pixel_spacing = a.pixel_spacing_mm;
    g.slice_thickness_mm = a.slice_thickness_mm;
    g.image_position_patient =
        centre - d * dx * (a.columns - 1) / 2.0 - n * dy * (a.rows - 1) / 2.0;
    g.slice_location_mm = 0;
    // The breath-hold offset: three draws in a fixed order (in-plane along
    // the rows, along the columns, across), the same in every frame.
    std::mt19937_64 rng(derive_seed(seed, {5, static_cast<std::uint64_t>(subject), k}));
    const double along_rows = params.shift_sd_mm * standard_normal(rng);
    const double along_columns = params.shift_sd_mm * standard_normal(rng);
    const double across = params.through_plane_sd_mm * standard_normal(rng);
    p.offset_mm =
        along_rows * g.row_direction + along_columns * g.column_direction + across * g.normal();
    out.push_back(p);
  }
  return out;
}

std::vector<Slice> acquire_long_axis(const Shape& shape, const std::vector<LongAxisPlane>& planes,
                                     const AcquisitionParams& a) {
  std::vector<Slice> out;
  for (std::size_t k = 0; k < planes.size(); ++k) {
    Eigen::Affine3d move = Eigen::Affine3d::Identity();
    move.translation() = planes[k].offset_mm;
    const auto moved = shape.transformed(move);
    auto slices = acquire_contours(*moved, {planes[k].geometry}, a, "lax", /*keep_holes=*/true);
    Slice s = std::move(slices.front());
    char id[32];
    std::snprintf(id, sizeof id, "lax-%02zu", k);  // plane k, not the first of one
    s.id = id;
    s.view = SliceView::LongAxis;
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace rvbench::phantoms
