// Remeshing that folds no thin wedge, and kept faces (recon/src/surface/remeshing.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

#include "crescent_cut.h"
#include "mesh_checks.h"
#include "metrics/quality.h"
#include "metrics/validity.h"
#include "metrics/volume.h"
#include "phantom_series.h"
#include "phantoms/phantom.h"
#include "recon/contours/contour_io.h"
#include "recon/reconstruct.h"
#include "rvbench/errors.h"
#include "rvbench/polygon.h"
#include "surface/remeshing.h"
#include "surface/smoothing.h"
#include "test_paths.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector3d;
using test_support::crescent_cut;

TEST(Remeshing, IntersectionFreeRemeshingIsValidWithGoodTriangles) {
  TriangleMesh smoothed = crescent_cut();
  hc_smooth_intersection_free(smoothed);
  const auto r = isotropic_remesh_intersection_free(smoothed);
  ASSERT_TRUE(r.stats.remeshed);
  const auto v = check_validity(r.mesh);
  EXPECT_TRUE(v.valid()) << v.summary();
  EXPECT_LT(r.stats.kept_faces, static_cast<int>(0.05 * smoothed.triangles.size()));
  // Issue 4's quality target (95 % of triangles >= 30 degrees) holds even
  // with the kept cut facets.
  EXPECT_GT(mesh_quality(r.mesh).share_min_angle_30, 0.95);
  // Remeshing moves the vertices along the surface and projects them back
  // onto the input's triangles: chords of a convex surface lie inside it.
  // Measured on this frame: 149.806 -> 149.649 mL (-0.105 %), mean triangle
  // distance to the true surface 0.0726 -> 0.0731 mm. Bounds: the volume
  // falls by less than 0.2 %, the distance grows by less than 0.005 mm.
  const auto& truth = test_support::crescent_truth();
  const double v0 = mesh_volume_ml(smoothed), v1 = mesh_volume_ml(r.mesh);
  EXPECT_LT(v1, v0);
  EXPECT_GT(v1, v0 * (1 - 0.002));
  EXPECT_LT(test_support::mean_face_distance_mm(r.mesh, truth),
            test_support::mean_face_distance_mm(smoothed, truth) + 0.005);
}

namespace {
// Of the kept faces of `m` (kept[f] not Remesh) whose corners are all away from
// the remeshed faces: how many there are, and how many come out unchanged
// (the same three corners) in `out`.
std::pair<int, int> kept_interior_unchanged(const TriangleMesh& m,
                                            const std::vector<FaceRemesh>& kept,
                                            const TriangleMesh& out) {
  std::vector<std::uint8_t> border_vertex(m.vertices.size(), 0);
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    if (kept[f] == FaceRemesh::Remesh)
      for (int v : m.triangles[f]) border_vertex[static_cast<std::size_t>(v)] = 1;
  auto corners_of = [](const TriangleMesh& mesh, const std::array<int, 3>& t) {
    std::array<std::array<double, 3>, 3> c;
    for (int k = 0; k < 3; ++k) {
      const auto& p = mesh.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
      c[static_cast<std::size_t>(k)] = {p.x(), p.y(), p.z()};
    }
    std::sort(c.begin(), c.end());
    return c;
  };
  std::map<std::array<std::array<double, 3>, 3>, int> out_faces;
  for (const auto& t : out.triangles) out_faces[corners_of(out, t)]++;
  int interior = 0, found = 0;
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    if (kept[f] == FaceRemesh::Remesh) continue;
    const auto& t = m.triangles[f];
    if (border_vertex[static_cast<std::size_t>(t[0])] ||
        border_vertex[static_cast<std::size_t>(t[1])] ||
        border_vertex[static_cast<std::size_t>(t[2])])
      continue;
    ++interior;
    found += out_faces.count(corners_of(m, t)) > 0;
  }
  return {interior, found};
}

// Mean triangle area right of x = mid over that left of it, 5 mm of border
// left out; 0 when either side has 100 triangles or fewer.
double mean_area_ratio(const TriangleMesh& out, double mid) {
  double area[2] = {0, 0};
  int count[2] = {0, 0};
  for (const auto& t : out.triangles) {
    const Vector3d& a = out.vertices[static_cast<std::size_t>(t[0])];
    const Vector3d& b = out.vertices[static_cast<std::size_t>(t[1])];
    const Vector3d& c = out.vertices[static_cast<std::size_t>(t[2])];
    const double x = (a.x() + b.x() + c.x()) / 3;
    if (std::abs(x - mid) < 5) continue;  // the border zone
    const int side = x < mid ? 0 : 1;
    area[side] += 0.5 * (b - a).cross(c - a).norm();
    ++count[side];
  }
  if (count[0] <= 100 || count[1] <= 100) return 0;
  return (area[1] / count[1]) / (area[0] / count[0]);
}

std::vector<FaceRemesh> left_half(const TriangleMesh& m, FaceRemesh value) {
  auto [lo, hi] = bounding_box(m.vertices);
  const double mid = 0.5 * (lo.x() + hi.x());
  std::vector<FaceRemesh> kept(m.triangles.size(), FaceRemesh::Remesh);
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    if (m.vertices[static_cast<std::size_t>(m.triangles[f][0])].x() < mid) kept[f] = value;
  return kept;
}
}  // namespace

