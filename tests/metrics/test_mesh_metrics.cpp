// Volume, distances, quality and validity on meshes with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "metrics/distance.h"
#include "metrics/quality.h"
#include "metrics/validity.h"
#include "metrics/volume.h"
#include "phantoms/shapes.h"
#include "rvbench/errors.h"

using namespace rvbench;
using Eigen::Vector3d;

namespace {
TriangleMesh tetrahedron(Vector3d offset = Vector3d::Zero(), double s = 1.0) {
  TriangleMesh m;
  m.vertices = {offset, offset + Vector3d(s, 0, 0), offset + Vector3d(0, s, 0),
                offset + Vector3d(0, 0, s)};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return m;
}
TriangleMesh merged(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh m = a;
  const int n = static_cast<int>(a.vertices.size());
  m.vertices.insert(m.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto t : b.triangles) m.triangles.push_back({t[0] + n, t[1] + n, t[2] + n});
  return m;
}
TriangleMesh one_triangle(Vector3d a, Vector3d b, Vector3d c) {
  TriangleMesh m;
  m.vertices = {a, b, c};
  m.triangles = {{0, 1, 2}};
  return m;
}
}  // namespace

TEST(Volume, TetrahedronAndErrors) {
  EXPECT_NEAR(mesh_volume_ml(tetrahedron(Vector3d(100, 200, 300), 10.0)), 1000.0 / 6.0 / 1000.0,
              1e-12);
  TriangleMesh open = tetrahedron();
  open.triangles.pop_back();
  EXPECT_THROW(mesh_volume_ml(open), InvalidInputError);  // never a silent number for an open mesh
  EXPECT_THROW(mesh_volume_ml(TriangleMesh{}), InvalidInputError);
  const auto e = volume_error(105, 100);
  EXPECT_DOUBLE_EQ(e.error_ml, 5);
  EXPECT_DOUBLE_EQ(e.error_percent, 5);
}

TEST(Quality, MatchesVerdictVectors) {
  // REFERENCE-VALUES.md, to the printed precision.
  struct Case {
    TriangleMesh m;
    double edge, aspect, radius, frob, angle, jac;
  };
  const std::vector<Case> cases = {
      {one_triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}), 1.414214, 1.393847, 1.207107, 1.154701, 45,
       0.816497},
      {one_triangle({0, 0, 0}, {4, 0, 0}, {2, 1, 0}), 1.788854, 2.445695, 2.647542, 1.876388,
       26.5651, 0.516398},
      {one_triangle({0, 0, 0}, {1, 0, 0}, {0.5, std::sqrt(3.0) / 2, 0}), 1, 1, 1, 1, 60, 1},
  };
  for (const auto& c : cases) {
    const auto q = mesh_quality(c.m);
    EXPECT_NEAR(q.per_triangle.at("edge_ratio")[0], c.edge, 5e-7);
    EXPECT_NEAR(q.per_triangle.at("aspect_ratio")[0], c.aspect, 5e-7);
    EXPECT_NEAR(q.per_triangle.at("radius_ratio")[0], c.radius, 5e-7);
    EXPECT_NEAR(q.per_triangle.at("aspect_frobenius")[0], c.frob, 5e-7);
    EXPECT_NEAR(q.per_triangle.at("min_angle_deg")[0], c.angle, 5e-5);
    EXPECT_NEAR(q.per_triangle.at("scaled_jacobian")[0], c.jac, 5e-7);
  }
  EXPECT_THROW(mesh_quality(TriangleMesh{}), InvalidInputError);
}

TEST(Quality, TheAngleMeasuresAloneGiveTheSameFigures) {
  // The studies ask for min angle and radius ratio only: every figure they
  // record must equal the full computation's, and the others are left out.
  const auto mesh = phantoms::make_ellipsoid({Vector3d(20, 14, 9), {}})->reference_mesh(1.5);
  const auto all = mesh_quality(mesh);
  MeshQualityParams p;
  p.all_measures = false;
  const auto some = mesh_quality(mesh, p);
  EXPECT_EQ(some.per_triangle.at("min_angle_deg"), all.per_triangle.at("min_angle_deg"));
  EXPECT_EQ(some.per_triangle.at("radius_ratio"), all.per_triangle.at("radius_ratio"));
  EXPECT_EQ(some.share_min_angle_30, all.share_min_angle_30);
  EXPECT_EQ(some.count_min_angle_below_10, all.count_min_angle_below_10);
  EXPECT_EQ(some.angle_histogram.counts, all.angle_histogram.counts);
  EXPECT_EQ(some.radius_ratio_histogram.counts, all.radius_ratio_histogram.counts);
  EXPECT_EQ(some.per_triangle.size(), 2u);
  EXPECT_EQ(all.per_triangle.size(), 6u);
  EXPECT_FALSE(some.summary.count("scaled_jacobian"));
}

