#include "phantoms/acquisition.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "rvbench/errors.h"
#include "rvbench/image_geometry.h"
#include "rvbench/iso_contour.h"
#include "rvbench/polygon.h"

namespace rvbench::phantoms {
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

Plane plane_of(const SliceGeometry& g, double depth_mm = 0) {
  Plane p;
  p.normal = g.normal();
  p.origin = g.image_position_patient + depth_mm * p.normal;
  p.u = g.row_direction;
  p.v = g.column_direction;
  return p;
}

void check_in_matrix(const std::vector<Vector2d>& pts, const AcquisitionParams& p,
                     const std::string& id) {
  for (const auto& q : pts)
    if (q.x() < 0 || q.y() < 0 || q.x() > p.columns - 1 || q.y() > p.rows - 1)
      throw AlgorithmError("acquisition: the section on slice '" + id + "' leaves the " +
                           std::to_string(p.columns) + "x" + std::to_string(p.rows) +
                           " image matrix; enlarge rows/columns");
}

}  // namespace

std::vector<double> slab_coverage(const Shape& shape, const SliceGeometry& g,
                                  const AcquisitionParams& p, const std::string& id) {
  const int cols = p.columns, rows = p.rows;
  std::vector<double> coverage(static_cast<std::size_t>(cols) * rows, 0.0);
  const int depths = p.raster_depth_samples, subrows = p.raster_subrows;
  const double weight = 1.0 / (static_cast<double>(depths) * subrows);
  bool any = false;
  for (int m = 0; m < depths; ++m) {
    const double depth = ((m + 0.5) / depths - 0.5) * g.slice_thickness_mm;
    const auto loops3 = shape.section(plane_of(g, depth), 0.25);
    std::vector<std::vector<Vector2d>> loops;
    for (const auto& l : loops3) {
      std::vector<Vector2d> px;
      for (const auto& q : l.points) px.push_back(patient_to_pixel(g, q));
      check_in_matrix(px, p, id);
      loops.push_back(std::move(px));
    }
    if (loops.empty()) continue;
    any = true;
    double ymin = 1e300, ymax = -1e300;
    for (const auto& l : loops)
      for (const auto& q : l) {
        ymin = std::min(ymin, q.y());
        ymax = std::max(ymax, q.y());
      }
    const int j0 = std::max(0, static_cast<int>(std::floor(ymin)) - 1);
    const int j1 = std::min(rows - 1, static_cast<int>(std::ceil(ymax)) + 1);
    std::vector<double> xs;
    for (int j = j0; j <= j1; ++j) {
      for (int s = 0; s < subrows; ++s) {
        const double y = j - 0.5 + (s + 0.5) / subrows;
        xs.clear();
        for (const auto& l : loops)
          for (std::size_t e = 0; e < l.size(); ++e) {
            const Vector2d& a = l[e];
            const Vector2d& b = l[(e + 1) % l.size()];
            if ((a.y() > y) != (b.y() > y))
              xs.push_back(a.x() + (y - a.y()) * (b.x() - a.x()) / (b.y() - a.y()));
          }
        std::sort(xs.begin(), xs.end());
        for (std::size_t k = 0; k + 1 < xs.size(); k += 2) {
          const double x0 = xs[k], x1 = xs[k + 1];
          const int i0 = std::max(0, static_cast<int>(std::floor(x0 + 0.5)));
          const int i1 = std::min(cols - 1, static_cast<int>(std::floor(x1 + 0.5)));
          for (int i = i0; i <= i1; ++i) {
            const double overlap = std::min(x1, i + 0.5) - std::max(x0, i - 0.5);
            if (overlap > 0) coverage[static_cast<std::size_t>(j) * cols + i] += overlap * weight;
          }
        }
      }
    }
  }
  if (!any) coverage.clear();
  return coverage;
}

