#include "recon/iso_contour.h"

#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkFlyingEdges2D.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkStripper.h>

#include <algorithm>
#include <cmath>

#include "metrics/errors.h"

namespace rvbench::recon {

ScalarGrid2 signed_distance_grid(const std::vector<Polygon2>& polys, const Eigen::Vector2d& lo,
                                 const Eigen::Vector2d& hi, double h) {
  if (!(h > 0)) throw InvalidInputError("signed_distance_grid: spacing must be > 0");
  ScalarGrid2 g;
  g.origin = lo;
  g.spacing = {h, h};
  g.nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / h)) + 1;
  g.ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / h)) + 1;
  g.values.resize(static_cast<std::size_t>(g.nx) * g.ny);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const Eigen::Vector2d w = lo + Eigen::Vector2d(i * h, j * h);
      double d = 1e300;
      bool in = false;
      for (const auto& p : polys) {
        d = std::min(d, distance_to_boundary(w, p));
        in = in || point_in_polygon(w, p);
      }
      g.values[static_cast<std::size_t>(j) * g.nx + i] = in ? -d : d;
    }
  return g;
}

std::vector<Polygon2> iso_contours(const ScalarGrid2& g, double level, bool inside_below, double min_area) {
  if (g.nx < 2 || g.ny < 2 || g.values.size() != static_cast<std::size_t>(g.nx) * g.ny)
    throw InvalidInputError("iso_contours: grid size and value count disagree");
  vtkNew<vtkImageData> image;
  image->SetDimensions(g.nx, g.ny, 1);
  image->SetOrigin(g.origin.x(), g.origin.y(), 0);
  image->SetSpacing(g.spacing.x(), g.spacing.y(), 1);
  vtkNew<vtkDoubleArray> values;
  values->SetNumberOfTuples(static_cast<vtkIdType>(g.values.size()));
  for (std::size_t k = 0; k < g.values.size(); ++k) values->SetValue(static_cast<vtkIdType>(k), g.values[k]);
  image->GetPointData()->SetScalars(values);
  vtkNew<vtkFlyingEdges2D> iso;
  iso->SetInputData(image);
  iso->SetValue(0, level);
  vtkNew<vtkStripper> stripper;
  stripper->SetInputConnection(iso->GetOutputPort());
  stripper->JoinContiguousSegmentsOn();
  stripper->Update();
  vtkPolyData* lines = stripper->GetOutput();
  std::vector<Polygon2> out;
  vtkNew<vtkIdList> ids;
  lines->GetLines()->InitTraversal();
  while (lines->GetLines()->GetNextCell(ids)) {
    if (ids->GetNumberOfIds() < 4) continue;
    if (ids->GetId(0) != ids->GetId(ids->GetNumberOfIds() - 1)) {
      double a[3], b[3];
      lines->GetPoint(ids->GetId(0), a);
      lines->GetPoint(ids->GetId(ids->GetNumberOfIds() - 1), b);
      if (std::hypot(a[0] - b[0], a[1] - b[1]) > 1e-9) continue;  // open: touches the border
    }
    Polygon2 loop;
    for (vtkIdType k = 0; k + 1 < ids->GetNumberOfIds(); ++k) {
      double q[3];
      lines->GetPoint(ids->GetId(k), q);
      loop.emplace_back(q[0], q[1]);
    }
    loop = remove_duplicate_points(loop, 1e-9);
    if (loop.size() < 3) continue;
    // Orientation: CCW when the region is on the left. Every edge votes,
    // weighted by its length, with a probe just to its left (one probe beside
    // one tiny edge could land on the wrong side).
    const double probe_step = 0.05 * std::min(g.spacing.x(), g.spacing.y());
    auto at = [&](int i, int j) { return g.values[static_cast<std::size_t>(j) * g.nx + i]; };
    auto sample = [&](const Eigen::Vector2d& q) {
      const double fx = (q.x() - g.origin.x()) / g.spacing.x(), fy = (q.y() - g.origin.y()) / g.spacing.y();
      const int i0 = std::clamp(static_cast<int>(std::floor(fx)), 0, g.nx - 2);
      const int j0 = std::clamp(static_cast<int>(std::floor(fy)), 0, g.ny - 2);
      const double tx = fx - i0, ty = fy - j0;
      return (1 - tx) * (1 - ty) * at(i0, j0) + tx * (1 - ty) * at(i0 + 1, j0) + (1 - tx) * ty * at(i0, j0 + 1) +
             tx * ty * at(i0 + 1, j0 + 1);
    };
    double vote = 0;
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const Eigen::Vector2d a = loop[k], b = loop[(k + 1) % loop.size()];
      const double len = (b - a).norm();
      if (len < 1e-6 * probe_step) continue;
      const Eigen::Vector2d left(-(b - a).y() / len, (b - a).x() / len);
      const double v = sample(0.5 * (a + b) + probe_step * left);
      const bool inside = inside_below ? v < level : v > level;
      vote += inside ? len : -len;
    }
    const bool left_inside = vote > 0;
    if (!left_inside) std::reverse(loop.begin(), loop.end());
    if (std::abs(signed_area(loop)) < min_area) continue;
    out.push_back(std::move(loop));
  }
  return out;
}

}  // namespace rvbench::recon