TEST(Remeshing, KeptFacesAreLeftAsTheyWere) {
  const TriangleMesh& m = crescent_cut();
  const auto kept = left_half(m, FaceRemesh::KeepThenRefine);
  const auto [interior, found] = kept_interior_unchanged(m, kept, isotropic_remesh(m, {}, kept));
  EXPECT_GT(interior, 1000);
  EXPECT_EQ(found, interior);
  EXPECT_THROW(isotropic_remesh(m, {}, std::vector<FaceRemesh>(2)), InvalidInputError);
}

TEST(Remeshing, KeptFacesMarkedKeepAreNotRefined) {
  // Keep: left as they are even when the kept region is refined (what the
  // safe driver uses where refined faces folded); KeepThenRefine faces are
  // refined, so hardly any of them survive.
  const TriangleMesh& m = crescent_cut();
  const auto raw = left_half(m, FaceRemesh::Keep);
  const auto [interior, found] = kept_interior_unchanged(m, raw, isotropic_remesh(m, {}, raw, 1.0));
  EXPECT_GT(interior, 1000);
  EXPECT_EQ(found, interior);
  const auto refined = left_half(m, FaceRemesh::KeepThenRefine);
  const auto [interior1, found1] =
      kept_interior_unchanged(m, refined, isotropic_remesh(m, {}, refined, 1.0));
  EXPECT_EQ(interior1, interior);
  EXPECT_LT(found1, interior1 / 10);
}

TEST(Remeshing, KeptFacesCanBeRemeshedFinerAfterwards) {
  // kept_target_mm: the kept half is remeshed on its own toward 1 mm, the
  // rest toward 2 mm, so its triangles are about a quarter of the size.
  const TriangleMesh& m = crescent_cut();
  auto [lo, hi] = bounding_box(m.vertices);
  const double mid = 0.5 * (lo.x() + hi.x());
  const auto kept = left_half(m, FaceRemesh::KeepThenRefine);
  const TriangleMesh out = isotropic_remesh(m, {}, kept, 1.0);
  // Closed and manifold; self-intersections at the wedges are the safe
  // driver's business (this is the raw cut, which folds).
  const auto v = check_validity(out);
  EXPECT_TRUE(v.closed() && v.manifold() && v.oriented()) << v.summary();
  const double ratio = mean_area_ratio(out, mid);
  ASSERT_GT(ratio, 0);
  EXPECT_GT(ratio, 2.5);  // ideal (2 / 1)^2 = 4
  EXPECT_LT(ratio, 6.0);
  EXPECT_THROW(isotropic_remesh(m, {}, kept, -1), InvalidInputError);
}

TEST(Remeshing, KeptFacesMarkedRefineHalfAreRefinedAtHalfTheKeptTarget) {
  // KeepThenRefineHalf (where faces refined at half the target folded, the
  // safe driver's next try): toward half of kept_target_mm, so its
  // triangles are about a quarter of the KeepThenRefine ones' size.
  const TriangleMesh& m = crescent_cut();
  auto [lo, hi] = bounding_box(m.vertices);
  const double mid = 0.5 * (lo.x() + hi.x());
  std::vector<FaceRemesh> kept(m.triangles.size(), FaceRemesh::KeepThenRefine);
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    if (m.vertices[static_cast<std::size_t>(m.triangles[f][0])].x() < mid)
      kept[f] = FaceRemesh::KeepThenRefineHalf;
  const TriangleMesh out = isotropic_remesh(m, {}, kept, 2.0);
  const auto v = check_validity(out);
  EXPECT_TRUE(v.closed() && v.manifold() && v.oriented()) << v.summary();
  const double ratio = mean_area_ratio(out, mid);
  ASSERT_GT(ratio, 0);
  EXPECT_GT(ratio, 2.5);  // ideal (2 / 1)^2 = 4, as in the test above
  EXPECT_LT(ratio, 6.0);
}

TEST(Remeshing, SixRoundsRemeshWhatFourCouldNot) {
  // The real dense case's frame 23 with the valve-plane sweep on: its
  // smoothed surface intersects itself after remeshing until the kept
  // faces reach 10 target edges around the spot, in the fifth round. With
  // four rounds the frame kept its smoothed
  // cut surface, 1235 triangles below 10 deg. Short-axis contours only:
  // the surface this was found on.
  const auto contours = read_contours(test_paths::shared_data() + "/bivme-patient1-dense");
  ReconParams p;
  p.stack.long_axis = false;
  p.points.sweep_slope = 2;
  p.remesh.enabled = false;
  const FrameReconstruction smoothed = reconstruct_frame(contours, 23, p);
  ASSERT_TRUE(test_support::is_closed_sphere(smoothed.mesh)) << smoothed.validity.summary();
  EXPECT_FALSE(isotropic_remesh_intersection_free(smoothed.mesh, p.remesh, 4).stats.remeshed);
  const auto r = isotropic_remesh_intersection_free(smoothed.mesh, p.remesh);
  ASSERT_TRUE(r.stats.remeshed);
  EXPECT_EQ(r.stats.rounds, 5);
  EXPECT_TRUE(check_validity(r.mesh).valid());
  EXPECT_GT(mesh_quality(r.mesh).share_min_angle_30, 0.95);
}
