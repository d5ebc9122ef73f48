#pragma once
// Contours of any density on the same three slices, for the scaling test and
// benchmark: an ellipse, or a D (half a disc and its chord: a straight run
// for the planar-cut detector), sampled with a given number of points on the
// exact curve. Oblique slices 10 mm apart, non-square pixels (1.2 mm between
// rows, 0.9 mm between columns), so that every point goes through equation
// (1) with distinct spacings.
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <string>

#include "rvbench/contours.h"

namespace rvbench::test_support {

enum class DenseShape { Ellipse, D };

/// Semi-axes of the three slices' curves (mm), base to apex.
inline constexpr double kDenseSemiAxes[3][2] = {{30, 18}, {25, 15}, {18, 11}};

/// Perimeter of slice k's curve (mm): Ramanujan's second approximation for
/// the ellipse (relative error below 1e-9 at these axes), exact for the D.
inline double dense_perimeter(DenseShape shape, int k) {
  const double a = kDenseSemiAxes[k][0], b = kDenseSemiAxes[k][1];
  if (shape == DenseShape::D) return std::numbers::pi * a + 2 * a;
  const double h = (a - b) * (a - b) / ((a + b) * (a + b));
  return std::numbers::pi * (a + b) * (1 + 3 * h / (10 + std::sqrt(4 - 3 * h)));
}

/// The three slices with `points_of(k)` points on slice k's curve.
template <class PointsOf>
ContourSet dense_contour_set(DenseShape shape, PointsOf points_of) {
  using Eigen::Vector2d;
  using Eigen::Vector3d;
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(0.4, Vector3d(1, 2, 0.5).normalized()) *
                             Eigen::AngleAxisd(0.3, Vector3d::UnitZ()))
                                .toRotationMatrix();
  const Vector3d x = r.col(0), y = r.col(1), normal = r.col(2);
  const Vector2d spacing(1.2, 0.9);  // PixelSpacing: between rows (along y), between columns
  const Vector2d centre_px(110, 95);
  ContourSet set;
  set.source = "dense";
  Frame frame;
  for (int k = 0; k < 3; ++k) {
    Slice s;
    s.id = std::string("sax-").append(std::to_string(k));
    s.geometry.row_direction = x;
    s.geometry.column_direction = y;
    s.geometry.pixel_spacing = spacing;
    s.geometry.slice_thickness_mm = 10;
    s.geometry.image_position_patient = Vector3d(-40, 12, 30) + 10.0 * k * normal;
    const double a = kDenseSemiAxes[k][0], b = kDenseSemiAxes[k][1];
    const int n = points_of(k);
    Contour c;
    c.structure = "RV";
    c.points_px.reserve(static_cast<std::size_t>(n));
    const double length = dense_perimeter(shape, k);
    for (int q = 0; q < n; ++q) {
      Vector2d mm;
      if (shape == DenseShape::Ellipse) {
        const double t = 2 * std::numbers::pi * q / n;
        mm = {a * std::cos(t), b * std::sin(t)};
      } else {  // equal arc length: the arc from angle 0 to pi, then the chord back
        const double s = length * q / n, arc = std::numbers::pi * a;
        mm = s < arc ? Vector2d(a * std::cos(s / a), a * std::sin(s / a))
                     : Vector2d(-a + (s - arc), 0.0);
      }
      c.points_px.emplace_back(centre_px.x() + mm.x() / spacing[1],
                               centre_px.y() + mm.y() / spacing[0]);
    }
    s.contours.push_back(std::move(c));
    frame.slices.push_back(std::move(s));
  }
  set.frames.push_back(std::move(frame));
  return set;
}

/// `points` points per contour.
inline ContourSet dense_contour_set(DenseShape shape, int points) {
  return dense_contour_set(shape, [points](int) { return points; });
}

/// About `spacing_mm` between consecutive points.
inline ContourSet spaced_contour_set(DenseShape shape, double spacing_mm) {
  return dense_contour_set(shape, [shape, spacing_mm](int k) {
    return static_cast<int>(std::lround(dense_perimeter(shape, k) / spacing_mm));
  });
}

}  // namespace rvbench::test_support
