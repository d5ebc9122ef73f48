#include "phantoms/shapes.h"

#include <cmath>
#include <numbers>

#include "rvbench/errors.h"

namespace rvbench::phantoms {
using Eigen::Affine3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using nlohmann::json;

TriangleMesh implicit_reference_mesh(const std::function<double(const Vector3d&)>& implicit,
                                     const std::function<Vector3d(const Vector3d&)>& project,
                                     const Vector3d& lo, const Vector3d& hi, double edge_mm);
std::vector<Vector3d> implicit_surface_samples(
    const std::function<double(const Vector3d&)>& implicit,
    const std::function<Vector3d(const Vector3d&)>& project, const Vector3d& lo, const Vector3d& hi,
    double edge_mm);

Affine3d Pose::matrix() const {
  constexpr double d2r = std::numbers::pi / 180.0;
  const Matrix3d R = (Eigen::AngleAxisd(rotation_deg.x() * d2r, Vector3d::UnitX()) *
                      Eigen::AngleAxisd(rotation_deg.y() * d2r, Vector3d::UnitY()) *
                      Eigen::AngleAxisd(rotation_deg.z() * d2r, Vector3d::UnitZ()))
                         .toRotationMatrix();
  Affine3d a = Affine3d::Identity();
  a.linear() = R;
  a.translation() = translation_mm;
  return a;
}

namespace {

constexpr double kD2R = std::numbers::pi / 180.0;

class SolidShape final : public Shape {
 public:
  SolidShape(std::string family, Solid solid, Vector3d axis, double volume_ml)
      : family_(std::move(family)), solid_(std::move(solid)), axis_(axis.normalized()) {
    volume_ml_ = volume_ml >= 0 ? volume_ml : solid_.volume_ml(axis_);
    const auto [lo, hi] = solid_.extent_along(axis_);
    (void)lo;
    // The apex: centre of the (vanishing) section just inside the extreme.
    const double s = hi - 1e-6;
    const auto loops = solid_.section(Plane::from_normal(s * axis_, axis_), 1e-4);
    Vector3d sum = Vector3d::Zero();
    int count = 0;
    for (const auto& l : loops)
      for (const auto& p : l.points) {
        sum += p;
        ++count;
      }
    apex_ = count > 0 ? Vector3d(sum / count + 1e-6 * axis_) : Vector3d(hi * axis_);
  }
  SolidShape(std::string family, Solid solid, Vector3d axis, double volume_ml, Vector3d apex)
      : family_(std::move(family)),
        solid_(std::move(solid)),
        axis_(axis.normalized()),
        apex_(apex),
        volume_ml_(volume_ml) {}

  std::string family() const override { return family_; }
  double volume_ml() const override { return volume_ml_; }
  bool inside(const Vector3d& p) const override { return solid_.inside(p); }
  SurfacePoint closest_surface_point(const Vector3d& p) const override {
    return solid_.closest_surface_point(p);
  }
  double distance_bound_mm() const override { return solid_.crease_spacing_mm(); }
  std::vector<SectionLoop> section(const Plane& plane, double spacing) const override {
    return solid_.section(plane, spacing);
  }
  double section_area_mm2(const Plane& plane) const override {
    return solid_.section_area_mm2(plane);
  }
  std::pair<double, double> extent_along(const Vector3d& axis) const override {
    return solid_.extent_along(axis);
  }
  Vector3d long_axis() const override { return axis_; }
  Vector3d apex() const override { return apex_; }
  std::unique_ptr<Shape> transformed(const Affine3d& map) const override {
    const Vector3d axis = (map.linear() * axis_).normalized();
    return std::make_unique<SolidShape>(family_, solid_.transformed(map), axis,
                                        volume_ml_ * std::abs(map.linear().determinant()),
                                        map * apex_);
  }
  TriangleMesh reference_mesh(double edge_mm) const override {
    auto [lo, hi] = solid_.bounds();
    return implicit_reference_mesh(
        [&](const Vector3d& p) { return solid_.implicit(p); },
        [&](const Vector3d& p) { return solid_.closest_surface_point(p).point; }, lo, hi, edge_mm);
  }
  std::vector<Vector3d> surface_samples(double edge_mm) const override {
    auto [lo, hi] = solid_.bounds();
    return implicit_surface_samples(
        [&](const Vector3d& p) { return solid_.implicit(p); },
        [&](const Vector3d& p) { return solid_.closest_surface_point(p).point; }, lo, hi, edge_mm);
  }
  json to_json() const override {
    return json{{"family", family_},
                {"solid", solid_.to_json()},
                {"long_axis", {axis_.x(), axis_.y(), axis_.z()}},
                {"apex", {apex_.x(), apex_.y(), apex_.z()}},
                {"volume_ml", volume_ml_}};
  }

