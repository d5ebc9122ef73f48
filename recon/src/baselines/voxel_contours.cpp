#include "recon/baselines/voxel_contours.h"

#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkVoxelContoursToSurfaceFilter.h>

#include <algorithm>
#include <cmath>

#include "metrics/volume.h"
#include "metrics/vtk_adapter.h"
#include "rvbench/errors.h"
#include "rvbench/polygon.h"
#include "rvbench/vtk_error_capture.h"
#include "stack/stack.h"

namespace rvbench::recon {
using Eigen::Vector2d;
using Eigen::Vector3d;

void validate(const VoxelContoursParams& p) {
  if (!(p.resolution_mm > 0 && p.resolution_mm <= 10) || !std::isfinite(p.resolution_mm))
    throw InvalidInputError("voxel-contours: resolution_mm must lie in (0, 10] mm");
  if (p.structures.empty()) throw InvalidInputError("voxel-contours: no structures");
}

VoxelContoursResult voxel_contours_surface(const Frame& frame, const std::string& source,
                                           const VoxelContoursParams& params) {
  validate(params);
  const ContourStack stack = build_stack(frame, StructureGroup{"voxel-contours", params.structures},
                                         source, StackParams{});
  VoxelContoursResult r;
  r.warnings = stack.warnings;
  const int K = static_cast<int>(stack.layers.size());
  r.contoured_slices = K;
  if (K < 2)
    throw InvalidInputError("voxel-contours: '" + source + "' frame " +
                            std::to_string(frame.index) +
                            " has fewer than two contoured short-axis slices");
  std::vector<double> z(static_cast<std::size_t>(K));
  for (int k = 0; k < K; ++k)
    z[static_cast<std::size_t>(k)] = stack.layers[static_cast<std::size_t>(k)].position_mm;
  double gmin = 1e300, gmax = 0;
  for (int k = 1; k < K; ++k) {
    const double g = z[static_cast<std::size_t>(k)] - z[static_cast<std::size_t>(k - 1)];
    gmin = std::min(gmin, g);
    gmax = std::max(gmax, g);
  }
  r.uneven_spacing = gmax > 1.01 * gmin;
  // Grid coordinates: (u, v) / resolution rounded, shifted to start at 2.
  const double h = params.resolution_mm;
  Vector2d lo(1e300, 1e300);
  for (const auto& layer : stack.layers)
    for (const auto& c : layer.drawn())
      for (const auto& q : c) lo = lo.cwiseMin(q);
  const Vector2d shift = Vector2d(2, 2) - (lo / h).array().floor().matrix();
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> polys;
  for (int k = 0; k < K; ++k)
    for (const auto& c : stack.layers[static_cast<std::size_t>(k)].drawn()) {
      // On the grid; points the rounding merged (the closing one too) once.
      Polygon2 grid;
      for (const auto& q : c) grid.push_back((q / h + shift).array().round().matrix());
      grid = remove_duplicate_points(grid, 0.0);
      std::vector<vtkIdType> ids;
      for (const auto& g : grid) ids.push_back(points->InsertNextPoint(g.x(), g.y(), k));
      if (ids.size() >= 3) polys->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    }
  vtkNew<vtkPolyData> input;
  input->SetPoints(points);
  input->SetPolys(polys);
  VtkErrorCapture capture;
  vtkNew<vtkVoxelContoursToSurfaceFilter> filter;
  filter->SetInputData(input);
  filter->SetSpacing(1, 1, 1);
  filter->Update();
  vtkPolyData* out = filter->GetOutput();
  if (!capture.error().empty() || !out || out->GetNumberOfPolys() == 0)
    throw AlgorithmError("voxel-contours: '" + source + "' frame " + std::to_string(frame.index) +
                         ": the filter returned no surface" +
                         (capture.error().empty() ? std::string() : " (" + capture.error() + ")"));
  TriangleMesh mesh = from_vtk_polydata(out, "voxel-contours surface");
  // Back to the stack's frame: (x, y) - shift at the resolution; z through
  // the layers' positions, linearly beyond the ends with the end gaps.
  auto position = [&](double t) {
    if (t <= 0) return z[0] + t * (z[1] - z[0]);
    if (t >= K - 1)
      return z[static_cast<std::size_t>(K - 1)] +
             (t - (K - 1)) *
                 (z[static_cast<std::size_t>(K - 1)] - z[static_cast<std::size_t>(K - 2)]);
    const int k = static_cast<int>(std::floor(t));
    const double f = t - k;
    return (1 - f) * z[static_cast<std::size_t>(k)] + f * z[static_cast<std::size_t>(k + 1)];
  };
  for (auto& v : mesh.vertices) {
    const Vector2d w = (Vector2d(v.x(), v.y()) - shift) * h;
    v = stack.to_patient(w, position(v.z()));
  }
  mesh.point_data.clear();
  mesh.cell_data.clear();
  r.volume_ml = orient_outward(mesh);  // marching cubes' orientation may be inward
  r.mesh = std::move(mesh);
  if (r.uneven_spacing)
    r.warnings.push_back("voxel-contours: slice gaps from " + std::to_string(gmin) + " to " +
                         std::to_string(gmax) +
                         " mm; the filter's slices are mapped back through their positions");
  return r;
}

}  // namespace rvbench::recon
