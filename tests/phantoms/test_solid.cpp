// Analytic truth of the phantom solids: volumes, sections, distances.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>

#include "metrics/validity.h"
#include "phantoms/shapes.h"
#include "phantoms/solid.h"
#include "rvbench/errors.h"

using namespace rvbench;
using namespace rvbench::phantoms;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using nlohmann::json;
constexpr double kPi = std::numbers::pi;

namespace {
Solid sphere(double r, Vector3d c = Vector3d::Zero()) {
  return Solid::ellipsoid(c, Matrix3d::Identity(), Vector3d(r, r, r));
}
}  // namespace

TEST(Solid, EllipsoidVolumeByQuadratureMatchesClosedForm) {
  // Posed ellipsoid, volume by quadrature along an oblique axis: 1e-9 relative.
  const Matrix3d R = Eigen::AngleAxisd(0.4, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Solid e = Solid::ellipsoid(Vector3d(5, -3, 2), R, Vector3d(30, 22, 45));
  const double exact = 4.0 / 3.0 * kPi * 30 * 22 * 45 / 1000.0;
  EXPECT_NEAR(e.volume_ml(Vector3d(0.3, -0.2, 1.0)), exact, 1e-9 * exact);
}

TEST(Solid, SphereCutByPlaneMatchesSphericalCap) {
  // Kept part below z = h of a sphere R: V = sphere - cap of height t = R - h,
  // cap = pi t^2 (3R - t) / 3 (REFERENCE-VALUES.md).
  const double R = 30, h = 12, t = R - h;
  const Solid s = sphere(R) & Solid::half_space(Vector3d(0, 0, h), Vector3d(0, 0, 1));
  const double exact = (4.0 / 3.0 * kPi * R * R * R - kPi * t * t * (3 * R - t) / 3.0) / 1000.0;
  EXPECT_NEAR(s.volume_ml(), exact, 1e-9 * exact);
  // Tilted cut: the same cap, by symmetry of the sphere.
  const Vector3d n = Vector3d(0.3, 0.1, 1).normalized();
  const Solid tilted = sphere(R) & Solid::half_space(h * n, n);
  EXPECT_NEAR(tilted.volume_ml(), exact, 1e-9 * exact);
}

TEST(Solid, LensAreaOfTwoCirclesIsExact) {
  // Section of two intersecting spheres at z = 0: the lens formula of REFERENCE-VALUES.md.
  const double r1 = 20, r2 = 15, d = 25;
  const Solid lens = sphere(r1) & sphere(r2, Vector3d(d, 0, 0));
  const double exact =
      r1 * r1 * std::acos((d * d + r1 * r1 - r2 * r2) / (2 * d * r1)) +
      r2 * r2 * std::acos((d * d + r2 * r2 - r1 * r1) / (2 * d * r2)) -
      0.5 * std::sqrt((-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2));
  const Plane z0 = Plane::from_normal(Vector3d::Zero(), Vector3d::UnitZ());
  EXPECT_NEAR(lens.section_area_mm2(z0), exact, 1e-9 * exact);
  const Solid crescent = sphere(r1) - sphere(r2, Vector3d(d, 0, 0));
  EXPECT_NEAR(crescent.section_area_mm2(z0), kPi * r1 * r1 - exact, 1e-9 * exact);
}

TEST(Solid, OutflowVolumeAgreesAlongTwoAxes) {
  // The same volume from two section families: the quadrature meets 1e-9.
  const Solid s = Solid::from_json(make_rv_outflow({})->to_json()["solid"]);
  const double vz = s.volume_ml(Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(s.volume_ml(Eigen::Vector3d(1, 1, 0.2)), vz, 1e-9 * vz);
}

TEST(Solid, CrescentVolumeAgreesAlongTwoAxesAndWithMonteCarlo) {
  const auto shape = make_crescent_rv({});
  const Solid s = Solid::from_json(shape->to_json()["solid"]);
  const double vz = s.volume_ml(Vector3d::UnitZ());
  const double vx = s.volume_ml(Vector3d::UnitX());
  // Two independent quadratures (different section families) agree to 1e-9.
  EXPECT_NEAR(vz, vx, 1e-9 * vz);
  // Monte Carlo in the bounding box: 4e6 samples; 4 standard errors.
  auto [lo, hi] = s.bounds();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  const int n = 4'000'000;
  int in = 0;
  for (int k = 0; k < n; ++k) {
    const Vector3d p(lo.x() + (hi.x() - lo.x()) * u(rng), lo.y() + (hi.y() - lo.y()) * u(rng),
                     lo.z() + (hi.z() - lo.z()) * u(rng));
    in += s.inside(p) ? 1 : 0;
  }
  const double box = (hi - lo).prod() / 1000.0;
  const double f = static_cast<double>(in) / n;
  const double se = box * std::sqrt(f * (1 - f) / n);
  EXPECT_NEAR(box * f, vz, 4 * se);
}

TEST(Solid, ExactSectionAreaMatchesSampledPolygon) {
  const auto shape = make_rv_outflow({});
  for (double z : {-50.0, -20.0, 0.0, 15.0, 30.0}) {
    const Plane p = Plane::from_normal(Vector3d(0, 0, z), Vector3d::UnitZ());
    double polygon = 0, exact = 0;
    for (const auto& loop : shape->section(p, 0.2)) {
      exact += loop.exact_signed_area_mm2;
      for (std::size_t i = 0; i < loop.points.size(); ++i) {
        const Vector3d a = loop.points[i] - p.origin,
                       b = loop.points[(i + 1) % loop.points.size()] - p.origin;
        polygon += 0.5 * (a.dot(p.u) * b.dot(p.v) - a.dot(p.v) * b.dot(p.u));
      }
    }
    EXPECT_NEAR(exact, shape->section_area_mm2(p), 1e-9 * (1 + exact));
    // Chordal deficit of a 0.2 mm polygon: well under 0.1 %.
    EXPECT_NEAR(polygon, exact, 1e-3 * exact) << "z = " << z;
  }
}

TEST(Solid, SphereDistanceIsExact) {
  const auto shape = make_ellipsoid({Vector3d(25, 25, 25), {}});
  for (const Vector3d& p :
       {Vector3d(40, 0, 0), Vector3d(3, 4, 5), Vector3d(-10, 20, -30), Vector3d(0, 0, 1e-3)}) {
    const auto sp = shape->closest_surface_point(p);
    EXPECT_NEAR(sp.signed_distance_mm, p.norm() - 25, 1e-9);
    EXPECT_NEAR(sp.point.norm(), 25, 1e-9);
  }
}

TEST(Solid, CreaseSamplesDoNotDependOnWhichTransformedCopyAsksFirst) {
  // Transformed copies share one set of crease samples, computed on the
  // untransformed solid. Computed from the primitives of whichever copy
  // asked first, with its map undone, the last digits of every distance
  // would depend on that order (and, in a parallel study, on thread timing).
  const Solid crescent = Solid::from_json(make_crescent_rv({})->to_json()["solid"]);
  const Eigen::Affine3d ed =
      Eigen::Affine3d(Eigen::AngleAxisd(0.3, Vector3d(1, 2, 3).normalized())) *
      Eigen::Translation3d(4, -7, 2);
  const Eigen::Affine3d es = Eigen::Affine3d(Eigen::Scaling(Vector3d(0.8, 0.85, 0.9))) * ed;
  std::vector<Vector3d> probes;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0, 30);
  for (int k = 0; k < 50; ++k) probes.emplace_back(g(rng), g(rng), g(rng));
  auto distances = [&](const Solid& s) {
    std::vector<double> d;
    for (const auto& p : probes) d.push_back(s.closest_surface_point(p).signed_distance_mm);
    return d;
  };
  std::vector<double> es_second, es_first;
  {
    const Solid base = Solid::from_json(crescent.to_json());
    const Solid a = base.transformed(ed), b = base.transformed(es);
    (void)distances(a);
    es_second = distances(b);
  }
  {
    const Solid base = Solid::from_json(crescent.to_json());
    const Solid a = base.transformed(ed), b = base.transformed(es);
    es_first = distances(b);
    (void)distances(a);
  }
  ASSERT_EQ(es_first.size(), es_second.size());
  for (std::size_t i = 0; i < es_first.size(); ++i)
    EXPECT_EQ(es_first[i], es_second[i]) << "probe " << i;
}

TEST(Solid, ClosestPointAtTheCentreAndOnSymmetryPlanes) {
  // At an ellipsoid's centre the nearest surface points are the two ends of
  // its shortest axis; on a symmetry plane through the shortest axis, inside
  // and near the centre, they are off that plane. Points where a coordinate
  // is exactly zero used to give a foot a few micrometres off the surface,
  // which the boundary test then rejected: "no surface point found".
  const auto e = make_ellipsoid({Vector3d(20, 30, 45), {Vector3d::Zero(), Vector3d(10, 20, 30)}});
  const auto c = e->closest_surface_point(Vector3d(10, 20, 30));
  EXPECT_NEAR(c.signed_distance_mm, -20.0, 1e-9);
  EXPECT_NEAR(std::abs(c.point.x() - 10), 20.0, 1e-9);
  EXPECT_NEAR(c.point.y(), 20.0, 1e-9);
  EXPECT_NEAR(c.point.z(), 30.0, 1e-9);
  const auto s = make_ellipsoid({Vector3d(25, 25, 25), {}});
  EXPECT_NEAR(s->closest_surface_point(Vector3d::Zero()).signed_distance_mm, -25.0, 1e-9);
  // Inside, on the plane x = 0 through the shortest axis and near the
  // centre, the nearest surface points lie off the plane, near the ends of
  // that axis; the distance is checked against a dense sampling of the surface.
  for (const Vector3d& p : {Vector3d(0, 2, 0), Vector3d(0, 0, 3), Vector3d(0, 1e-3, -2e-3)}) {
    const Vector3d x = Vector3d(10, 20, 30) + p;
    const auto sp = e->closest_surface_point(x);
    double best = 1e300;
    for (int i = 0; i <= 400; ++i)
      for (int j = 0; j < 800; ++j) {
        const double th = kPi * i / 400, ph = 2 * kPi * j / 800;
        const Vector3d q =
            Vector3d(10, 20, 30) + Vector3d(20 * std::sin(th) * std::cos(ph),
                                            30 * std::sin(th) * std::sin(ph), 45 * std::cos(th));
        best = std::min(best, (q - x).norm());
      }
    // The sampling's spacing (at most 0.36 mm) bounds how far above the
    // exact distance its minimum can be: within 0.01 mm near the minor axis
    // ends, where the surface is flat to second order.
    EXPECT_LE(-sp.signed_distance_mm, best + 1e-9) << p.transpose();
    EXPECT_GT(-sp.signed_distance_mm, best - 0.01) << p.transpose();
    EXPECT_NEAR(e->closest_surface_point(sp.point).signed_distance_mm, 0.0, 1e-9);
  }
}

TEST(Solid, EllipsoidClosestPointIsTheNearestSurfacePoint) {
  // q is on the surface (its own closest point) and no nearby surface point
  // (other points projected onto the surface) is closer to p.
  const auto shape =
      make_ellipsoid({Vector3d(20, 30, 45), {Vector3d(10, 20, 30), Vector3d(1, 2, 3)}});
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0, 40), small(0, 2);
  for (int k = 0; k < 100; ++k) {
    const Vector3d p(g(rng), g(rng), g(rng));
    const auto sp = shape->closest_surface_point(p);
    EXPECT_NEAR(shape->closest_surface_point(sp.point).signed_distance_mm, 0.0, 1e-9);
    EXPECT_EQ(sp.signed_distance_mm < 0, shape->inside(p));
    for (int j = 0; j < 20; ++j) {
      const Vector3d other =
          shape->closest_surface_point(sp.point + Vector3d(small(rng), small(rng), small(rng)))
              .point;
      EXPECT_GE((other - p).norm(), std::abs(sp.signed_distance_mm) - 1e-9);
    }
  }
}

