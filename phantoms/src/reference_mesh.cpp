// Reference surfaces: VTK flying edges on the sampled implicit function, then
// each vertex projected onto the exact surface.
#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>

#include <Eigen/Core>
#include <cmath>
#include <functional>

#include "metrics/errors.h"
#include "metrics/mesh.h"

namespace rvbench::phantoms {
using Eigen::Vector3d;

TriangleMesh implicit_reference_mesh(const std::function<double(const Vector3d&)>& implicit,
                                     const std::function<Vector3d(const Vector3d&)>& project, const Vector3d& lo,
                                     const Vector3d& hi, double edge_mm) {
  if (!(edge_mm > 0)) throw InvalidInputError("reference mesh: edge length must be > 0");
  const Vector3d pad = Vector3d::Constant(2 * edge_mm);
  const Vector3d origin = lo - pad;
  Eigen::Vector3i dims;
  for (int d = 0; d < 3; ++d) dims[d] = static_cast<int>(std::ceil((hi[d] - lo[d] + 4 * edge_mm) / edge_mm)) + 1;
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
    mesh.vertices[static_cast<std::size_t>(i)] = project(Vector3d(p[0], p[1], p[2]));
  }
  vtkNew<vtkIdList> ids;
  poly->GetPolys()->InitTraversal();
  while (poly->GetPolys()->GetNextCell(ids)) {
    if (ids->GetNumberOfIds() != 3) continue;
    // Flying edges orients triangles toward increasing scalar: outward here
    // is toward positive implicit values, so keep the order as given.
    mesh.triangles.push_back({static_cast<int>(ids->GetId(0)), static_cast<int>(ids->GetId(1)),
                              static_cast<int>(ids->GetId(2))});
  }
  if (mesh.triangles.empty()) throw AlgorithmError("reference mesh: the implicit surface is empty");
  // Orient outward: the signed volume of a closed outward surface is positive.
  double six_volume = 0;
  for (const auto& t : mesh.triangles)
    six_volume += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
  if (six_volume < 0)
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  return mesh;
}

}  // namespace rvbench::phantoms
