// Mesh I/O: VTK for .vtp/.stl/.ply/.obj, CGAL's polygon-soup I/O for .off.
#include "metrics/mesh_io.h"

#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Simple_cartesian.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkOBJWriter.h>
#include <vtkPLYWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSTLReader.h>
#include <vtkSTLWriter.h>
#include <vtkSmartPointer.h>
#include <vtkTriangleFilter.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "metrics/vtk_adapter.h"
#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "rvbench/vtk_error_capture.h"

namespace rvbench {
namespace fs = std::filesystem;

namespace {

// CGAL's OFF reader reserves what the header declares: check the counts
// against the file's size first (each vertex takes at least 6 bytes, each
// face 8) so that a corrupt header is an error, not an allocation of
// gigabytes.
// A count read from a header as text (any size: no conversion to an integer type).
std::string count_text(double n) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.0f", n);
  return buf;
}

// The faces of an OFF file after its header: each a vertex count of at
// least 3 and that many indices, integers in [0, nv) (CGAL 5.5's scanner
// casts a negative index or a 20-digit count to size_t: undefined
// behaviour). Blank and '#' lines are skipped, as the format allows.
void check_off_faces(std::istream& in, long long nv, long long nf, const fs::path& path) {
  std::string line;
  std::getline(in, line);  // the rest of the counts' line
  long long vertices = 0, face = 0;
  while (face < nf && std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    if (vertices < nv) {
      ++vertices;
      continue;
    }
    std::istringstream words(line);
    long long k = -1;
    if (!(words >> k) || k < 3 || k > nv)
      throw InvalidInputError("mesh '" + path.string() + "': OFF face " + std::to_string(face) +
                              " has no valid vertex count (line '" + line.substr(0, 60) + "')");
    for (long long j = 0; j < k; ++j) {
      long long index = -1;
      if (!(words >> index) || index < 0 || index >= nv)
        throw InvalidInputError("mesh '" + path.string() + "': OFF face " + std::to_string(face) +
                                ": a vertex index out of range (line '" + line.substr(0, 60) +
                                "')");
    }
    ++face;
  }
}

void check_off_header(const fs::path& path) {
  std::ifstream in(path);
  std::string magic;
  in >> magic;
  if (magic.size() < 3 || magic.substr(magic.size() - 3) != "OFF")
    throw InvalidInputError("mesh '" + path.string() + "': not an OFF file (no OFF header)");
  double nv = -1, nf = -1;
  in >> nv >> nf;
  if (!in || nv < 0 || nf < 0 || nv != std::floor(nv) || nf != std::floor(nf))
    throw InvalidInputError("mesh '" + path.string() +
                            "': the OFF header has no valid vertex and face counts");
  const double bytes = static_cast<double>(fs::file_size(path));
  if (6 * nv + 8 * nf > bytes + 64)
    throw InvalidInputError("mesh '" + path.string() + "': the OFF header declares " +
                            count_text(nv) + " vertices and " + count_text(nf) +
                            " faces, more than the file's " + count_text(bytes) +
                            " bytes can hold (truncated or corrupt)");
  check_off_faces(in, static_cast<long long>(nv), static_cast<long long>(nf), path);
}

using SoupPoint = CGAL::Simple_cartesian<double>::Point_3;

// A binary STL's triangle count against the file size before VTK's reader
// allocates for it (a corrupt count took it past 2 GB). VTK reads a file as
// ASCII when fewer than 5 % of its first 256 bytes are not text (vtksys'
// DetectFileType); such a file that starts with "solid" and holds a
// "facet" in its first kilobyte is left to the reader, any other is
// checked as binary.
void check_stl(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(1024, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  const std::size_t probe = std::min<std::size_t>(head.size(), 256);
  std::size_t binary = 0;
  for (std::size_t i = 0; i < probe; ++i) {
    const auto c = static_cast<unsigned char>(head[i]);
    binary += !((c >= 0x20 && c <= 0x7F) || c == '\n' || c == '\r' || c == '\t');
  }
  const bool text = probe > 0 && static_cast<double>(binary) < 0.05 * static_cast<double>(probe);
  if (text && head.rfind("solid", 0) == 0 && head.find("facet") != std::string::npos) return;
  const auto bytes = fs::file_size(path);
  if (bytes < 84 || head.size() < 84)
    throw InvalidInputError("mesh '" + path.string() + "': not an STL file (" +
                            std::to_string(bytes) + " bytes, no ASCII facets)");
  std::uint32_t n = 0;
  for (int k = 3; k >= 0; --k)
    n = (n << 8) | static_cast<unsigned char>(head[80 + static_cast<std::size_t>(k)]);
  if (84 + 50.0 * n > static_cast<double>(bytes))
    throw InvalidInputError("mesh '" + path.string() + "': the binary STL header declares " +
                            std::to_string(n) + " triangles, more than the file's " +
                            std::to_string(bytes) + " bytes hold (truncated or not an STL file)");
}

// A PLY header's element counts against the file size, before CGAL's reader
// reserves memory for them (VTK 9.1's PLY reader frees an invalid pointer on
// a truncated file, so PLY is read by CGAL).
void check_ply_header(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::getline(in, line);
  if (line.rfind("ply", 0) != 0)
    throw InvalidInputError("mesh '" + path.string() + "': not a PLY file (no ply header)");
  double vertices = 0, faces = 0;
  bool ended = false, seen_element = false, in_vertex = false;
  for (int n = 0; n < 1000 && std::getline(in, line); ++n) {
    std::istringstream words(line);
    std::string word, name;
    double count = -1;
    words >> word >> name >> count;
    // Keywords as CGAL's reader reads them: the line's first word.
    if (word == "end_header") {
      ended = true;
      break;
    }
    // CGAL's reader adds a property to the last element it has seen: one
    // before any element is undefined behaviour there.
    if (word == "property" && !seen_element)
      throw InvalidInputError("mesh '" + path.string() + "': the PLY header's line '" + line +
                              "' declares a property before any element");
    // CGAL's reader takes a vertex's x, y and z as float or double: another
    // type there is undefined behaviour in it.
    if (word == "property" && in_vertex && name != "list") {
      std::string prop;
      std::istringstream again(line);
      again >> word >> name >> prop;
      const bool coordinate = prop == "x" || prop == "y" || prop == "z";
      const bool real =
          name == "float" || name == "double" || name == "float32" || name == "float64";
      if (coordinate && !real)
        throw InvalidInputError("mesh '" + path.string() + "': the PLY header's line '" + line +
                                "' gives a coordinate the type " + name +
                                " (float or double expected)");
    }
    if (word != "element") continue;
    seen_element = true;
    in_vertex = name == "vertex";
    if (!words || count < 0 || count != std::floor(count))
      throw InvalidInputError("mesh '" + path.string() + "': the PLY header's line '" + line +
                              "' has no valid count");
    (name == "vertex" ? vertices : faces) += count;
  }
  if (!ended)
    throw InvalidInputError("mesh '" + path.string() + "': the PLY header has no end_header");
  const double left = static_cast<double>(fs::file_size(path)) - static_cast<double>(in.tellg());
  // At least 3 bytes per vertex (a digit and a separator per coordinate in
  // ASCII, more in binary) and 4 per face or other element.
  if (3 * vertices + 4 * faces > left)
    throw InvalidInputError("mesh '" + path.string() + "': the PLY header declares " +
                            count_text(vertices) + " vertices and " + count_text(faces) +
                            " other elements, more than the file's " + count_text(left) +
                            " bytes of data can hold (truncated or corrupt)");
}

// OFF, PLY and OBJ through CGAL's polygon soup reader, fans triangulated
// (VTK 9.1's OBJ reader dereferences a null pointer on some malformed files).
TriangleMesh read_soup(const fs::path& path, MeshFormat format) {
  const std::string what = format == MeshFormat::Off   ? "OFF"
                           : format == MeshFormat::Ply ? "PLY"
                                                       : "OBJ";
  if (format == MeshFormat::Off) check_off_header(path);
  if (format == MeshFormat::Ply) check_ply_header(path);
  std::vector<SoupPoint> points;
  std::vector<std::vector<std::size_t>> faces;
  if (!CGAL::IO::read_polygon_soup(path.string(), points, faces, CGAL::parameters::verbose(false)))
    throw InvalidInputError("mesh '" + path.string() + "': not a valid " + what +
                            " mesh (CGAL's reader rejected it: truncated, no faces, a face index "
                            "out of range or a value that is not a number?)");
  TriangleMesh mesh;
  for (const auto& p : points) mesh.vertices.emplace_back(p.x(), p.y(), p.z());
  for (const auto& f : faces) {
    for (std::size_t k = 1; k + 1 < f.size(); ++k) {
      for (std::size_t idx : {f[0], f[k], f[k + 1]})
        if (idx >= points.size())
          throw InvalidInputError("mesh '" + path.string() + "': face index out of range");
      mesh.triangles.push_back({int(f[0]), int(f[k]), int(f[k + 1])});
    }
  }
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    if (!mesh.vertices[i].allFinite())
      throw InvalidInputError("mesh '" + path.string() + "': vertex " + std::to_string(i) +
                              " is not finite");
  if (mesh.triangles.empty())
    throw InvalidInputError("mesh '" + path.string() + "' holds no triangles");
  return mesh;
}

}  // namespace

MeshFormat mesh_format_from_string(const std::string& name_or_extension) {
  std::string s = name_or_extension;
  if (!s.empty() && s.front() == '.') s.erase(0, 1);
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  if (s == "vtp") return MeshFormat::Vtp;
  if (s == "stl") return MeshFormat::Stl;
  if (s == "ply") return MeshFormat::Ply;
  if (s == "obj") return MeshFormat::Obj;
  if (s == "off") return MeshFormat::Off;
  throw InvalidInputError("unknown mesh format '" + name_or_extension +
                          "' (expected vtp, stl, ply, obj or off)");
}

std::string extension_of(MeshFormat format) {
  switch (format) {
    case MeshFormat::Vtp:
      return ".vtp";
    case MeshFormat::Stl:
      return ".stl";
    case MeshFormat::Ply:
      return ".ply";
    case MeshFormat::Obj:
      return ".obj";
    case MeshFormat::Off:
      return ".off";
  }
  return ".vtp";
}

namespace {

void add_array(vtkDataSetAttributes* attributes, const std::string& name,
               const std::vector<double>& values) {
  vtkNew<vtkDoubleArray> array;
  array->SetName(name.c_str());
  array->SetNumberOfComponents(1);
  array->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i)
    array->SetValue(static_cast<vtkIdType>(i), values[i]);
  attributes->AddArray(array);
}

}  // namespace

