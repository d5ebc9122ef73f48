#pragma once
// Stage "Delaunay", part one: the vertices of the cut's tetrahedral mesh.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "points/point_set.h"
#include "recon/params/graph_cut_params.h"

namespace rvbench::recon {

/// DensePointSet::plane_of_point-style tag of the padded box's points.
inline constexpr int kBoxPointPlane = -2;

/// The dense points with near-duplicates merged, then the padded box.
struct CutDomain {
  std::vector<Eigen::Vector3d> points;  ///< #N patient-space points (mm): data first, then box.
  std::vector<int> plane;      ///< #N: constraint plane of each point, -1 none, kBoxPointPlane box.
  std::size_t data_count = 0;  ///< points[0, data_count) are data points.
};

/// Merges points closer than params.merge_tolerance_mm (of each close pair
/// the one earlier in input order is kept, with its plane tag; non-finite
/// points are kept for the Delaunay step to name), then adds the corners and
/// the 4 x 4 x 4 boundary grid of the point set's bounding box in the
/// stack's (u, v, normal) frame, padded by params.box_padding_mm.
CutDomain make_cut_domain(const DensePointSet& points, const GraphCutParams& params);

}  // namespace rvbench::recon
