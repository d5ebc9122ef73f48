#pragma once
// Medial axis of a planar contour, for the apical extrapolation (the RV's
// crescent sections have centroids outside them; their medial axis is inside).
#include <vector>

#include "rvbench/polygon.h"

namespace rvbench::recon {

struct MedialPoint {
  Eigen::Vector2d point{0, 0};
  double radius_mm = 0;  ///< Radius of the inscribed circle centred there.
};

/// Approximate medial axis: the Voronoi vertices of the boundary samples
/// (circumcentres of their Delaunay triangles, CGAL) that lie inside the
/// polygon, each with its inscribed radius. Boundary resampled every
/// `sample_spacing_mm`; points with radius below `prune_fraction` of the
/// largest are dropped (boundary noise). Throws InvalidInputError for a
/// polygon with fewer than 3 points or no area.
std::vector<MedialPoint> medial_axis(const Polygon2& polygon, double sample_spacing_mm = 0.5,
                                     double prune_fraction = 0.2);

/// The medial point of largest inscribed radius (the pole of inaccessibility).
MedialPoint medial_pole(const std::vector<MedialPoint>& axis);

/// Where the axis' thin ends meet: the medial points whose inscribed radius
/// is below `tip_fraction` of the largest (with medial_axis' default
/// pruning at 0.2, the last stretch of each branch) are grouped into
/// clusters (points within `link_mm` of each other), and the midpoint of the
/// two largest clusters' centroids is returned (the centroid when there is
/// one; the pole when no point is that thin). For an ellipse it is the
/// centre; for a crescent the point between its horns, outside the crescent,
/// where the sections of an oblique apical shell converge. Two clusters
/// rather than all thin points: a horn sampled more densely would pull the
/// mean toward it (3 mm on the crescent phantom). Throws InvalidInputError
/// for an empty axis, a fraction outside (0, 1] or link_mm <= 0.
Eigen::Vector2d medial_tip_centre(const std::vector<MedialPoint>& axis, double tip_fraction = 0.3,
                                  double link_mm = 1.5);

/// Elongation of a contour from its medial axis: the largest distance
/// between two medial points over the largest inscribed radius. About 0 for
/// a circle, 2(a/b - b/a) for an ellipse, 7-10 for the phantoms' apical
/// crescents; boundary noise lifts a circle's to about 2 (spurious branches).
/// Throws InvalidInputError for an empty axis.
double medial_elongation(const std::vector<MedialPoint>& axis);

}  // namespace rvbench::recon