TriangleMesh from_vtk_polydata(vtkPolyData* input, const std::string& what) {
  vtkNew<vtkTriangleFilter> triangulate;
  triangulate->SetInputData(input);
  triangulate->PassLinesOff();
  triangulate->PassVertsOff();
  triangulate->Update();
  vtkPolyData* poly = triangulate->GetOutput();
  TriangleMesh mesh;
  mesh.vertices.resize(static_cast<std::size_t>(poly->GetNumberOfPoints()));
  for (vtkIdType i = 0; i < poly->GetNumberOfPoints(); ++i) {
    double p[3];
    poly->GetPoint(i, p);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw InvalidInputError(what + ": vertex " + std::to_string(i) + " is not finite");
    mesh.vertices[static_cast<std::size_t>(i)] = Eigen::Vector3d(p[0], p[1], p[2]);
  }
  vtkCellArray* polys = poly->GetPolys();
  vtkNew<vtkIdList> ids;
  polys->InitTraversal();
  while (polys->GetNextCell(ids)) {
    if (ids->GetNumberOfIds() != 3) continue;
    for (vtkIdType k = 0; k < 3; ++k)
      if (ids->GetId(k) < 0 || ids->GetId(k) >= poly->GetNumberOfPoints())
        throw InvalidInputError(what + ": triangle " + std::to_string(mesh.triangles.size()) +
                                " has a vertex index out of range (" +
                                std::to_string(ids->GetId(k)) + " of " +
                                std::to_string(poly->GetNumberOfPoints()) + " points)");
    mesh.triangles.push_back({static_cast<int>(ids->GetId(0)), static_cast<int>(ids->GetId(1)),
                              static_cast<int>(ids->GetId(2))});
  }
  auto copy_arrays = [](vtkDataSetAttributes* attributes,
                        std::map<std::string, std::vector<double>>& out, vtkIdType expected) {
    for (int a = 0; a < attributes->GetNumberOfArrays(); ++a) {
      vtkDataArray* array = attributes->GetArray(a);
      if (!array || !array->GetName() || array->GetNumberOfComponents() != 1) continue;
      if (array->GetNumberOfTuples() != expected) continue;
      auto& values = out[array->GetName()];
      values.resize(static_cast<std::size_t>(expected));
      for (vtkIdType i = 0; i < expected; ++i)
        values[static_cast<std::size_t>(i)] = array->GetTuple1(i);
    }
  };
  copy_arrays(poly->GetPointData(), mesh.point_data, poly->GetNumberOfPoints());
  if (static_cast<vtkIdType>(mesh.triangles.size()) == poly->GetNumberOfCells())
    copy_arrays(poly->GetCellData(), mesh.cell_data, poly->GetNumberOfCells());
  if (mesh.triangles.empty()) throw InvalidInputError(what + " holds no triangles");
  return mesh;
}

