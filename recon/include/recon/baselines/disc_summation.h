#pragma once
// Disc summation (Simpson's rule as used clinically, SCMR 2020): the
// clinical-standard volume from a short-axis contour stack.
#include <string>

#include "rvbench/contours.h"

namespace rvbench::recon {

struct DiscSummationParams {
  /// Structures whose contours count (union of their areas per slice is
  /// approximated by the sum: contours of one structure on a slice must not overlap).
  std::vector<std::string> structures{"RV"};
  /// Slice spacing (thickness + gap) in mm; <= 0 takes the median distance
  /// between adjacent contoured short-axis planes, or the slice thickness
  /// when only one slice is contoured.
  double slice_spacing_mm = 0;
  /// A self-intersecting contour (a figure eight) is measured by the outline
  /// of the region it encloses (enclosed_region_outline), as the stack
  /// repairs it for the graph cut, so that both methods use the same region;
  /// false: its shoelace area, whose lobes cancel. Points closer than
  /// duplicate_tolerance_mm are merged first, as in the stack.
  bool repair_self_intersections = true;
  double duplicate_tolerance_mm = 1e-3;
};

struct DiscSummationResult {
  double volume_ml = 0;
  double slice_spacing_mm = 0;  ///< The spacing used.
  int contoured_slices = 0;
};

/// V = sum over short-axis slices of (area of the slice's contours, mm^2)
/// times the slice spacing: each contour stands for a slab of that thickness
/// centred on its plane. Areas by the shoelace formula in mm (PixelSpacing
/// applied per axis), of a self-intersecting contour's repaired outline (see
/// DiscSummationParams). Throws InvalidInputError when no slice is contoured or
/// no spacing can be found.
DiscSummationResult disc_summation_volume(const Frame& frame,
                                          const DiscSummationParams& params = {});

/// Area of a closed contour in mm^2 (absolute shoelace area).
double contour_area_mm2(const Contour& contour, const SliceGeometry& geometry);

}  // namespace rvbench::recon

namespace rvbench::recon {

/// Frames whose contouring is incomplete: they lack, among the short-axis
/// slices both neighbouring frames (cyclic order) have contoured with one of
/// `structures`, one between their own first and last contoured slice (a
/// gap), or two or more beyond the same end. Their volumes are not
/// comparable with the others', so ED/ES detection skips them. One slice
/// beyond an end is motion, not omission: at end-systole the ventricle
/// shortens and its apical (or basal) slice can lose its contour for a frame
/// (the phantom-accuracy study's ES frames), where the old rule, any such
/// slice, made ESV equal EDV.
std::vector<int> incomplete_frames(const ContourSet& contours,
                                   const std::vector<std::string>& structures = {"RV"});

}  // namespace rvbench::recon