TEST(Solid, CrescentDistanceWithinStatedBoundOfDenseSurfaceSample) {
  const auto shape = make_crescent_rv({});
  struct {
    std::vector<Vector3d> vertices;
  } ref{shape->surface_samples(0.5)};
  // Dense truth sample: the samples lie on the surface (projected).
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<std::size_t> pick(0, ref.vertices.size() - 1);
  std::normal_distribution<double> g(0, 3);
  const double bound = shape->distance_bound_mm();
  EXPECT_LT(bound, 0.2);
  for (int k = 0; k < 200; ++k) {
    const Vector3d p = ref.vertices[pick(rng)] + Vector3d(g(rng), g(rng), g(rng));
    double brute = 1e300;
    for (const auto& v : ref.vertices) brute = std::min(brute, (v - p).norm());
    const double d = std::abs(shape->closest_surface_point(p).signed_distance_mm);
    // The exact distance never exceeds the distance to any surface point; the
    // reference vertices are <= 0.5 mm apart, so brute >= exact - 0.5.
    EXPECT_LE(d, brute + bound + 1e-9);
    EXPECT_GE(d, brute - 0.5);
  }
}

TEST(Solid, CrescentSectionCentroidLiesOutside) {
  const auto shape = make_crescent_rv({});
  const Plane p = Plane::from_normal(Vector3d(0, 0, -10), Vector3d::UnitZ());
  const auto loops = shape->section(p, 0.2);
  ASSERT_EQ(loops.size(), 1u);
  // Area centroid of the polygon.
  double a = 0;
  Eigen::Vector2d c(0, 0);
  const auto& pts = loops[0].points;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector2d u(pts[i].x(), pts[i].y()),
        v(pts[(i + 1) % pts.size()].x(), pts[(i + 1) % pts.size()].y());
    const double cr = u.x() * v.y() - u.y() * v.x();
    a += cr;
    c += (u + v) * cr;
  }
  c /= 3 * a;
  EXPECT_FALSE(shape->inside(Vector3d(c.x(), c.y(), -10))) << "centroid " << c.transpose();
}

