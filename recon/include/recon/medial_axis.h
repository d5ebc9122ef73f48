#pragma once
// Medial axis of a planar contour, for the apical extrapolation (the RV's
// crescent sections have centroids outside them; their medial axis is inside).
#include <vector>

#include "recon/polygon.h"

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

}  // namespace rvbench::recon
