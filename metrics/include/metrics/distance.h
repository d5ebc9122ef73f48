#pragma once
// Surface distances between two meshes, or between a mesh and an exactly
// known surface (a phantom), with stated error bounds.
#include <functional>

#include "rvbench/triangle_mesh.h"

namespace rvbench {

/// How the Hausdorff distance between two meshes is bounded.
enum class HausdorffAlgorithm {
  /// Branch and bound over subdivided triangles (below, default): about 4x
  /// faster than CGAL's where two surfaces are close everywhere.
  Subdivision,
  /// CGAL's PMP::bounded_error_Hausdorff_distance (Tang et al. 2009), kept
  /// as an independent cross-check.
  Cgal,
};

struct SurfaceDistanceParams {
  /// Grid spacing of the area samples used for the mean, RMS and 95th
  /// percentile (mm).
  double sample_spacing_mm = 0.5;
  /// Error bound of the symmetric Hausdorff distance between two meshes (mm),
  /// CGAL's bounded-error algorithm.
  double hausdorff_bound_mm = 0.05;
  HausdorffAlgorithm hausdorff_algorithm = HausdorffAlgorithm::Subdivision;
  /// Optional regions (surface_distance_to_truth only): with region_count >
  /// 0, each sample and truth point is given to region region_of(point) (0
  /// .. region_count - 1; anything else: none) and the distances are also
  /// summarised per region (SurfaceDistance::regions).
  int region_count = 0;
  std::function<int(const Eigen::Vector3d&)> region_of;
};

/// The distances of one region's samples (both directions).
struct RegionDistance {
  double mean_mm = 0, p95_mm = 0, max_mm = 0;
  int samples = 0;  ///< 0: no sample fell in the region (the other values are 0)
};

struct SurfaceDistance {
  double hausdorff_mm = 0;  ///< max of the two one-sided maxima
  double a_to_b_max_mm = 0, b_to_a_max_mm = 0;
  double mean_mm = 0, rms_mm = 0, p95_mm = 0;  ///< over area samples of both surfaces
  /// |reported - exact| <= bound_mm for the Hausdorff values; the sample
  /// statistics are area-sample estimates at sample_spacing_mm.
  double bound_mm = 0;
  int samples = 0;
  std::vector<double>
      vertex_distance_mm;  ///< #V of mesh a: distance of each vertex to b (signed for truth)
  /// #SurfaceDistanceParams::region_count: per region, from the same area
  /// samples of a and truth points (a's vertices, used for the maximum
  /// above, are not samples and are left out).
  std::vector<RegionDistance> regions;
};

struct HausdorffDistance {
  double hausdorff_mm = 0;              ///< max of the two one-sided distances
  double a_to_b_mm = 0, b_to_a_mm = 0;  ///< max over a of the distance to b, and back
  double bound_mm = 0;                  ///< |reported - exact| <= bound_mm for each
  /// Points whose distance was evaluated, both directions (subdivision only).
  long long evaluated_points = 0;
};

/// Symmetric Hausdorff distance between two triangle meshes within
/// `bound_mm`, one one-sided maximum per direction. With `concurrent` the two
/// directions run on two threads; each is sequential, so the values do not
/// depend on it. Throws InvalidInputError for an empty mesh or a
/// non-positive bound.
///
/// The subdivision algorithm, from a to b: the distance to b of every vertex
/// of a is found in an AABB tree (closest point and its face); the largest is
/// a lower bound L of the maximum. For a triangle T of a and any one face f
/// of b, x -> dist(x, f) is convex, so its maximum over T is at a corner, and
/// dist(x, b) <= dist(x, f): U_T = min over candidate faces f (those nearest
/// to T's corners, and its parent's best) of max over corners of dist(corner,
/// f) bounds the maximum over T. Also U_T <= max corner distance + longest
/// edge (the distance is 1-Lipschitz). Triangles are taken in decreasing U_T;
/// one with U_T > L + bound is split at its edge midpoints, whose distances
/// raise L. When no triangle is left above L + bound, L is returned: the
/// exact maximum lies in [L, L + bound].
HausdorffDistance hausdorff_distance(
    const TriangleMesh& a, const TriangleMesh& b, double bound_mm = 0.05, bool concurrent = true,
    HausdorffAlgorithm algorithm = HausdorffAlgorithm::Subdivision);

/// Between two closed or open triangle meshes: hausdorff_distance() plus
/// area-sample statistics from CGAL AABB trees. Throws InvalidInputError for
/// an empty mesh or a non-positive spacing or bound.
SurfaceDistance surface_distance(const TriangleMesh& a, const TriangleMesh& b,
                                 const SurfaceDistanceParams& params = {});

/// Between mesh `a` and an exact surface given by `signed_distance` (mm,
/// negative inside; its own error bound truth_bound_mm) and a set of points
/// on it (`truth_points`, e.g. a reference mesh's vertices, which must cover
/// the surface with spacing truth_spacing_mm). a -> truth from area samples
/// of a and its vertices evaluated exactly; truth -> a from the truth points
/// by AABB distance. bound_mm = truth_bound_mm + max(sample spacing,
/// truth_spacing_mm): the distance is 1-Lipschitz, so a maximum over points
/// that cover a surface within s underestimates the true maximum by <= s.
SurfaceDistance surface_distance_to_truth(
    const TriangleMesh& a, const std::function<double(const Eigen::Vector3d&)>& signed_distance,
    double truth_bound_mm, const std::vector<Eigen::Vector3d>& truth_points,
    double truth_spacing_mm, const SurfaceDistanceParams& params = {});

}  // namespace rvbench
