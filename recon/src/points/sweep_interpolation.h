#pragma once
// Interpolation between two overlapping sections by a sweep: the part of
// one section that the other lacks recedes at constant speed along the
// steepest-ascent paths of the distance to the other, as a valve plane's cut
// moves across the section while the walls stay (recon/docs/method.md,
// "The sweep").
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
