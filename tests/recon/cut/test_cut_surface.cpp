// The surface between inside and outside tets (recon/src/cut/cut_surface.h) on
// a cube's tetrahedralisation, whose hull is known exactly.
#include <gtest/gtest.h>

#include "cut/cut_surface.h"
#include "cut/delaunay.h"
#include "metrics/validity.h"
#include "metrics/volume.h"
#include "rvbench/errors.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector3d;

namespace {
// A 10 mm cube's corners, its centre and unused points after them.
std::vector<Vector3d> cube_points() {
  std::vector<Vector3d> p;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) p.emplace_back(10.0 * i, 10.0 * j, 10.0 * k + 0.01 * (i + 2 * j));
  p.emplace_back(5, 5, 5);
  return p;
}
}  // namespace

TEST(CutSurface, AllTetsInsideGiveTheOutwardHull) {
  const auto pts = cube_points();
  const TetMesh mesh = delaunay_tetrahedralize(pts, DelaunayBackend::TetGen);
  const std::vector<std::uint8_t> all(mesh.tets.size(), 1);
  const TriangleMesh s = extract_cut_surface(mesh, all, pts);
  const MeshValidity v = check_validity(s);
  EXPECT_TRUE(v.valid()) << v.summary();
  // The hull of the (slightly sheared) cube: 12 triangles over its 8
  // corners; the centre is not a surface vertex.
  EXPECT_EQ(s.triangles.size(), 12u);
  EXPECT_EQ(s.vertices.size(), 8u);
  // Volume of the sheared cube: the shear keeps it 1000 mm^3.
  EXPECT_NEAR(mesh_volume_ml(s), 1.0, 1e-12);
}

TEST(CutSurface, OneTetInsideGivesItsFourFacesOutward) {
  const auto pts = cube_points();
  const TetMesh mesh = delaunay_tetrahedralize(pts, DelaunayBackend::TetGen);
  std::vector<std::uint8_t> one(mesh.tets.size(), 0);
  one[0] = 1;
  const TriangleMesh s = extract_cut_surface(mesh, one, pts);
  ASSERT_EQ(s.triangles.size(), 4u);
  const auto& q = mesh.tets[0];
  const Vector3d& a = pts[static_cast<std::size_t>(q[0])];
  const double volume = std::abs((pts[static_cast<std::size_t>(q[1])] - a)
                                     .dot((pts[static_cast<std::size_t>(q[2])] - a)
                                              .cross(pts[static_cast<std::size_t>(q[3])] - a))) /
                        6;
  EXPECT_NEAR(mesh_volume_ml(s), volume / 1000, 1e-15);  // positive: oriented outward
}

TEST(CutSurface, NoInsideTetIsAnError) {
  const auto pts = cube_points();
  const TetMesh mesh = delaunay_tetrahedralize(pts, DelaunayBackend::TetGen);
  EXPECT_THROW(extract_cut_surface(mesh, std::vector<std::uint8_t>(mesh.tets.size(), 0), pts),
               AlgorithmError);
}
