#pragma once
// The one conversion of TriangleMesh to VTK and back, for the .cpp files that already
// use VTK (mesh I/O, quality, mesh phantoms, renders). Not part of the small
// public interfaces: include it only where VTK is used anyway.
#include <vtkSmartPointer.h>

#include "rvbench/triangle_mesh.h"

class vtkPolyData;

namespace rvbench {

/// Points (double precision) and triangles; point_data / cell_data arrays
/// of matching length are attached when `with_arrays`.
vtkSmartPointer<vtkPolyData> to_vtk_polydata(const TriangleMesh& mesh, bool with_arrays = false);

/// The polygons of `poly` as triangles (vtkTriangleFilter), with its scalar
/// point and cell arrays. Throws InvalidInputError naming `what` for a
/// non-finite vertex or no triangles.
TriangleMesh from_vtk_polydata(vtkPolyData* poly, const std::string& what);

}  // namespace rvbench