TEST(Distance, ConcentricSpheresDifferByTheRadii) {
  const auto inner = phantoms::make_ellipsoid({Vector3d(20, 20, 20), {}})->reference_mesh(1.0);
  const auto outer = phantoms::make_ellipsoid({Vector3d(23, 23, 23), {}})->reference_mesh(1.0);
  const auto d = surface_distance(inner, outer);
  // Vertices lie on the spheres; faces sag inward by at most h^2 / (8 R) with
  // h <= 1.8 mm (marching-cubes edges up to sqrt(3) x 1 mm, projected): 0.02 mm.
  const double sag = 1.8 * 1.8 / (8 * 20);
  EXPECT_NEAR(d.hausdorff_mm, 3.0, d.bound_mm + sag);
  EXPECT_NEAR(d.mean_mm, 3.0, 2 * sag);
  EXPECT_EQ(d.vertex_distance_mm.size(), inner.vertices.size());
}

TEST(Distance, BoundHonouredAtAKnownWorstPoint) {
  // A flat 10 x 10 grid and a copy whose centre vertex is lifted by 1 mm: the
  // one-sided distance from the lifted surface is exactly 1 mm at that vertex.
  TriangleMesh flat;
  const int n = 11;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) flat.vertices.emplace_back(i, j, 0);
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i;
      flat.triangles.push_back({a, a + 1, a + n + 1});
      flat.triangles.push_back({a, a + n + 1, a + n});
    }
  TriangleMesh lifted = flat;
  lifted.vertices[static_cast<std::size_t>(5 * n + 5)].z() = 1.0;
  SurfaceDistanceParams p;
  p.hausdorff_bound_mm = 0.05;
  const auto d = surface_distance(lifted, flat, p);
  EXPECT_NEAR(d.a_to_b_max_mm, 1.0, p.hausdorff_bound_mm);
  EXPECT_LE(d.b_to_a_max_mm, 1.0 + p.hausdorff_bound_mm);
  EXPECT_NEAR(d.hausdorff_mm, 1.0, p.hausdorff_bound_mm);
}

TEST(Distance, HausdorffSameOnOneOrTwoThreads) {
  // Ellipsoids 20/21/22 and 21/22/24 mm: one-sided maxima differ, and the
  // concurrent result must equal the sequential one bit for bit.
  const auto a = phantoms::make_ellipsoid({Vector3d(20, 21, 22), {}})->reference_mesh(1.5);
  const auto b = phantoms::make_ellipsoid({Vector3d(21, 22, 24), {}})->reference_mesh(1.5);
  const auto one = hausdorff_distance(a, b, 0.05, false);
  const auto two = hausdorff_distance(a, b, 0.05, true);
  EXPECT_EQ(one.a_to_b_mm, two.a_to_b_mm);
  EXPECT_EQ(one.b_to_a_mm, two.b_to_a_mm);
  // The largest axis difference is 2 mm, along z; faces sag by <= 1.8^2/(8*20) mm.
  EXPECT_NEAR(two.hausdorff_mm, 2.0, two.bound_mm + 1.8 * 1.8 / (8 * 20));
  EXPECT_EQ(two.hausdorff_mm, surface_distance(a, b).hausdorff_mm);
  EXPECT_THROW(hausdorff_distance(a, TriangleMesh{}, 0.05), InvalidInputError);
  EXPECT_THROW(hausdorff_distance(a, b, 0.0), InvalidInputError);
}

