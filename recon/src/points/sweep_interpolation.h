#pragma once
// Interpolation between two overlapping sections by a sweep: where a plane
// that is not a slice plane (a valve plane) cuts the shape, the cut moves
// across the section from one slice to the next while the walls stay.
// Straight paths between corresponding points do not follow that (they cut
// the arc along which a crease slides: 3.5 mm on the crescent phantom), nor
// do blended signed distances (inside a thin crescent the distance to its
// walls saturates at half its thickness, so the blended cut barely moves).
//
// The rule, per region where one section reaches beyond the other (X \ Y):
// d(x) is the distance from x to Y, and L(x) the distance to Y at the end
// of x's steepest-ascent path of d within X \ Y (where that path leaves X:
// plus the rest of the way to X's boundary). The section at fraction t holds
// the overlap X n Y, the points of A \ B with d / L <= 1 - t and the points
// of B \ A with d / L <= t. On an annulus (a concentric section that
// shrinks) this is linear interpolation of the radius; in a band cut at
// both ends (a crescent under a valve plane) the cut moves along the band
// at constant speed, parallel to the cut on the other section where that
// stands across the band.
#include <vector>

#include "rvbench/polygon.h"

namespace rvbench::recon {

struct SweepInterpolationParams {
  /// Grid spacing of the distance fields (mm).
  double grid_mm = 0.5;
};

/// Sections at fractions `ts` (each in (0, 1)) between regions `a` (t = 0)
/// and `b` (t = 1), both CCW polygon sets in one plane's coordinates (mm).
/// Returns one set of CCW polygons per fraction (loops smaller than a grid
/// cell dropped), or an empty vector when the regions do not overlap: no
/// sweep is defined, the caller decides. Throws InvalidInputError for a
/// fraction outside (0, 1) or a grid spacing that is not finite and > 0.
std::vector<std::vector<Polygon2>> sweep_interpolate(const std::vector<Polygon2>& a,
                                                     const std::vector<Polygon2>& b,
                                                     const std::vector<double>& ts,
                                                     const SweepInterpolationParams& params = {});

}  // namespace rvbench::recon
