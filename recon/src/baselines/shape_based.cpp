#include "recon/baselines/shape_based.h"

#include <vtkFloatArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "metrics/volume.h"
#include "metrics/vtk_adapter.h"
#include "rvbench/errors.h"
#include "rvbench/polygon.h"
#include "rvbench/vtk_error_capture.h"
#include "stack/stack.h"

namespace rvbench::recon {
using Eigen::Vector2d;

void validate(const ShapeBasedParams& p) {
  for (double r : {p.resolution_mm, p.slice_resolution_mm})
    if (!std::isfinite(r) || !(r > 0 && r <= 10))
      throw InvalidInputError(
          "shape-based: resolution_mm and slice_resolution_mm must lie in (0, 10] mm");
  if (!std::isfinite(p.end_extension_slices) ||
      !(p.end_extension_slices >= 0 && p.end_extension_slices <= 2))
    throw InvalidInputError("shape-based: end_extension_slices must lie in [0, 2]");
  if (p.structures.empty()) throw InvalidInputError("shape-based: no structures");
}

namespace {

// A grid of nx x ny samples at (x0 + i h, y0 + j h).
struct Grid2 {
  double x0 = 0, y0 = 0, h = 1;
  int nx = 0, ny = 0;
};

// Signed distance (mm) from each sample to the union of `regions`: the
// distance to the nearest contour edge, negative inside any region.
std::vector<float> signed_distance_image(const std::vector<Polygon2>& regions, const Grid2& g) {
  struct Segment {
    Vector2d a, b;
  };
  std::vector<Segment> segments;
  for (const auto& c : regions)
    for (std::size_t i = 0; i < c.size(); ++i) segments.push_back({c[i], c[(i + 1) % c.size()]});
  std::vector<float> d(static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny));
  std::vector<double> crossings;
  for (int j = 0; j < g.ny; ++j) {
    const double y = g.y0 + j * g.h;
    for (int i = 0; i < g.nx; ++i) {
      const Vector2d p(g.x0 + i * g.h, y);
      double best = std::numeric_limits<double>::infinity();
      for (const auto& s : segments)
        best = std::min(best, squared_distance_to_segment(p, s.a, s.b));
      bool inside = false;
      for (const auto& c : regions)
        if (point_in_polygon(p, c)) {
          inside = true;
          break;
        }
      const double dist = std::sqrt(best);
      d[static_cast<std::size_t>(j) * static_cast<std::size_t>(g.nx) +
        static_cast<std::size_t>(i)] = static_cast<float>(inside ? -dist : dist);
    }
  }
  return d;
}

// The slices of the signed-distance volume at z0 + s hz (s < nz): between
// two layers the blend of their images, beyond the end layers the end
// image capped by the distance to the cap plane (z_lo, z_hi).
struct ZSamples {
  double z0 = 0, hz = 1;
  int nz = 0;
};
void fill_distance_volume(const std::vector<std::vector<float>>& images,
                          const std::vector<double>& z, const ZSamples& zs_grid, double z_lo,
                          double z_hi, double min_spacing_mm, float* out) {
  const int K = static_cast<int>(z.size());
  const std::size_t plane = images.front().size();
  int k = 0;  // z[k] <= zs < z[k + 1] inside the stack
  for (int s = 0; s < zs_grid.nz; ++s) {
    const double zs = zs_grid.z0 + s * zs_grid.hz;
    float* dst = out + static_cast<std::size_t>(s) * plane;
    if (zs <= z.front() || zs >= z.back()) {
      const bool below = zs <= z.front();
      const auto& end = below ? images.front() : images.back();
      const float cap = static_cast<float>(below ? z_lo - zs : zs - z_hi);
      for (std::size_t i = 0; i < plane; ++i) dst[i] = std::max(end[i], cap);
      continue;
    }
    while (k + 1 < K - 1 && zs >= z[static_cast<std::size_t>(k + 1)]) ++k;
    const double t = (zs - z[static_cast<std::size_t>(k)]) /
                     (z[static_cast<std::size_t>(k + 1)] - z[static_cast<std::size_t>(k)]);
    const auto& a = images[static_cast<std::size_t>(k)];
    const auto& b = images[static_cast<std::size_t>(k + 1)];
    const float ta = static_cast<float>(1 - t), tb = static_cast<float>(t);
    for (std::size_t i = 0; i < plane; ++i) dst[i] = ta * a[i] + tb * b[i];
  }
  // A sample exactly on the level set gives marching cubes coincident
  // vertices (degenerate and touching triangles): such values move off zero
  // by a hundredth of a sample (no triangle smaller than that around a
  // sample), which moves the surface by at most as much.
  const float nudge = static_cast<float>(1e-2 * min_spacing_mm);
  for (std::size_t i = 0; i < plane * static_cast<std::size_t>(zs_grid.nz); ++i)
    if (std::abs(out[i]) < nudge) out[i] = out[i] < 0 ? -nudge : nudge;
}

}  // namespace

