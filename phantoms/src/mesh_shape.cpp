// A closed triangle mesh as a phantom shape (VTK for distances and sections).
#include <vtkCellArray.h>
#include <vtkCutter.h>
#include <vtkIdList.h>
#include <vtkImplicitPolyDataDistance.h>
#include <vtkMassProperties.h>
#include <vtkNew.h>
#include <vtkPlane.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStripper.h>
#include <vtkTriangleFilter.h>

#include <mutex>

#include "metrics/mesh_io.h"
#include "metrics/vtk_adapter.h"
#include "phantoms/shapes.h"
#include "rvbench/errors.h"
#include "rvbench/polygon.h"

namespace rvbench::phantoms {
using Eigen::Affine3d;
using Eigen::Vector2d;
using Eigen::Vector3d;
using nlohmann::json;

namespace {

class MeshShape final : public Shape {
 public:
  MeshShape(TriangleMesh mesh, std::string path, Vector3d axis, Affine3d map)
      : mesh_(std::move(mesh)), path_(std::move(path)), axis_(axis.normalized()), map_(map) {
    poly_ = to_vtk_polydata(mesh_);
    vtkNew<vtkMassProperties> mass;
    mass->SetInputData(poly_);
    mass->Update();
    volume_ml_ = mass->GetVolume() / 1000.0;
    double best = -1e300;
    for (const auto& v : mesh_.vertices)
      if (v.dot(axis_) > best) {
        best = v.dot(axis_);
        apex_ = v;
      }
    distance_ = vtkSmartPointer<vtkImplicitPolyDataDistance>::New();
    distance_->SetInput(poly_);
  }
  std::string family() const override { return "mesh"; }
  double volume_ml() const override { return volume_ml_; }
  bool inside(const Vector3d& p) const override {
    return closest_surface_point(p).signed_distance_mm < 0;
  }
  SurfacePoint closest_surface_point(const Vector3d& p) const override {
    double closest[3];
    double x[3] = {p.x(), p.y(), p.z()};
    std::lock_guard<std::mutex> lock(mutex_);  // VTK's locator is not thread-safe
    const double d = distance_->EvaluateFunctionAndGetClosestPoint(x, closest);
    return {Vector3d(closest[0], closest[1], closest[2]), d};
  }
  double distance_bound_mm() const override { return 1e-9; }
  std::vector<SectionLoop> section(const Plane& plane, double max_spacing_mm) const override {
    vtkNew<vtkPlane> cut_plane;
    cut_plane->SetOrigin(plane.origin.data());
    cut_plane->SetNormal(plane.normal.data());
    vtkNew<vtkCutter> cutter;
    cutter->SetCutFunction(cut_plane);
    cutter->SetInputData(poly_);
    vtkNew<vtkStripper> stripper;
    stripper->SetInputConnection(cutter->GetOutputPort());
    stripper->JoinContiguousSegmentsOn();
    stripper->Update();
    vtkPolyData* lines = stripper->GetOutput();
    std::vector<std::vector<Vector2d>> loops2;
    vtkNew<vtkIdList> ids;
    lines->GetLines()->InitTraversal();
    while (lines->GetLines()->GetNextCell(ids)) {
      std::vector<Vector2d> loop;
      for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) {
        double q[3];
        lines->GetPoint(ids->GetId(k), q);
        const Vector3d d = Vector3d(q[0], q[1], q[2]) - plane.origin;
        loop.emplace_back(d.dot(plane.u), d.dot(plane.v));
      }
      if (loop.size() > 1 && (loop.front() - loop.back()).norm() < 1e-9) loop.pop_back();
      if (loop.size() >= 3) loops2.push_back(std::move(loop));
    }
    std::vector<SectionLoop> out;
    for (std::size_t i = 0; i < loops2.size(); ++i) {
      auto loop = loops2[i];
      int depth = 0;
      for (std::size_t j = 0; j < loops2.size(); ++j)
        if (j != i && point_in_polygon(loop.front(), loops2[j])) ++depth;
      const bool hole = depth % 2 == 1;
      if ((signed_area(loop) > 0) == hole) std::reverse(loop.begin(), loop.end());
      SectionLoop sl;
      sl.exact_signed_area_mm2 = signed_area(loop);
      for (std::size_t k = 0; k < loop.size(); ++k) {
        const Vector2d a = loop[k], b = loop[(k + 1) % loop.size()];
        const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / max_spacing_mm)));
        for (int s = 0; s < n; ++s) {
          const Vector2d w = a + (b - a) * (static_cast<double>(s) / n);
          sl.points.push_back(plane.origin + w.x() * plane.u + w.y() * plane.v);
        }
      }
      out.push_back(std::move(sl));
    }
    return out;
  }
  double section_area_mm2(const Plane& plane) const override {
    double a = 0;
    for (const auto& l : section(plane, 1e9)) a += l.exact_signed_area_mm2;
    return a;
  }
  std::pair<double, double> extent_along(const Vector3d& axis) const override {
    double lo = 1e300, hi = -1e300;
    for (const auto& v : mesh_.vertices) {
      lo = std::min(lo, v.dot(axis.normalized()));
      hi = std::max(hi, v.dot(axis.normalized()));
    }
    return {lo, hi};
  }
  Vector3d long_axis() const override { return axis_; }
  Vector3d apex() const override { return apex_; }
  std::unique_ptr<Shape> transformed(const Affine3d& map) const override {
    TriangleMesh m = mesh_;
    for (auto& v : m.vertices) v = map * v;
    if (map.linear().determinant() < 0)
      for (auto& t : m.triangles) std::swap(t[1], t[2]);
    return std::make_unique<MeshShape>(std::move(m), path_, (map.linear() * axis_).normalized(),
                                       map * map_);
  }
  TriangleMesh reference_mesh(double) const override { return mesh_; }
  std::vector<Vector3d> surface_samples(double) const override { return mesh_.vertices; }
  json to_json() const override {
    json m = json::array();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) m.push_back(map_.matrix()(r, c));
    const Vector3d base_axis = (map_.linear().inverse() * axis_).normalized();
    return json{{"family", "mesh"},
                {"path", path_},
                {"long_axis", {base_axis.x(), base_axis.y(), base_axis.z()}},
                {"map", m},
                {"volume_ml", volume_ml_}};
  }

 private:
  TriangleMesh mesh_;
  std::string path_;
  Vector3d axis_;
  Affine3d map_;
  vtkSmartPointer<vtkPolyData> poly_;
  vtkSmartPointer<vtkImplicitPolyDataDistance> distance_;
  mutable std::mutex mutex_;
  double volume_ml_ = 0;
  Vector3d apex_{0, 0, 0};
};

}  // namespace

std::unique_ptr<Shape> make_mesh_shape(const MeshShapeParams& p) {
  TriangleMesh mesh = read_mesh(p.path);
  if (!(p.long_axis.norm() > 0)) throw InvalidInputError("mesh shape: long_axis must be non-zero");
  auto shape = std::make_unique<MeshShape>(std::move(mesh), p.path.string(), p.long_axis,
                                           Affine3d::Identity());
  if (!(shape->volume_ml() > 0))
    throw InvalidInputError(
        "mesh shape '" + p.path.string() +
        "': the mesh does not enclose a positive volume (open or inward-oriented?)");
  return shape;
}

}  // namespace rvbench::phantoms