TEST(Solid, ReferenceMeshIsClosedOutwardAndOnTheSurface) {
  const auto shape = make_truncated_ellipsoid({});
  const TriangleMesh m = shape->reference_mesh(1.0);
  double six_v = 0;
  for (const auto& t : m.triangles)
    six_v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]]));
  // Chordal deficit of a 1 mm mesh on radii >= 27 mm: well under 1 %.
  EXPECT_NEAR(six_v / 6000.0, shape->volume_ml(), 0.01 * shape->volume_ml());
  const auto& d = m.point_data.at("distance_to_truth_mm");
  ASSERT_EQ(d.size(), m.vertices.size());
  for (std::size_t i = 0; i < m.vertices.size(); i += 17) {
    const double exact = shape->closest_surface_point(m.vertices[i]).signed_distance_mm;
    EXPECT_NEAR(d[i], exact, 1e-6 + shape->distance_bound_mm());
  }
  for (const auto& v : shape->surface_samples(1.0))
    EXPECT_LT(std::abs(shape->closest_surface_point(v).signed_distance_mm),
              1e-6 + shape->distance_bound_mm());
}

TEST(Solid, ReferenceMeshesAreValidSurfaces) {
  // Projecting every vertex onto the exact surface folds triangles at creases (crescent at 2 mm:
  // 307 crossing face pairs) and left triangles with coincident corners where a grid sample was
  // exactly zero (ellipsoid at 3 mm: 120). Now a move that folds, flattens or crosses a triangle is
  // halved until it does not, on a grid offset from the shapes' symmetry planes. Measured: every
  // vertex within the distance bound on the ellipsoid; on the crescent 77-98 of 8-35k vertices
  // short of the surface, by at most 0.31 mm at 1 mm and 0.63 mm at 2 mm (the horn tips), so the
  // bound below is 0.35 edge lengths.
  for (const char* family : {"ellipsoid", "truncated-ellipsoid", "crescent-rv", "rv-outflow"})
    for (double edge : {1.0, 2.0}) {
      const auto shape = make_shape(family, json::object());
      const TriangleMesh m = shape->reference_mesh(edge);
      const MeshValidity v = check_validity(m);
      EXPECT_TRUE(v.valid()) << family << " at " << edge << " mm: " << v.summary();
      int short_of = 0;
      double worst = 0;
      for (double x : m.point_data.at("distance_to_truth_mm")) {
        short_of += std::abs(x) > shape->distance_bound_mm() + 1e-9;
        worst = std::max(worst, std::abs(x));
      }
      EXPECT_LT(short_of, static_cast<int>(m.vertices.size() / 100))
          << family << " at " << edge << " mm";
      EXPECT_LT(worst, 0.35 * edge) << family << " at " << edge << " mm";
      if (std::string(family) == "ellipsoid") {
        EXPECT_EQ(short_of, 0);
      }
    }
  // At 0.75 mm too, where the grid held samples within 1e-8 of zero.
  EXPECT_TRUE(check_validity(make_ellipsoid({})->reference_mesh(0.75)).valid());
  EXPECT_TRUE(check_validity(make_crescent_rv({})->reference_mesh(0.75)).valid());
}

TEST(Solid, JsonRoundTripKeepsTheShape) {
  const auto shape = make_rv_outflow({});
  const auto copy = shape_from_json(shape->to_json());
  EXPECT_DOUBLE_EQ(copy->volume_ml(), shape->volume_ml());
  const Plane p = Plane::from_normal(Vector3d(0, 0, 10), Vector3d(0.1, 0, 1));
  EXPECT_DOUBLE_EQ(copy->section_area_mm2(p), shape->section_area_mm2(p));
}

TEST(Solid, BadParametersAreRejected) {
  EXPECT_THROW(make_shape("ellipsoid", {{"semi_axes_mm", {-1, 2, 3}}}), InvalidInputError);
  EXPECT_THROW(make_shape("ellipsoid", {{"semi_axis", {1, 2, 3}}}),
               InvalidInputError);  // unknown key
  EXPECT_THROW(make_shape("truncated-ellipsoid", {{"base_height_mm", 500}}), InvalidInputError);
  EXPECT_THROW(make_shape("banana"), InvalidInputError);
  EXPECT_THROW(make_shape("mesh", {{"path", "/nonexistent.stl"}}), IoError);
}
