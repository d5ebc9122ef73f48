#pragma once
// Reading and writing triangle meshes and point clouds.
#include <filesystem>
#include <string>

#include "rvbench/triangle_mesh.h"

namespace rvbench {

/// Mesh file formats: VTK XML PolyData (.vtp, keeps point/cell arrays), STL
/// (binary), PLY (binary), OBJ and OFF (text).
enum class MeshFormat { Vtp, Stl, Ply, Obj, Off };

/// Format from a name ("vtp", "stl", ...) or a file extension (".vtp").
/// Throws InvalidInputError for anything else.
MeshFormat mesh_format_from_string(const std::string& name_or_extension);
std::string extension_of(MeshFormat format);

/// Writes `mesh` atomically. Arrays are kept in .vtp only. Throws IoError.
void write_mesh(const std::filesystem::path& path, const TriangleMesh& mesh);
void write_mesh(const std::filesystem::path& path, const TriangleMesh& mesh, MeshFormat format);

/// Reads a triangle mesh (.vtp, .stl, .ply, .obj, .off; polygons are
/// triangulated). Throws IoError when unreadable, InvalidInputError when the
/// file holds no triangles or non-finite coordinates.
TriangleMesh read_mesh(const std::filesystem::path& path);

/// Writes a point cloud with its arrays as .vtp (vertex cells), atomically.
void write_point_cloud_vtp(const std::filesystem::path& path, const PointCloud& cloud);

}  // namespace rvbench