TEST(Distance, BoundHonouredWhereTheMaximumIsInsideATriangle) {
  // From the square [0,10]^2 (z = 0, two triangles) to two large walls in the
  // planes x = 0 and x = 10, the distance is min(x, 10 - x): 0 at every
  // corner, exactly 5 mm along the line x = 5 inside both triangles. Each
  // algorithm must report 5 within its bound; the subdivision one reports a
  // distance it evaluated, so never above 5.
  TriangleMesh square;
  square.vertices = {Vector3d(0, 0, 0), Vector3d(10, 0, 0), Vector3d(10, 10, 0),
                     Vector3d(0, 10, 0)};
  square.triangles = {{0, 1, 2}, {0, 2, 3}};
  TriangleMesh walls;
  for (double x : {0.0, 10.0}) {
    const int k = static_cast<int>(walls.vertices.size());
    walls.vertices.insert(walls.vertices.end(),
                          {Vector3d(x, -100, -100), Vector3d(x, 100, -100), Vector3d(x, 0, 100)});
    walls.triangles.push_back({k, k + 1, k + 2});
  }
  for (double bound : {0.05, 0.01}) {
    const auto sub =
        hausdorff_distance(square, walls, bound, false, HausdorffAlgorithm::Subdivision);
    EXPECT_LE(sub.a_to_b_mm, 5.0);
    EXPECT_GE(sub.a_to_b_mm, 5.0 - bound);
    EXPECT_GT(sub.evaluated_points, 4);
    const auto cgal = hausdorff_distance(square, walls, bound, false, HausdorffAlgorithm::Cgal);
    EXPECT_NEAR(cgal.a_to_b_mm, 5.0, bound);
  }
}

TEST(Distance, SubdivisionAgreesWithCgal) {
  // Both algorithms are within the bound of the exact value, so within twice
  // the bound of each other: on a uniform 1 mm gap (no triangle can be
  // culled) and on a gap varying from 0 to 2 mm, in both directions.
  const auto a = phantoms::make_ellipsoid({Vector3d(20, 21, 22), {}})->reference_mesh(1.5);
  for (const Vector3d& axes : {Vector3d(21, 22, 23), Vector3d(22, 21, 20)}) {
    const auto b = phantoms::make_ellipsoid({axes, {}})->reference_mesh(1.5);
    const double bound = 0.05;
    const auto sub = hausdorff_distance(a, b, bound, true, HausdorffAlgorithm::Subdivision);
    const auto cgal = hausdorff_distance(a, b, bound, true, HausdorffAlgorithm::Cgal);
    EXPECT_NEAR(sub.a_to_b_mm, cgal.a_to_b_mm, 2 * bound);
    EXPECT_NEAR(sub.b_to_a_mm, cgal.b_to_a_mm, 2 * bound);
    EXPECT_GT(sub.evaluated_points,
              static_cast<long long>(a.vertices.size() + b.vertices.size()) - 1);
  }
}

TEST(Distance, ToExactTruth) {
  const auto shape = phantoms::make_ellipsoid({Vector3d(20, 20, 20), {}});
  const auto mesh = phantoms::make_ellipsoid({Vector3d(21, 21, 21), {}})->reference_mesh(1.0);
  const auto ref = shape->reference_mesh(0.5);
  const auto d = surface_distance_to_truth(
      mesh, [&](const Vector3d& p) { return shape->closest_surface_point(p).signed_distance_mm; },
      shape->distance_bound_mm(), ref.vertices, 0.9);
  EXPECT_NEAR(d.hausdorff_mm, 1.0, d.bound_mm);
  for (double v : d.vertex_distance_mm) EXPECT_NEAR(v, 1.0, 1e-9);  // vertices exactly 1 mm outside
}

