// Reference surfaces: VTK flying edges on the sampled implicit function, then
// each vertex moved onto the exact surface as far as the mesh stays valid;
// and samples of the exact surface (every grid-contour vertex projected).
#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "metrics/validity.h"
#include "metrics/volume.h"
#include "rvbench/errors.h"
#include "rvbench/triangle_mesh.h"

namespace rvbench::phantoms {
using Eigen::Vector3d;

namespace {
// Flying edges on the implicit function sampled on a grid of spacing edge_mm
// whose origin is lo - 2 edges - offset * edge (per axis); triangles
// oriented outward.
TriangleMesh grid_contour(const std::function<double(const Vector3d&)>& implicit,
                          const Vector3d& lo, const Vector3d& hi, double edge_mm,
                          const Vector3d& offset) {
  if (!(edge_mm > 0)) throw InvalidInputError("reference mesh: edge length must be > 0");
  const Vector3d pad = Vector3d::Constant(2 * edge_mm);
  const Vector3d origin = lo - pad - edge_mm * offset;
  Eigen::Vector3i dims;
  const int extra = offset.isZero() ? 1 : 2;  // an offset grid needs one more sample to reach hi
  for (int d = 0; d < 3; ++d)
    dims[d] = static_cast<int>(std::ceil((hi[d] - lo[d] + 4 * edge_mm) / edge_mm)) + extra;
  if (static_cast<double>(dims.prod()) > 6e7)
    throw InvalidInputError("reference mesh: grid too large; use a larger edge length");
  vtkNew<vtkImageData> image;
  image->SetDimensions(dims.x(), dims.y(), dims.z());
  image->SetOrigin(origin.x(), origin.y(), origin.z());
  image->SetSpacing(edge_mm, edge_mm, edge_mm);
  vtkNew<vtkDoubleArray> values;
  values->SetNumberOfTuples(static_cast<vtkIdType>(dims.prod()));
  vtkIdType id = 0;
  for (int k = 0; k < dims.z(); ++k)
    for (int j = 0; j < dims.y(); ++j)
      for (int i = 0; i < dims.x(); ++i)
        values->SetValue(id++, implicit(origin + edge_mm * Vector3d(i, j, k)));
  if (!offset.isZero()) {
    // A sample much closer to zero than to its neighbours puts the contour's
    // vertices on all its edges almost on top of each other: triangles of
    // ~1e-8 mm^2 (0.75 mm grids). Such a value is moved to a thousandth of
    // its largest difference to a neighbour, on its side of zero: the
    // contour moves by at most that fraction of a cell, which the
    // projection then removes.
    std::vector<double> v(static_cast<std::size_t>(dims.prod()));
    for (vtkIdType q = 0; q < dims.prod(); ++q)
      v[static_cast<std::size_t>(q)] = values->GetValue(q);
    const vtkIdType sx = 1, sy = dims.x(), sz = static_cast<vtkIdType>(dims.x()) * dims.y();
    for (int kk = 1; kk + 1 < dims.z(); ++kk)
      for (int j = 1; j + 1 < dims.y(); ++j)
        for (int i = 1; i + 1 < dims.x(); ++i) {
          const vtkIdType q = i + sy * j + sz * kk;
          const double x = v[static_cast<std::size_t>(q)];
          double step = 0;
          for (vtkIdType d : {sx, sy, sz})
            step = std::max({step, std::abs(v[static_cast<std::size_t>(q + d)] - x),
                             std::abs(v[static_cast<std::size_t>(q - d)] - x)});
          if (std::abs(x) < 1e-3 * step) values->SetValue(q, (x < 0 ? -1e-3 : 1e-3) * step);
        }
  }
  image->GetPointData()->SetScalars(values);
  vtkNew<vtkFlyingEdges3D> contour;
  contour->SetInputData(image);
  contour->SetValue(0, 0.0);
  contour->ComputeNormalsOff();
  contour->ComputeGradientsOff();
  contour->ComputeScalarsOff();
  contour->Update();
  vtkPolyData* poly = contour->GetOutput();
  TriangleMesh mesh;
  mesh.vertices.resize(static_cast<std::size_t>(poly->GetNumberOfPoints()));
  for (vtkIdType i = 0; i < poly->GetNumberOfPoints(); ++i) {
    double p[3];
    poly->GetPoint(i, p);
    mesh.vertices[static_cast<std::size_t>(i)] = Vector3d(p[0], p[1], p[2]);
  }
  vtkNew<vtkIdList> ids;
  poly->GetPolys()->InitTraversal();
  while (poly->GetPolys()->GetNextCell(ids)) {
    if (ids->GetNumberOfIds() != 3) continue;
    mesh.triangles.push_back({static_cast<int>(ids->GetId(0)), static_cast<int>(ids->GetId(1)),
                              static_cast<int>(ids->GetId(2))});
  }
  if (mesh.triangles.empty()) throw AlgorithmError("reference mesh: the implicit surface is empty");
  orient_outward(mesh);  // the signed volume of a closed outward surface is positive
  return mesh;
}

Vector3d face_normal(const TriangleMesh& m, const std::array<int, 3>& t) {
  return (m.vertices[static_cast<std::size_t>(t[1])] - m.vertices[static_cast<std::size_t>(t[0])])
      .cross(m.vertices[static_cast<std::size_t>(t[2])] -
             m.vertices[static_cast<std::size_t>(t[0])]);
}
}  // namespace

std::vector<Vector3d> implicit_surface_samples(
    const std::function<double(const Vector3d&)>& implicit,
    const std::function<Vector3d(const Vector3d&)>& project, const Vector3d& lo, const Vector3d& hi,
    double edge_mm) {
  TriangleMesh m = grid_contour(implicit, lo, hi, edge_mm, Vector3d::Zero());
  for (auto& v : m.vertices) v = project(v);
  return std::move(m.vertices);
}

TriangleMesh implicit_reference_mesh(const std::function<double(const Vector3d&)>& implicit,
                                     const std::function<Vector3d(const Vector3d&)>& project,
                                     const Vector3d& lo, const Vector3d& hi, double edge_mm) {
  // A grid offset by irrational-looking fractions of a cell, so that no
  // sample lies exactly on the surface (an exact zero at a grid point, as on
  // an ellipsoid's symmetry planes, gave triangles with coincident corners).
  const TriangleMesh grid =
      grid_contour(implicit, lo, hi, edge_mm, Vector3d(0.3183, 0.2718, 0.1414));
  std::vector<Vector3d> target(grid.vertices.size());
  for (std::size_t i = 0; i < grid.vertices.size(); ++i) target[i] = project(grid.vertices[i]);
  // Each vertex moves a fraction 2^-k of the way from its grid-contour
  // position to its projection. Start at the projection; halve the move of
  // every corner of a triangle that turns against its grid-contour normal
  // (more than 60 degrees), becomes a sliver or crosses another, until none
  // does. At k = kSteps a vertex stays on the grid contour, which is a valid
  // surface: the loop ends.
  constexpr int kSteps = 8;
  std::vector<int> k(grid.vertices.size(), 0);
  TriangleMesh m = grid;
  auto place = [&](std::size_t i) {
    const double f = k[i] >= kSteps ? 0.0 : std::ldexp(1.0, -k[i]);
    m.vertices[i] = grid.vertices[i] + f * (target[i] - grid.vertices[i]);
  };
  for (std::size_t i = 0; i < m.vertices.size(); ++i) place(i);
  std::vector<Vector3d> n0(grid.triangles.size());
  for (std::size_t f = 0; f < grid.triangles.size(); ++f)
    n0[f] = face_normal(grid, grid.triangles[f]);
  auto at_grid = [&](const std::array<int, 3>& t) {
    return k[static_cast<std::size_t>(t[0])] >= kSteps &&
           k[static_cast<std::size_t>(t[1])] >= kSteps &&
           k[static_cast<std::size_t>(t[2])] >= kSteps;
  };
  for (int round = 0; round < 1000; ++round) {
    std::vector<std::uint8_t> back(m.vertices.size(), 0);
    bool any = false;
    auto blame = [&](int f) {
      const auto& t = m.triangles[static_cast<std::size_t>(f)];
      if (at_grid(t)) return;
      for (int v : t) back[static_cast<std::size_t>(v)] = 1;
      any = true;
    };
    // Turned by more than 60 degrees against the grid contour's face, or
    // shrunk to a twentieth of its area.
    for (std::size_t f = 0; f < m.triangles.size(); ++f) {
      const Vector3d n = face_normal(m, m.triangles[f]);
      const double a0 = n0[f].norm();
      if (n.norm() < 0.05 * a0 || n.dot(n0[f]) < 0.5 * n.norm() * a0) blame(static_cast<int>(f));
    }
    if (!any) {
      std::vector<std::pair<int, int>> pairs;
      if (check_validity(m, &pairs).valid()) break;
      for (const auto& [a, b] : pairs) {
        blame(a);
        blame(b);
      }
      for (int f : degenerate_face_indices(m)) blame(f);
    }
    if (!any) break;  // what is left lies on the grid contour
    for (std::size_t i = 0; i < back.size(); ++i)
      if (back[i]) {
        ++k[i];
        place(i);
      }
  }
  std::vector<double> distance(m.vertices.size());
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const double d = (m.vertices[i] - project(m.vertices[i])).norm();
    distance[i] = implicit(m.vertices[i]) < 0 ? -d : d;
  }
  m.point_data["distance_to_truth_mm"] = std::move(distance);
  return m;
}

}  // namespace rvbench::phantoms
