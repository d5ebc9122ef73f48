#pragma once
// Triangle quality with VTK's vtkMeshQuality (Verdict measures).
#include <map>
#include <string>
#include <vector>

#include "rvbench/triangle_mesh.h"

namespace rvbench {

struct QualitySummary {
  double min = 0, mean = 0, max = 0, p05 = 0, p50 = 0, p95 = 0;
};

struct Histogram {
  double lo = 0, hi = 0;
  std::vector<int> counts;  ///< equal-width bins over [lo, hi]; values outside go to the end bins
};

struct MeshQuality {
  /// Per-triangle values (#F each): "min_angle_deg", "radius_ratio",
  /// "aspect_ratio", "aspect_frobenius", "scaled_jacobian", "edge_ratio".
  std::map<std::string, std::vector<double>> per_triangle;
  std::map<std::string, QualitySummary> summary;
  /// Share of triangles whose minimum angle is >= 30 degrees, and the count below 10 degrees.
  double share_min_angle_30 = 0;
  int count_min_angle_below_10 = 0;
  /// The paper's Fig. 11: (a) a quality criterion (radius ratio, 1 = ideal, bins
  /// over [1, 3]) and (b) the distribution of all triangle angles (0-180 deg, 5 deg bins).
  Histogram radius_ratio_histogram;
  Histogram angle_histogram;
};

struct MeshQualityParams {
  /// Also compute "aspect_ratio", "aspect_frobenius", "scaled_jacobian" and
  /// "edge_ratio". "min_angle_deg" and "radius_ratio" (the share >= 30 deg,
  /// the count below 10 deg and both histograms need them) are always computed.
  bool all_measures = true;
};

/// Throws InvalidInputError for an empty mesh.
MeshQuality mesh_quality(const TriangleMesh& mesh, const MeshQualityParams& params = {});

Histogram histogram(const std::vector<double>& values, double lo, double hi, int bins);

}  // namespace rvbench
