#pragma once
// Phantom shapes with exact truth. Local frame of every family: long axis
// along z, base toward +z, apex toward -z; then posed by `pose`.
#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "phantoms/solid.h"
#include "rvbench/triangle_mesh.h"

namespace rvbench::phantoms {

/// Rigid pose: rotation by Euler angles (degrees, applied z, then y, then x,
/// i.e. R = Rx * Ry * Rz), then translation (mm).
struct Pose {
  Eigen::Vector3d rotation_deg{0, 0, 0};
  Eigen::Vector3d translation_mm{0, 0, 0};
  Eigen::Affine3d matrix() const;
};

/// A shape with exact truth. All lengths in mm, volumes in mL, patient space.
class Shape {
 public:
  virtual ~Shape() = default;
  virtual std::string family() const = 0;
  /// Exact volume (closed form or quadrature to 1e-9 relative; see family).
  virtual double volume_ml() const = 0;
  virtual bool inside(const Eigen::Vector3d& p) const = 0;
  /// Closest point on the true surface and the signed distance (negative inside),
  /// within distance_bound_mm() of the exact value.
  virtual SurfacePoint closest_surface_point(const Eigen::Vector3d& p) const = 0;
  virtual double distance_bound_mm() const = 0;
  /// Exact planar section as closed loops sampled every <= max_spacing_mm.
  virtual std::vector<SectionLoop> section(const Plane& plane, double max_spacing_mm) const = 0;
  /// Exact section area (mm^2).
  virtual double section_area_mm2(const Plane& plane) const = 0;
  /// [min, max] of x . axis over the shape.
  virtual std::pair<double, double> extent_along(const Eigen::Vector3d& axis) const = 0;
  /// Unit long axis, pointing from base to apex.
  virtual Eigen::Vector3d long_axis() const = 0;
  /// The apex: the shape's extreme point along long_axis().
  virtual Eigen::Vector3d apex() const = 0;
  /// Image under an invertible affine map; volume scales by |det|.
  virtual std::unique_ptr<Shape> transformed(const Eigen::Affine3d& map) const = 0;
  /// A fine closed reference surface, valid (closed, manifold, outward, no
  /// degenerate or crossing faces): marching cubes (VTK flying edges) on the
  /// implicit function at grid spacing edge_mm, every vertex then moved
  /// toward its closest point on the exact surface, the whole way except
  /// where that folds, flattens or crosses a triangle (sharp creases, such
  /// as a crescent's horns): there the move is halved until it does not.
  /// point_data "distance_to_truth_mm" holds each vertex's exact signed
  /// distance (0 within distance_bound_mm() where it moved the whole way).
  /// Valid whenever the grid contour is: on the shipped families at 0.75-2 mm
  /// (at 3 mm, and at 0.75 mm on rv-outflow, the contour has a component of
  /// negative volume, a sampled pocket; check_validity says so).
  virtual TriangleMesh reference_mesh(double edge_mm) const = 0;
  /// Points on the exact surface (within distance_bound_mm()) covering it
  /// with spacing about edge_mm * sqrt(3): the marching-cubes vertices of
  /// the same grid (not offset), each projected onto the surface. What
  /// distances to truth sample the surface with (the reference mesh's
  /// vertices fold at creases).
  virtual std::vector<Eigen::Vector3d> surface_samples(double edge_mm) const = 0;
  /// Self-contained description from which shape_from_json() rebuilds it.
  virtual nlohmann::json to_json() const = 0;
};

struct EllipsoidParams {
  Eigen::Vector3d semi_axes_mm{30, 30, 45};  ///< x, y, z (z = long axis).
  Pose pose;
};

/// Ellipsoid cut by a base plane (LV-like). The plane passes through the
/// point (0, 0, base_height_mm) of the local frame, tilted by base_tilt_deg
/// about the local x axis; the part toward -z is kept.
struct TruncatedEllipsoidParams {
  Eigen::Vector3d semi_axes_mm{27, 27, 70};
  double base_height_mm = 25;
  double base_tilt_deg = 0;
  Pose pose;
};

/// Crescent RV: inside ellipsoid A (the RV free wall, centred at the local
/// origin), outside ellipsoid B (the septum bulging in; centre
/// septum_centre_mm), below the valve plane (as TruncatedEllipsoidParams).
/// Short-axis sections are crescents whose centroid can lie outside them.
struct CrescentRvParams {
  Eigen::Vector3d outer_semi_axes_mm{46, 42, 72};
  Eigen::Vector3d septum_semi_axes_mm{40, 40, 88};
  Eigen::Vector3d septum_centre_mm{-10, 0, 10};
  double base_height_mm = 20;
  double base_tilt_deg = 15;
  Pose pose;
};

/// Crescent RV plus its outflow tract: a circular tube of tract_radius_mm
/// starting at tract_start_mm (its lower cap, perpendicular to the tube),
/// along a direction tilted by tract_tilt_deg from +z toward tract_heading
/// (local xy), ending at the pulmonary-valve plane tract_length_mm along the
/// tube (perpendicular to it).
///
/// With the defaults the tube starts in the crescent's concavity, inside
/// the septum ellipsoid: over its first 25 mm (to the height of the valve
/// plane) 85-100 % of its cross-section lies there (sampled),
/// and its lower cap hangs free between the septal horns. So the short-axis
/// sections branch one-to-two where the tube's lower end leaves the body: a
/// hard case for matching, not an anatomical one (a real outflow tract
/// rises from the body and never enters the LV).
struct RvOutflowParams {
  CrescentRvParams body;
  double tract_radius_mm = 12;
  Eigen::Vector3d tract_start_mm{14, 8, 0};
  double tract_tilt_deg = 35;
  Eigen::Vector2d tract_heading{0.2, 1.0};
  double tract_length_mm = 45;
};

/// Any closed triangle mesh (VTP, STL, OBJ, PLY, OFF) as the shape.
/// Truth is its exact (divergence-theorem) volume; sections are plane-mesh
/// intersections; distances are exact point-triangle distances.
struct MeshShapeParams {
  std::filesystem::path path;
  /// Long axis base->apex in the mesh's frame; the apex is its extreme point.
  Eigen::Vector3d long_axis{0, 0, -1};
};

std::unique_ptr<Shape> make_ellipsoid(const EllipsoidParams& p);
std::unique_ptr<Shape> make_truncated_ellipsoid(const TruncatedEllipsoidParams& p);
std::unique_ptr<Shape> make_crescent_rv(const CrescentRvParams& p);
std::unique_ptr<Shape> make_rv_outflow(const RvOutflowParams& p);
std::unique_ptr<Shape> make_mesh_shape(const MeshShapeParams& p);

/// Families by name: "ellipsoid", "truncated-ellipsoid", "crescent-rv",
/// "rv-outflow", "mesh". `params` holds the family's fields (missing ones
/// take the defaults above); throws InvalidInputError for unknown families,
/// unknown fields or bad values (non-positive axes, ...).
std::unique_ptr<Shape> make_shape(const std::string& family,
                                  const nlohmann::json& params = nlohmann::json::object());
std::vector<std::string> shape_families();

/// Rebuilds a shape from Shape::to_json().
std::unique_ptr<Shape> shape_from_json(const nlohmann::json& j);

/// Builds the analytic Shape for a solid directly (tests, custom shapes).
std::unique_ptr<Shape> make_solid_shape(const std::string& family, Solid solid,
                                        const Eigen::Vector3d& long_axis, double volume_ml = -1);

}  // namespace rvbench::phantoms
