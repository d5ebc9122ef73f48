#include "metrics/quality.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkMeshQuality.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "metrics/vtk_adapter.h"
#include "rvbench/errors.h"

namespace rvbench {

Histogram histogram(const std::vector<double>& values, double lo, double hi, int bins) {
  Histogram h{lo, hi, std::vector<int>(static_cast<std::size_t>(bins), 0)};
  for (double v : values) {
    int b = static_cast<int>(std::floor((v - lo) / (hi - lo) * bins));
    h.counts[static_cast<std::size_t>(std::clamp(b, 0, bins - 1))]++;
  }
  return h;
}

namespace {
QualitySummary summarise(std::vector<double> v) {
  QualitySummary s;
  std::sort(v.begin(), v.end());
  auto pct = [&](double q) {
    return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
  };
  s.min = v.front();
  s.max = v.back();
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  s.p05 = pct(0.05);
  s.p50 = pct(0.5);
  s.p95 = pct(0.95);
  return s;
}
}  // namespace

MeshQuality mesh_quality(const TriangleMesh& m, const MeshQualityParams& params) {
  if (m.empty()) throw InvalidInputError("mesh quality: the mesh has no triangles");
  const auto poly = to_vtk_polydata(m);
  MeshQuality q;
  std::vector<std::pair<std::string, int>> measures = {{"min_angle_deg", VTK_QUALITY_MIN_ANGLE},
                                                       {"radius_ratio", VTK_QUALITY_RADIUS_RATIO}};
  if (params.all_measures)
    measures.insert(measures.end(), {{"aspect_ratio", VTK_QUALITY_ASPECT_RATIO},
                                     {"aspect_frobenius", VTK_QUALITY_ASPECT_FROBENIUS},
                                     {"scaled_jacobian", VTK_QUALITY_SCALED_JACOBIAN},
                                     {"edge_ratio", VTK_QUALITY_EDGE_RATIO}});
  for (const auto& [name, measure] : measures) {
    vtkNew<vtkMeshQuality> filter;
    filter->SetInputData(poly);
    filter->SetTriangleQualityMeasure(measure);
    filter->Update();
    vtkDataArray* values =
        vtkDataSet::SafeDownCast(filter->GetOutput())->GetCellData()->GetArray("Quality");
    auto& out = q.per_triangle[name];
    for (vtkIdType i = 0; i < values->GetNumberOfTuples(); ++i) out.push_back(values->GetTuple1(i));
    q.summary[name] = summarise(out);
  }
  const auto& min_angle = q.per_triangle["min_angle_deg"];
  int ok = 0;
  for (double a : min_angle) {
    ok += a >= 30.0;
    q.count_min_angle_below_10 += a < 10.0;
  }
  q.share_min_angle_30 = static_cast<double>(ok) / static_cast<double>(min_angle.size());
  std::vector<double> angles;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a =
          m.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>((k + 1) % 3)])] -
          m.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
      const Eigen::Vector3d b =
          m.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>((k + 2) % 3)])] -
          m.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
      angles.push_back(std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / std::numbers::pi);
    }
  q.angle_histogram = histogram(angles, 0, 180, 36);
  q.radius_ratio_histogram = histogram(q.per_triangle["radius_ratio"], 1, 3, 20);
  return q;
}

}  // namespace rvbench
