#pragma once
// Point correspondence between two closed contours on neighbouring parallel
// planes, the matching step of the paper's section II.B: a monotone path
// through both contours' arc-length fractions, by matched normals, least
// area or equal arc fractions (recon/docs/method.md, "Point correspondence").
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "recon/params/point_set_params.h"
#include "rvbench/polygon.h"

namespace rvbench::recon {

struct CorrespondenceParams {
  CorrespondenceMethod method = CorrespondenceMethod::MatchedNormals;
  /// matched_normals: weight of (1 - cos) of the angle between paired
  /// normals against the squared distance in units of the gap.
  double normal_weight = 8;
  /// matched_normals: normals from the chord over this arc length either side (mm).
  double normal_smoothing_mm = 2;
  /// minimal_area and matched_normals: leave out the path nodes that cost
  /// more than a known path (the staircase nearest the diagonal), which the
  /// least-cost path cannot pass (pruned dynamic time warping, Silva and
  /// Batista 2016). The same path to the last bit, ties included; false
  /// computes every node (for tests). Not a method parameter: results do
  /// not depend on it, so it is not written with the others.
  bool pruned = true;
};

struct ContourCorrespondence {
  /// Path nodes: arc-length fractions on a and on b, both non-decreasing,
  /// fa spanning [fa.front(), fa.front() + 1] and fb likewise (the last node
  /// is the first one a full turn later). Fractions are of the polygons'
  /// perimeters, starting at vertex 0.
  std::vector<double> fa, fb;

  /// The fraction on b paired with fraction f on a (any real f; the result
  /// is not reduced modulo 1). Where the path runs along b with a fixed
  /// (one vertex of a fanning to several of b), the middle of that run.
  double b_of_a(double f) const;
  /// The fraction on a paired with fraction f on b.
  double a_of_b(double f) const;
};

/// Correspondence from a to b, two counter-clockwise contours of at least 3
/// vertices, on planes gap_mm (> 0) apart. Throws InvalidInputError on
/// fewer vertices, a zero or non-finite perimeter, a gap that is not
/// positive and finite, or parameters out of range. Cost: O(na nb)
/// for minimal_area and matched_normals (two passes; pruning leaves out
/// most nodes far from the diagonal), O(n^2) for arc_length.
ContourCorrespondence correspond_contours(const Polygon2& a, const Polygon2& b, double gap_mm,
                                          const CorrespondenceParams& params = {});

/// The section at fraction t in (0, 1) of a gap of gap_mm (> 0) along
/// corresponding points: cubic Hermite from p0 (tangent m0, per mm of the
/// gap) to p1 (tangent m1), resampled to spacing_mm; the linear
/// interpolant where the cubic is not a simple CCW polygon (it overshoots);
/// empty where neither is. All four arrays have one entry per path node.
Polygon2 hermite_section(const std::vector<Eigen::Vector2d>& p0,
                         const std::vector<Eigen::Vector2d>& p1,
                         const std::vector<Eigen::Vector2d>& m0,
                         const std::vector<Eigen::Vector2d>& m1, double gap_mm, double t,
                         double spacing_mm);

/// A closed polygon evaluated by arc-length fraction.
class ArcLengthCurve {
 public:
  /// polygon: at least 2 vertices and a positive perimeter (not checked).
  explicit ArcLengthCurve(Polygon2 polygon);
  /// Point at fraction f (any real; reduced modulo 1).
  Eigen::Vector2d at(double f) const;
  /// Fraction of vertex i (0 <= i < size()), in [0, 1).
  double fraction_of_vertex(std::size_t i) const { return arc_[i]; }
  std::size_t size() const { return points_.size(); }
  const Polygon2& points() const { return points_; }

 private:
  Polygon2 points_;
  std::vector<double> arc_;  // normalised cumulative length, arc_[0] = 0, arc_[n] = 1
};

}  // namespace rvbench::recon