vtkSmartPointer<vtkPolyData> to_vtk_polydata(const TriangleMesh& mesh, bool with_arrays) {
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(mesh.vertices.size()));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    points->SetPoint(static_cast<vtkIdType>(i), mesh.vertices[i].data());
  vtkNew<vtkCellArray> cells;
  for (const auto& t : mesh.triangles) {
    const vtkIdType ids[3] = {t[0], t[1], t[2]};
    cells->InsertNextCell(3, ids);
  }
  poly->SetPoints(points);
  poly->SetPolys(cells);
  if (!with_arrays) return poly;
  for (const auto& [name, values] : mesh.point_data)
    if (values.size() == mesh.vertices.size()) add_array(poly->GetPointData(), name, values);
  for (const auto& [name, values] : mesh.cell_data)
    if (values.size() == mesh.triangles.size()) add_array(poly->GetCellData(), name, values);
  return poly;
}

void write_mesh(const fs::path& path, const TriangleMesh& mesh) {
  write_mesh(path, mesh, mesh_format_from_string(path.extension().string()));
}

void write_mesh(const fs::path& path, const TriangleMesh& mesh, MeshFormat format) {
  write_atomically_with(path, [&](const fs::path& tmp) {
    bool ok = true;
    if (format == MeshFormat::Off) {
      std::vector<SoupPoint> points;
      points.reserve(mesh.vertices.size());
      for (const auto& v : mesh.vertices) points.emplace_back(v.x(), v.y(), v.z());
      std::vector<std::vector<std::size_t>> faces;
      faces.reserve(mesh.triangles.size());
      for (const auto& t : mesh.triangles)
        faces.push_back({std::size_t(t[0]), std::size_t(t[1]), std::size_t(t[2])});
      ok = CGAL::IO::write_polygon_soup(tmp.string(), points, faces,
                                        CGAL::parameters::stream_precision(17));
    } else {
      auto poly = to_vtk_polydata(mesh, true);
      if (format == MeshFormat::Vtp) {
        vtkNew<vtkXMLPolyDataWriter> writer;
        writer->SetFileName(tmp.c_str());
        writer->SetInputData(poly);
        writer->SetDataModeToBinary();
        ok = writer->Write() == 1;
      } else if (format == MeshFormat::Stl) {
        vtkNew<vtkSTLWriter> writer;
        writer->SetFileName(tmp.c_str());
        writer->SetInputData(poly);
        writer->SetFileTypeToBinary();
        ok = writer->Write() == 1;
      } else if (format == MeshFormat::Ply) {
        vtkNew<vtkPLYWriter> writer;
        writer->SetFileName(tmp.c_str());
        writer->SetInputData(poly);
        writer->SetFileTypeToBinary();
        ok = writer->Write() == 1;
      } else {
        vtkNew<vtkOBJWriter> writer;
        writer->SetFileName(tmp.c_str());
        writer->SetInputData(poly);
        ok = writer->Write() == 1;
      }
    }
    if (!ok) throw IoError("cannot write mesh '" + path.string() + "'");
  });
}

