#pragma once
// Iso-lines of a scalar field sampled on a regular 2D grid (VTK flying edges).
#include <vector>

#include "rvbench/polygon.h"

namespace rvbench {

/// A regular grid: value(i, j) at origin + (i * spacing_x, j * spacing_y),
/// i in [0, nx), j in [0, ny); values row-major (j * nx + i).
struct ScalarGrid2 {
  Eigen::Vector2d origin{0, 0};
  Eigen::Vector2d spacing{1, 1};
  int nx = 0, ny = 0;
  std::vector<double> values;
};

/// The grid covering [lo, hi] at `spacing` (mm) that signed_distance_grid
/// samples: origin lo, ceil((hi - lo) / spacing) + 1 nodes per axis, every
/// value `fill`. Throws InvalidInputError unless spacing > 0.
ScalarGrid2 grid_covering(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double spacing,
                          double fill);

/// Signed distance to the union of `polygons` (negative inside any of them,
/// even-odd per polygon) sampled on the grid covering [lo, hi] at `spacing`
/// (mm). Exactly distance_to_boundary() and point_in_polygon() per cell
/// (the nearest edge found through a k-d tree of boundary samples, inside
/// from each row's sorted edge crossings), in O(cells log edges).
ScalarGrid2 signed_distance_grid(const std::vector<Polygon2>& polygons, const Eigen::Vector2d& lo,
                                 const Eigen::Vector2d& hi, double spacing);

/// Closed iso-lines at `level`, CCW around regions where value < level when
/// `inside_below` (a signed distance), else around value > level (a
/// coverage). Open lines (touching the grid border) and loops enclosing less
/// than min_area are dropped. Holes come out clockwise.
std::vector<Polygon2> iso_contours(const ScalarGrid2& grid, double level, bool inside_below,
                                   double min_area = 0.0);

/// The region a self-intersecting polygon encloses (even-odd rule) as one
/// simple CCW polygon: the zero iso-line of its signed distance on a
/// 0.25 mm grid anchored at its bounding box, the loop of largest area.
/// Empty when it encloses no region. The stack repairs a self-intersecting
/// contour with it, and disc summation measures such a contour by it, so
/// that both use the same region.
Polygon2 enclosed_region_outline(const Polygon2& polygon);

}  // namespace rvbench