ShapeBasedResult shape_based_surface(const Frame& frame, const std::string& source,
                                     const ShapeBasedParams& params) {
  validate(params);
  const ContourStack stack =
      build_stack(frame, StructureGroup{"shape-based", params.structures}, source, StackParams{});
  ShapeBasedResult r;
  r.warnings = stack.warnings;
  const int K = static_cast<int>(stack.layers.size());
  r.contoured_slices = K;
  const std::string where = "shape-based: '" + source + "' frame " + std::to_string(frame.index);
  if (K < 2) throw InvalidInputError(where + " has fewer than two contoured short-axis slices");
  std::vector<double> z;
  for (const auto& layer : stack.layers) z.push_back(layer.position_mm);
  // Cap planes: the end contours extruded by a fraction of the end gaps.
  const double z_lo = z.front() - params.end_extension_slices * (z[1] - z[0]);
  const double z_hi = z.back() + params.end_extension_slices * (z[K - 1] - z[K - 2]);

  // The in-plane grid covers every contour with two samples of margin, so
  // that the volume's border lies outside and the surface is closed.
  const double h = params.resolution_mm, hz = params.slice_resolution_mm;
  Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& layer : stack.layers)
    for (const auto& c : layer.drawn())
      for (const auto& q : c) {
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
      }
  Grid2 g;
  g.h = h;
  g.x0 = std::floor(lo.x() / h) * h - 2 * h;
  g.y0 = std::floor(lo.y() / h) * h - 2 * h;
  g.nx = static_cast<int>(std::ceil((hi.x() + 2 * h - g.x0) / h)) + 1;
  g.ny = static_cast<int>(std::ceil((hi.y() + 2 * h - g.y0) / h)) + 1;
  const double z0 = z_lo - 2 * hz;
  const int nz = static_cast<int>(std::ceil((z_hi + 2 * hz - z0) / hz)) + 1;
  r.voxels = static_cast<long long>(g.nx) * g.ny * nz;
  constexpr long long kMaxVoxels = 1LL << 26;
  if (r.voxels > kMaxVoxels)
    throw InvalidInputError(where + ": the grid would have " + std::to_string(g.nx) + " x " +
                            std::to_string(g.ny) + " x " + std::to_string(nz) +
                            " samples (more than 2^26); use a coarser resolution_mm or "
                            "slice_resolution_mm");

  std::vector<std::vector<float>> images;
  for (const auto& layer : stack.layers) images.push_back(signed_distance_image(layer.drawn(), g));

  const std::size_t plane = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny);
  vtkNew<vtkFloatArray> values;
  values->SetNumberOfTuples(static_cast<vtkIdType>(plane * static_cast<std::size_t>(nz)));
  float* out = values->GetPointer(0);
  fill_distance_volume(images, z, {z0, hz, nz}, z_lo, z_hi, std::min(h, hz), out);
  vtkNew<vtkImageData> volume;
  volume->SetDimensions(g.nx, g.ny, nz);
  volume->SetOrigin(g.x0, g.y0, z0);
  volume->SetSpacing(h, h, hz);
  values->SetName("signed_distance_mm");
  volume->GetPointData()->SetScalars(values);

  VtkErrorCapture capture;
  vtkNew<vtkFlyingEdges3D> iso;
  iso->SetInputData(volume);
  iso->SetValue(0, 0.0);
  iso->ComputeNormalsOff();
  iso->ComputeGradientsOff();
  iso->ComputeScalarsOff();
  iso->Update();
  vtkPolyData* surface = iso->GetOutput();
  if (!capture.error().empty() || !surface || surface->GetNumberOfPolys() == 0)
    throw AlgorithmError(where + ": no surface was extracted" +
                         (capture.error().empty() ? std::string() : " (" + capture.error() + ")"));
  TriangleMesh mesh = from_vtk_polydata(surface, "shape-based surface");
  for (auto& v : mesh.vertices) v = stack.to_patient(Vector2d(v.x(), v.y()), v.z());
  mesh.point_data.clear();
  mesh.cell_data.clear();
  r.volume_ml = orient_outward(mesh);
  r.mesh = std::move(mesh);
  return r;
}

}  // namespace rvbench::recon
