#pragma once
// Analytic solids: boolean combinations (CSG) of ellipsoids, elliptic
// cylinders and half-spaces, with exact inside tests, exact planar sections
// (boundary made of exact conic arcs and segments; area by Green's theorem in
// closed form), exact volume by adaptive Gauss-Kronrod quadrature of the exact
// section area, and distances from exact closest points on each primitive.
#include <Eigen/Geometry>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace rvbench::phantoms {

/// A plane through `origin` with unit `normal`; in-plane axes u, v with
/// u x v = normal (patient space, mm).
struct Plane {
  Eigen::Vector3d origin{0, 0, 0};
  Eigen::Vector3d normal{0, 0, 1};
  Eigen::Vector3d u{1, 0, 0};
  Eigen::Vector3d v{0, 1, 0};
  /// A plane with the given normal and in-plane axes chosen deterministically.
  static Plane from_normal(const Eigen::Vector3d& origin, const Eigen::Vector3d& normal);
};

/// One closed boundary loop of a planar section: points in patient space
/// (mm), counter-clockwise about the plane normal for outer loops and
/// clockwise for holes; no point repeated. Every corner of the exact boundary
/// (where two primitive surfaces meet) is a vertex.
struct SectionLoop {
  std::vector<Eigen::Vector3d> points;
  double exact_signed_area_mm2 =
      0;  ///< Green's-theorem area of the exact loop (negative for holes).
};

/// Closest point on a solid's surface.
struct SurfacePoint {
  Eigen::Vector3d point{0, 0, 0};
  double signed_distance_mm = 0;  ///< Negative inside.
};

class Solid {
 public:
  struct Impl;
  /// Primitive builders. Each returns a solid holding one primitive.
  /// Ellipsoid: { centre + R diag(semi_axes) w : |w| <= 1 }, R a rotation.
  static Solid ellipsoid(const Eigen::Vector3d& centre, const Eigen::Matrix3d& rotation,
                         const Eigen::Vector3d& semi_axes_mm);
  /// Infinite elliptic cylinder along `axis` through `centre` with the given
  /// cross-section semi-axes along R's first two columns.
  static Solid cylinder(const Eigen::Vector3d& centre, const Eigen::Matrix3d& rotation,
                        double radius_u_mm, double radius_v_mm);
  /// Half-space { x : (x - point) . normal <= 0 }.
  static Solid half_space(const Eigen::Vector3d& point, const Eigen::Vector3d& normal);

  Solid operator&(const Solid& other) const;  ///< Intersection.
  Solid operator|(const Solid& other) const;  ///< Union.
  Solid operator-(const Solid& other) const;  ///< Difference.

  /// Image under an invertible affine map (ellipsoids stay ellipsoids, planes planes).
  Solid transformed(const Eigen::Affine3d& map) const;

  bool inside(const Eigen::Vector3d& p) const;
  /// Sign-correct implicit function (negative inside), not a distance.
  double implicit(const Eigen::Vector3d& p) const;

  /// Exact section by `plane`: its boundary loops, sampled with at most
  /// `max_spacing_mm` between consecutive points. Throws InvalidInputError when
  /// the plane is parallel to a cylinder axis (the section would be unbounded).
  std::vector<SectionLoop> section(const Plane& plane, double max_spacing_mm) const;
  /// Exact area of the section (mm^2), closed form per arc.
  double section_area_mm2(const Plane& plane) const;

  /// Exact volume (mL): tanh-sinh quadrature (Boost.Math, tolerance 1e-13)
  /// of the exact section area along `axis`, split at the primitives'
  /// extents and at every change of the section's topology (located by
  /// bisection to 1e-15 relative), so each piece is smooth inside.
  double volume_ml(const Eigen::Vector3d& axis = Eigen::Vector3d::UnitZ()) const;

  /// Range [min, max] of x . axis over the solid (mm), found from exact
  /// section areas by bisection to 1e-6 mm.
  std::pair<double, double> extent_along(const Eigen::Vector3d& axis) const;

  /// Closest surface point. The distance is the minimum over (a) each
  /// primitive's exact closest point when it lies on the solid's boundary and
  /// (b) sampled crease points (where two primitive surfaces meet), sampled
  /// with spacing crease_spacing_mm(); the result is within that spacing of
  /// the exact distance (see crease_spacing_mm()).
  SurfacePoint closest_surface_point(const Eigen::Vector3d& p) const;
  double crease_spacing_mm() const;

  /// Bounding box of the union of the primitives' bounded parts (mm).
  std::pair<Eigen::Vector3d, Eigen::Vector3d> bounds() const;

  nlohmann::json to_json() const;
  static Solid from_json(const nlohmann::json& j);

 private:
  explicit Solid(std::shared_ptr<const Impl> impl);
  std::shared_ptr<const Impl> impl_;
};

}  // namespace rvbench::phantoms