namespace {

std::vector<Contour> rasterised_contours(const Shape& shape, const SliceGeometry& g,
                                         const AcquisitionParams& p, const std::string& id,
                                         bool keep_holes) {
  std::vector<Contour> out;
  std::vector<double> coverage = slab_coverage(shape, g, p, id);
  if (coverage.empty()) return out;
  // Trace the 50 % iso-line of the slab coverage, in pixel units.
  ScalarGrid2 grid;
  grid.nx = p.columns;
  grid.ny = p.rows;
  grid.values = std::move(coverage);
  for (auto& loop : iso_contours(grid, 0.5, false, 0.25)) {  // sub-pixel specks dropped
    if (signed_area(loop) < 0 && !keep_holes)
      throw AlgorithmError("acquisition: the rasterised section on slice '" + id +
                           "' has a hole, which closed contours cannot represent (area " +
                           std::to_string(signed_area(loop)) + " px^2, " +
                           std::to_string(loop.size()) + " points)");
    out.push_back({p.structure, std::move(loop)});
  }
  return out;
}

}  // namespace

std::vector<SliceGeometry> plan_short_axis_stack(const Shape& shape, const AcquisitionParams& p) {
  if (!(p.slice_thickness_mm > 0))
    throw InvalidInputError("acquisition: slice_thickness_mm must be > 0");
  if (!(p.slice_gap_mm >= 0)) throw InvalidInputError("acquisition: slice_gap_mm must be >= 0");
  if (!(p.pixel_spacing_mm.minCoeff() > 0) || !p.pixel_spacing_mm.allFinite())
    throw InvalidInputError("acquisition: pixel spacing must be finite and > 0");
  if (p.rows < 8 || p.columns < 8)
    throw InvalidInputError("acquisition: the image matrix must be at least 8x8");
  // Upper bounds keep a typo from asking for terabytes: a clinical matrix is
  // at most 1024 x 1024 and a stack at most a few dozen slices.
  if (p.rows > 4096 || p.columns > 4096)
    throw InvalidInputError("acquisition: the image matrix may be at most 4096x4096 (rows " +
                            std::to_string(p.rows) + ", columns " + std::to_string(p.columns) +
                            ")");
  if (p.slice_count < 0 || p.slice_count > 1000)
    throw InvalidInputError("acquisition: slice_count must be between 0 and 1000, got " +
                            std::to_string(p.slice_count));
  if (p.mode == ContourMode::Rasterised && (p.raster_subrows > 64 || p.raster_depth_samples > 64))
    throw InvalidInputError("acquisition: raster sampling counts may be at most 64");
  if (p.mode == ContourMode::Exact && !(p.contour_spacing_mm > 0))
    throw InvalidInputError("acquisition: contour_spacing_mm must be > 0");
  if (p.mode == ContourMode::Rasterised && (p.raster_subrows < 1 || p.raster_depth_samples < 1))
    throw InvalidInputError("acquisition: raster sampling counts must be >= 1");
  if (!(std::abs(p.stack_tilt_deg) < 60))
    throw InvalidInputError("acquisition: |stack_tilt_deg| must be < 60");

  Vector3d n = shape.long_axis();
  if (p.stack_tilt_deg != 0) {
    const Vector3d about = Plane::from_normal(Vector3d::Zero(), n).u;
    n = Eigen::AngleAxisd(p.stack_tilt_deg * std::numbers::pi / 180.0, about) * n;
  }
  const auto [smin, smax] = shape.extent_along(n);
  const double h = p.slice_thickness_mm + p.slice_gap_mm;
  const int count = p.slice_count > 0
                        ? p.slice_count
                        : static_cast<int>(std::ceil((smax - smin - p.stack_offset_mm) / h)) + 1;
  if (count < 1)
    throw InvalidInputError("acquisition: the stack offset places every slice beyond the apex");
  const Plane basis = Plane::from_normal(Vector3d::Zero(), n);
  // Image centre: on the line through the apex along the stack normal.
  const Vector3d apex = shape.apex();
  const double dx = p.pixel_spacing_mm[1], dy = p.pixel_spacing_mm[0];
  std::vector<SliceGeometry> stack;
  bool hits = false;
  for (int k = 0; k < count; ++k) {
    const double s = smin + (k + 0.5) * h + p.stack_offset_mm;
    const Vector3d centre = apex + (s - apex.dot(n)) * n;
    SliceGeometry g;
    g.row_direction = basis.u;
    g.column_direction = basis.v;
    g.pixel_spacing = p.pixel_spacing_mm;
    g.slice_thickness_mm = p.slice_thickness_mm;
    g.slice_location_mm = s;
    g.image_position_patient =
        centre - basis.u * dx * (p.columns - 1) / 2.0 - basis.v * dy * (p.rows - 1) / 2.0;
    if (shape.section_area_mm2(plane_of(g)) > 0) hits = true;
    stack.push_back(g);
  }
  if (!hits)
    throw InvalidInputError(
        "acquisition: no planned slice intersects the shape (check stack_offset_mm)");
  return stack;
}