TEST(Distance, ByRegionWhereTheErrorFalls) {
  // A sphere of radius 20 against the truth of radius 20, except that the
  // mesh's upper third (z > 20/3) is pushed 2 mm out: the error lies in
  // region 2 only. Regions: thirds of z in [-20, 20].
  const auto shape = phantoms::make_ellipsoid({Vector3d(20, 20, 20), {}});
  auto mesh = shape->reference_mesh(1.0);
  for (auto& v : mesh.vertices)
    if (v.z() > 7.5) v *= 22.0 / v.norm();
  const auto ref = shape->reference_mesh(0.5);
  SurfaceDistanceParams p;
  p.region_count = 3;
  p.region_of = [](const Vector3d& x) {
    return std::clamp(static_cast<int>((x.z() + 20) / (40.0 / 3)), 0, 2);
  };
  const auto d = surface_distance_to_truth(
      mesh, [&](const Vector3d& q) { return shape->closest_surface_point(q).signed_distance_mm; },
      shape->distance_bound_mm(), ref.vertices, 0.9, p);
  ASSERT_EQ(d.regions.size(), 3u);
  int samples = 0;
  for (const auto& r : d.regions) samples += r.samples;
  EXPECT_EQ(samples, d.samples);  // every sample lies in one of the thirds
  // Lower and middle thirds: the reference mesh's chords only (edge 1 mm on
  // radius 20: sag below 0.01 mm), except near z = 7.5 where the step
  // between the pushed and the kept vertices begins (in the middle third).
  EXPECT_LT(d.regions[0].max_mm, 0.05);
  EXPECT_LT(d.regions[1].mean_mm, 0.1);
  // Upper third: pushed 2 mm, its samples (mostly above the step) at about 2.
  EXPECT_NEAR(d.regions[2].p95_mm, 2.0, 0.05);
  EXPECT_GT(d.regions[2].mean_mm, 1.5);
  EXPECT_NEAR(d.regions[2].max_mm, d.hausdorff_mm, 1e-9);
  // No regions without a function.
  SurfaceDistanceParams bad;
  bad.region_count = 3;
  EXPECT_THROW(
      surface_distance_to_truth(
          mesh,
          [&](const Vector3d& q) { return shape->closest_surface_point(q).signed_distance_mm; },
          shape->distance_bound_mm(), ref.vertices, 0.9, bad),
      InvalidInputError);
}

TEST(Validity, ClosedTetrahedronIsValid) {
  const auto v = check_validity(tetrahedron());
  EXPECT_TRUE(v.valid()) << v.summary();
  EXPECT_EQ(v.euler_characteristic, 2);
  EXPECT_EQ(v.genus, 0);
  EXPECT_EQ(v.components, 1);
}

TEST(Validity, FlagsEachDefect) {
  TriangleMesh hole = tetrahedron();
  hole.triangles.pop_back();
  EXPECT_GT(check_validity(hole).boundary_edges, 0);
  EXPECT_FALSE(check_validity(hole).valid());

  TriangleMesh flipped = tetrahedron();
  std::swap(flipped.triangles[1][1], flipped.triangles[1][2]);
  EXPECT_GT(check_validity(flipped).inconsistent_edges, 0);
  EXPECT_FALSE(check_validity(flipped).valid());

  TriangleMesh fin = tetrahedron();  // a third face on edge 0-1
  fin.vertices.emplace_back(0.5, -1, 0.5);
  fin.triangles.push_back({0, 1, 4});
  EXPECT_GT(check_validity(fin).non_manifold_edges, 0);

  // Two tetrahedra sharing one vertex only: the second's corner (-1,-1,-1)
  // is replaced by the first's vertex 0 at the origin.
  TriangleMesh bow = tetrahedron();
  const TriangleMesh second = tetrahedron(Vector3d(-1, -1, -1));
  bow.vertices.insert(bow.vertices.end(), second.vertices.begin() + 1, second.vertices.end());
  for (auto t : second.triangles) {
    for (auto& v : t) v = v == 0 ? 0 : v + 3;
    bow.triangles.push_back(t);
  }
  const auto vb = check_validity(bow);
  EXPECT_GT(vb.non_manifold_vertices, 0) << vb.summary();
  EXPECT_FALSE(vb.valid());

  const auto crossing = merged(tetrahedron(), tetrahedron(Vector3d(0.2, 0.2, 0.2)));
  const auto vc = check_validity(crossing);
  EXPECT_GT(vc.self_intersecting_pairs, 0) << vc.summary();
  EXPECT_FALSE(vc.valid());

  TriangleMesh degenerate = tetrahedron();
  degenerate.vertices[3] =
      Vector3d(0.5, 0.5, 0);  // apex moved into the base plane: zero-area faces
  degenerate.vertices[2] = Vector3d(0, 1, 0);
  degenerate.triangles.push_back({0, 0, 1});
  EXPECT_GT(check_validity(degenerate).degenerate_faces, 0);

  EXPECT_THROW(check_validity(TriangleMesh{}), InvalidInputError);
}