 private:
  std::string family_;
  Solid solid_;
  Vector3d axis_;
  Vector3d apex_{0, 0, 0};
  double volume_ml_ = 0;
};

Matrix3d identity() { return Matrix3d::Identity(); }

Solid base_cut(double height, double tilt_deg) {
  // Plane through (0,0,height), normal +z tilted about x; keep the side toward -z.
  const Vector3d n(0, -std::sin(tilt_deg * kD2R), std::cos(tilt_deg * kD2R));
  return Solid::half_space(Vector3d(0, 0, height), n);
}

void check_axes(const Vector3d& a, const char* what) {
  if (!a.allFinite() || a.minCoeff() <= 0)
    throw InvalidInputError(std::string(what) + ": semi-axes must be finite and > 0");
}

Solid crescent_solid(const CrescentRvParams& p) {
  check_axes(p.outer_semi_axes_mm, "crescent-rv outer_semi_axes_mm");
  check_axes(p.septum_semi_axes_mm, "crescent-rv septum_semi_axes_mm");
  if (std::abs(p.base_tilt_deg) >= 60)
    throw InvalidInputError("crescent-rv: |base_tilt_deg| must be < 60");
  if (p.base_height_mm >= p.outer_semi_axes_mm.z() || p.base_height_mm <= -p.outer_semi_axes_mm.z())
    throw InvalidInputError("crescent-rv: base plane misses the outer ellipsoid");
  const Solid a = Solid::ellipsoid(Vector3d::Zero(), identity(), p.outer_semi_axes_mm);
  const Solid b = Solid::ellipsoid(p.septum_centre_mm, identity(), p.septum_semi_axes_mm);
  return (a - b) & base_cut(p.base_height_mm, p.base_tilt_deg);
}

}  // namespace

std::unique_ptr<Shape> make_solid_shape(const std::string& family, Solid solid,
                                        const Vector3d& long_axis, double volume_ml) {
  return std::make_unique<SolidShape>(family, std::move(solid), long_axis, volume_ml);
}

std::unique_ptr<Shape> make_ellipsoid(const EllipsoidParams& p) {
  check_axes(p.semi_axes_mm, "ellipsoid");
  const Affine3d pose = p.pose.matrix();
  const Solid s = Solid::ellipsoid(Vector3d::Zero(), identity(), p.semi_axes_mm).transformed(pose);
  const double exact =
      4.0 / 3.0 * std::numbers::pi * p.semi_axes_mm.prod() / 1000.0;  // closed form
  return std::make_unique<SolidShape>("ellipsoid", s, pose.linear() * Vector3d(0, 0, -1), exact);
}

std::unique_ptr<Shape> make_truncated_ellipsoid(const TruncatedEllipsoidParams& p) {
  check_axes(p.semi_axes_mm, "truncated-ellipsoid");
  if (p.base_height_mm >= p.semi_axes_mm.z() || p.base_height_mm <= -p.semi_axes_mm.z())
    throw InvalidInputError("truncated-ellipsoid: base plane misses the ellipsoid");
  if (std::abs(p.base_tilt_deg) >= 60)
    throw InvalidInputError("truncated-ellipsoid: |base_tilt_deg| must be < 60");
  const Affine3d pose = p.pose.matrix();
  const Solid s = (Solid::ellipsoid(Vector3d::Zero(), identity(), p.semi_axes_mm) &
                   base_cut(p.base_height_mm, p.base_tilt_deg))
                      .transformed(pose);
  return std::make_unique<SolidShape>("truncated-ellipsoid", s, pose.linear() * Vector3d(0, 0, -1),
                                      -1);
}

std::unique_ptr<Shape> make_crescent_rv(const CrescentRvParams& p) {
  const Affine3d pose = p.pose.matrix();
  return std::make_unique<SolidShape>("crescent-rv", crescent_solid(p).transformed(pose),
                                      pose.linear() * Vector3d(0, 0, -1), -1);
}

std::unique_ptr<Shape> make_rv_outflow(const RvOutflowParams& p) {
  if (!(p.tract_radius_mm > 0) || !(p.tract_length_mm > 0))
    throw InvalidInputError("rv-outflow: tract radius and length must be > 0");
  if (!(p.tract_tilt_deg > 5 && p.tract_tilt_deg < 80))
    throw InvalidInputError(
        "rv-outflow: tract_tilt_deg must lie in (5, 80) so short-axis slices cut it obliquely");
  if (p.tract_heading.norm() <= 0)
    throw InvalidInputError("rv-outflow: tract_heading must be non-zero");
  const Eigen::Vector2d h = p.tract_heading.normalized();
  const double t = p.tract_tilt_deg * kD2R;
  const Vector3d axis(std::sin(t) * h.x(), std::sin(t) * h.y(), std::cos(t));
  Matrix3d R;
  const Vector3d e1 = axis.cross(Vector3d::UnitX()).norm() > 1e-6
                          ? axis.cross(Vector3d::UnitX()).normalized()
                          : axis.cross(Vector3d::UnitY()).normalized();
  R.col(0) = e1;
  R.col(1) = axis.cross(e1);
  R.col(2) = axis;
  const Solid tube = Solid::cylinder(p.tract_start_mm, R, p.tract_radius_mm, p.tract_radius_mm) &
                     Solid::half_space(p.tract_start_mm, -axis) &
                     Solid::half_space(p.tract_start_mm + p.tract_length_mm * axis, axis);
  const Affine3d pose = p.body.pose.matrix();
  return std::make_unique<SolidShape>("rv-outflow",
                                      (crescent_solid(p.body) | tube).transformed(pose),
                                      pose.linear() * Vector3d(0, 0, -1), -1);
}

std::unique_ptr<Shape> shape_from_json(const json& j) {
  try {
    const std::string family = j.at("family").get<std::string>();
    if (family == "mesh") {
      MeshShapeParams p;
      p.path = j.at("path").get<std::string>();
      const auto& a = j.at("long_axis");
      p.long_axis = Vector3d(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
      auto shape = make_mesh_shape(p);
      if (j.contains("map")) {
        Eigen::Affine3d m = Eigen::Affine3d::Identity();
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 4; ++c)
            m.matrix()(r, c) = j["map"].at(static_cast<std::size_t>(4 * r + c)).get<double>();
        return shape->transformed(m);
      }
      return shape;
    }
    const auto& a = j.at("long_axis");
    const auto& ap = j.at("apex");
    return std::make_unique<SolidShape>(
        family, Solid::from_json(j.at("solid")),
        Vector3d(a[0].get<double>(), a[1].get<double>(), a[2].get<double>()),
        j.at("volume_ml").get<double>(),
        Vector3d(ap[0].get<double>(), ap[1].get<double>(), ap[2].get<double>()));
  } catch (const json::exception& e) {
    throw InvalidInputError(std::string("shape description is malformed: ") + e.what());
  }
}

}  // namespace rvbench::phantoms