std::vector<Slice> acquire_contours(const Shape& shape, const std::vector<SliceGeometry>& stack,
                                    const AcquisitionParams& p, const std::string& id_prefix,
                                    bool keep_holes) {
  std::vector<Slice> out;
  for (std::size_t k = 0; k < stack.size(); ++k) {
    Slice slice;
    char id[32];  // room for any size_t: g++ 12 warns of truncation otherwise
    std::snprintf(id, sizeof id, "-%02zu", k);
    slice.id = id_prefix + id;
    slice.geometry = stack[k];
    if (p.mode == ContourMode::Exact) {
      for (const auto& loop : shape.section(plane_of(stack[k]), p.contour_spacing_mm)) {
        if (loop.exact_signed_area_mm2 < 0 && !keep_holes)
          throw AlgorithmError("acquisition: the section on slice '" + slice.id +
                               "' has a hole, which closed contours cannot represent");
        Contour c;
        c.structure = p.structure;
        for (const auto& q : loop.points) c.points_px.push_back(patient_to_pixel(stack[k], q));
        check_in_matrix(c.points_px, p, slice.id);
        slice.contours.push_back(std::move(c));
      }
    } else {
      slice.contours = rasterised_contours(shape, stack[k], p, slice.id, keep_holes);
    }
    out.push_back(std::move(slice));
  }
  return out;
}

LabelVolume acquire_label_volume(const std::vector<const Shape*>& frames,
                                 const std::vector<SliceGeometry>& stack,
                                 const AcquisitionParams& p, std::int32_t label) {
  if (frames.empty() || stack.empty()) throw InvalidInputError("label map: no frames or no slices");
  if (label == 0) throw InvalidInputError("label map: label 0 is the background");
  LabelVolume v;
  v.size = {p.columns, p.rows, static_cast<int>(stack.size())};
  v.frames = static_cast<int>(frames.size());
  const SliceGeometry& g0 = stack.front();
  // Slices are equally spaced along one normal (plan_short_axis_stack).
  const Vector3d step = stack.size() > 1
                            ? Vector3d(stack[1].image_position_patient - g0.image_position_patient)
                            : Vector3d(g0.normal() * g0.slice_thickness_mm);
  for (std::size_t k = 1; k < stack.size(); ++k)
    if ((stack[k].image_position_patient - (g0.image_position_patient + step * double(k))).norm() >
        1e-6)
      throw InvalidInputError("label map: the slices are not equally spaced on one line");
  v.voxel_to_patient.block<3, 1>(0, 0) = g0.row_direction * g0.pixel_spacing[1];
  v.voxel_to_patient.block<3, 1>(0, 1) = g0.column_direction * g0.pixel_spacing[0];
  v.voxel_to_patient.block<3, 1>(0, 2) = step;
  v.voxel_to_patient.block<3, 1>(0, 3) = g0.image_position_patient;
  v.labels.assign(static_cast<std::size_t>(p.columns) * static_cast<std::size_t>(p.rows) *
                      stack.size() * frames.size(),
                  0);
  for (int t = 0; t < v.frames; ++t)
    for (int k = 0; k < v.size[2]; ++k) {
      char id[32];
      std::snprintf(id, sizeof id, "sax-%02d", k);
      const auto coverage = slab_coverage(*frames[static_cast<std::size_t>(t)],
                                          stack[static_cast<std::size_t>(k)], p, id);
      if (coverage.empty()) continue;
      for (int j = 0; j < p.rows; ++j)
        for (int i = 0; i < p.columns; ++i)
          if (coverage[static_cast<std::size_t>(j) * static_cast<std::size_t>(p.columns) +
                       static_cast<std::size_t>(i)] >= 0.5)
            v.labels[v.index(i, j, k, t)] = label;
    }
  return v;
}

}  // namespace rvbench::phantoms
