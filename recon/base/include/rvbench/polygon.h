#pragma once
// Planar polygon operations used by the reconstruction (2D, mm).
#include <Eigen/Core>
#include <vector>

namespace rvbench {

/// A closed polygon: #N by 2 points, the last joined back to the first.
using Polygon2 = std::vector<Eigen::Vector2d>;

/// Signed area (mm^2): positive for counter-clockwise.
double signed_area(const Polygon2& polygon);
/// Area centroid. Precondition: non-zero area.
Eigen::Vector2d area_centroid(const Polygon2& polygon);
/// Perimeter (mm).
double perimeter(const Polygon2& polygon);
/// Even-odd point-in-polygon test: the parity of the edges (a, b) with
/// (a.y > p.y) != (b.y > p.y) whose edge_crossing_x(a, b, p.y) exceeds p.x.
bool point_in_polygon(const Eigen::Vector2d& p, const Polygon2& polygon);
/// Where the line through a and b meets the row y. Precondition: a.y != b.y.
inline double edge_crossing_x(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double y) {
  return (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x();
}
/// Unsigned distance from p to the polygon boundary: the smallest
/// squared_distance_to_segment() over its edges, square-rooted.
double distance_to_boundary(const Eigen::Vector2d& p, const Polygon2& polygon);
/// Squared distance from p to the segment [a, b] (a point when a == b).
double squared_distance_to_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                                   const Eigen::Vector2d& b);
/// Index pair (i, j), i < j, smallest first, of two non-adjacent edges that
/// cross, or (-1, -1) when the polygon is simple. A sweep over x: O(N log N
/// + K) for K pairs of edges whose x ranges overlap (O(N^2) with a
/// non-finite coordinate).
std::pair<int, int> find_self_intersection(const Polygon2& polygon);
/// Removes consecutive points closer than tolerance_mm (and a closing duplicate).
Polygon2 remove_duplicate_points(const Polygon2& polygon, double tolerance_mm);
/// Resamples by arc length: `count` points, evenly spaced, starting at the
/// point at arc-length fraction `start_fraction` of the original polygon.
Polygon2 resample_count(const Polygon2& polygon, int count, double start_fraction = 0.0);
/// Resamples to the point count nearest to perimeter / spacing_mm (>= 8).
Polygon2 resample_spacing(const Polygon2& polygon, double spacing_mm);
/// Point-in-polygon and near-boundary queries in O(1) edges on average: the
/// edges are bucketed into horizontal bands (about four edges per band),
/// each holding every edge whose y-range, widened by the margin, overlaps
/// it; a query visits its own band only. The answers equal point_in_polygon
/// (bit for bit: the same crossing rule) and distance_to_boundary < margin
/// (up to rounding in the last bit of the distance). Holds a reference: the polygon must
/// outlive the classifier.
class PolygonClassifier {
 public:
  /// margin_mm >= 0; throws InvalidInputError for a negative or NaN margin
  /// or fewer than 3 points.
  PolygonClassifier(const Polygon2& polygon, double margin_mm);
  /// 0 when p is closer than the margin to the boundary (never with margin
  /// 0), else +1 inside, -1 outside (even-odd rule).
  int classify(const Eigen::Vector2d& p) const;

 private:
  const Polygon2* polygon_;
  double margin_, band_mm_;
  Eigen::Vector2d lo_, hi_;
  std::vector<int> start_;  // CSR over bands
  std::vector<int> edges_;  // edge i joins vertices i and i + 1 (cyclic)
};

/// True when the regions of a and b overlap (an edge crossing or containment).
bool regions_overlap(const Polygon2& a, const Polygon2& b);

}  // namespace rvbench