TriangleMesh read_mesh(const fs::path& path) {
  if (!fs::exists(path)) throw IoError("mesh file '" + path.string() + "' does not exist");
  if (!fs::is_regular_file(path))
    throw IoError("mesh file '" + path.string() + "' is not a regular file");
  const MeshFormat format = mesh_format_from_string(path.extension().string());
  if (format == MeshFormat::Off || format == MeshFormat::Ply || format == MeshFormat::Obj)
    return read_soup(path, format);
  vtkSmartPointer<vtkPolyData> poly;
  VtkErrorCapture capture;
  if (format == MeshFormat::Vtp) {
    vtkNew<vtkXMLPolyDataReader> reader;
    if (!reader->CanReadFile(path.c_str()))
      throw InvalidInputError("mesh '" + path.string() + "': not a readable .vtp file");
    reader->SetFileName(path.c_str());
    reader->Update();
    poly = reader->GetOutput();
  } else if (format == MeshFormat::Stl) {
    check_stl(path);
    vtkNew<vtkSTLReader> reader;
    reader->SetFileName(path.c_str());
    reader->MergingOn();
    reader->Update();
    poly = reader->GetOutput();
  }
  if (!capture.error().empty())
    throw InvalidInputError("mesh '" + path.string() + "': not a valid " +
                            path.extension().string() + " file (" + capture.error() + ")");
  if (!poly || poly->GetNumberOfPoints() == 0)
    throw InvalidInputError("mesh '" + path.string() + "' holds no points");
  return from_vtk_polydata(poly, "mesh '" + path.string() + "'");
}

void write_point_cloud_vtp(const fs::path& path, const PointCloud& cloud) {
  write_atomically_with(path, [&](const fs::path& tmp) {
    vtkNew<vtkPolyData> poly;
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    vtkNew<vtkCellArray> verts;
    for (std::size_t i = 0; i < cloud.points.size(); ++i) {
      const vtkIdType id = points->InsertNextPoint(cloud.points[i].data());
      verts->InsertNextCell(1, &id);
    }
    poly->SetPoints(points);
    poly->SetVerts(verts);
    for (const auto& [name, values] : cloud.point_data)
      if (values.size() == cloud.points.size()) add_array(poly->GetPointData(), name, values);
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetFileName(tmp.c_str());
    writer->SetInputData(poly);
    writer->SetDataModeToBinary();
    if (writer->Write() != 1) throw IoError("cannot write point cloud '" + path.string() + "'");
  });
}

}  // namespace rvbench
