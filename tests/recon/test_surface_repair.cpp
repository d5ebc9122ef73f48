// The rules that keep smoothing and remeshing from folding thin wedges
// (recon/surface/smoothing.h, recon/surface/remeshing.h), on the crescent RV whose septal
// insertions are wedges between two ellipsoids.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

#include "metrics/core/errors.h"
#include "metrics/quality.h"
#include "metrics/validity.h"
#include "phantoms/phantom.h"
#include "recon/contours/contour_io.h"
#include "recon/geometry/polygon.h"
#include "recon/reconstruct.h"
#include "phantom_series.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector3d;

namespace {
// The raw graph-cut surface of a crescent frame (8 mm slices, 1.46 mm
// pixels): the gate's ED (150 mL), where ten plain HC iterations fold 12
// face pairs. Its points are interpolated with the arc-length
// correspondence: with matched normals (the default since 2026-12-14) the
// basal wedges that fold are gone from this frame, and the repair needs a
// surface that has them.
const TriangleMesh& crescent_cut() {
  static const TriangleMesh mesh = [] {
    phantoms::PhantomSpec spec;
    spec.family = "crescent-rv";
    spec.motion.frames = 10;
    const auto series = phantoms::generate_series(spec, phantoms::Subject{"s", 'F', 30, 1.6, 900, 150, 60});
    ReconParams p;
    p.points.correspondence = "arc-length";
    const auto sets = frame_point_sets(series.contours, 0, p);
    return graph_cut_surface(sets.at(0)).surface;
  }();
  return mesh;
}
}  // namespace

TEST(SurfaceRepair, CutSurfaceIsValidAndPlainSmoothingFoldsIt) {
  // Why the rules exist: the cut is intersection free, ten plain HC
  // iterations are not (the wedges fold). Without this the tests below
  // would check nothing.
  ASSERT_TRUE(check_validity(crescent_cut()).valid());
  TriangleMesh plain = crescent_cut();
  hc_laplacian_smooth(plain);
  EXPECT_FALSE(self_intersecting_face_pairs(plain).empty());
}

TEST(SurfaceRepair, FixedVerticesKeepTheirPositions) {
  TriangleMesh m = crescent_cut();
  std::vector<std::uint8_t> fixed(m.vertices.size(), 0);
  for (std::size_t i = 0; i < fixed.size(); i += 3) fixed[i] = 1;
  hc_laplacian_smooth(m, {}, fixed);
  int moved = 0;
  for (std::size_t i = 0; i < fixed.size(); ++i) {
    if (fixed[i]) EXPECT_EQ(m.vertices[i], crescent_cut().vertices[i]) << i;
    else moved += m.vertices[i] != crescent_cut().vertices[i];
  }
  EXPECT_GT(moved, static_cast<int>(0.9 * (fixed.size() - fixed.size() / 3)));
  EXPECT_THROW(hc_laplacian_smooth(m, {}, std::vector<std::uint8_t>(3, 0)), InvalidInputError);
}

TEST(SurfaceRepair, IntersectionFreeSmoothingFreezesOnlyTheWedges) {
  TriangleMesh m = crescent_cut();
  const auto r = hc_smooth_intersection_free(m);
  EXPECT_TRUE(self_intersecting_face_pairs(m).empty());
  EXPECT_TRUE(check_validity(m).valid()) << check_validity(m).summary();
  EXPECT_EQ(r.iterations, 10);  // freezing sufficed: no fallback
  EXPECT_GT(r.rounds, 1);
  EXPECT_GT(r.frozen_vertices, 0);
  // The wedges are a small part of the surface (measured: 62 of 12k vertices).
  EXPECT_LT(r.frozen_vertices, static_cast<int>(0.05 * m.vertices.size()));
  int unchanged = 0;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) unchanged += m.vertices[i] == crescent_cut().vertices[i];
  EXPECT_EQ(unchanged, r.frozen_vertices);
  // The same result again: the frozen set depends only on the mesh.
  TriangleMesh again = crescent_cut();
  hc_smooth_intersection_free(again);
  EXPECT_EQ(again.vertices, m.vertices);
}

TEST(SurfaceRepair, IntersectionFreeRemeshingIsValidWithGoodTriangles) {
  TriangleMesh smoothed = crescent_cut();
  hc_smooth_intersection_free(smoothed);
  const auto r = isotropic_remesh_intersection_free(smoothed);
  ASSERT_TRUE(r.remeshed);
  const auto v = check_validity(r.mesh);
  EXPECT_TRUE(v.valid()) << v.summary();
  EXPECT_LT(r.kept_faces, static_cast<int>(0.05 * smoothed.triangles.size()));
  // Issue 4's quality target (95 % of triangles >= 30 degrees) holds even
  // with the kept cut facets.
  EXPECT_GT(mesh_quality(r.mesh).share_min_angle_30, 0.95);
}

namespace {
// Of the kept faces of `m` (kept[f] != 0) whose corners are all away from
// the remeshed faces: how many there are, and how many come out unchanged
// (the same three corners) in `out`.
std::pair<int, int> kept_interior_unchanged(const TriangleMesh& m, const std::vector<std::uint8_t>& kept,
                                            const TriangleMesh& out) {
  std::vector<std::uint8_t> border_vertex(m.vertices.size(), 0);
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    if (!kept[f])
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
    if (!kept[f]) continue;
    const auto& t = m.triangles[f];
    if (border_vertex[static_cast<std::size_t>(t[0])] || border_vertex[static_cast<std::size_t>(t[1])] ||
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

std::vector<std::uint8_t> left_half(const TriangleMesh& m, std::uint8_t value) {
  auto [lo, hi] = bounding_box(m.vertices);
  const double mid = 0.5 * (lo.x() + hi.x());
  std::vector<std::uint8_t> kept(m.triangles.size(), 0);
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    kept[f] = m.vertices[static_cast<std::size_t>(m.triangles[f][0])].x() < mid ? value : 0;
  return kept;
}
}  // namespace

TEST(Remeshing, KeptFacesAreLeftAsTheyWere) {
  const TriangleMesh& m = crescent_cut();
  const auto kept = left_half(m, 1);
  const auto [interior, found] = kept_interior_unchanged(m, kept, isotropic_remesh(m, {}, kept));
  EXPECT_GT(interior, 1000);
  EXPECT_EQ(found, interior);
  EXPECT_THROW(isotropic_remesh(m, {}, std::vector<std::uint8_t>(2, 0)), InvalidInputError);
}

TEST(Remeshing, KeptFacesMarkedTwoAreNotRefined) {
  // kept[f] == 2: left as they are even when the kept region is refined
  // (what the safe driver uses where refined faces folded); kept[f] == 1
  // faces are refined, so hardly any of them survive.
  const TriangleMesh& m = crescent_cut();
  const auto raw = left_half(m, 2);
  const auto [interior, found] = kept_interior_unchanged(m, raw, isotropic_remesh(m, {}, raw, 1.0));
  EXPECT_GT(interior, 1000);
  EXPECT_EQ(found, interior);
  const auto refined = left_half(m, 1);
  const auto [interior1, found1] = kept_interior_unchanged(m, refined, isotropic_remesh(m, {}, refined, 1.0));
  EXPECT_EQ(interior1, interior);
  EXPECT_LT(found1, interior1 / 10);
}

TEST(PolygonClassifier, AgreesWithTheDirectTests) {
  // A crescent section (concave, with a centroid outside) and random queries
  // over and around it, including points on the polygon's vertices.
  const auto shape = phantoms::make_crescent_rv({});
  const auto loops = shape->section(phantoms::Plane::from_normal(Vector3d(0, 0, -10), Vector3d::UnitZ()), 1.5);
  ASSERT_EQ(loops.size(), 1u);
  Polygon2 poly;
  for (const auto& p : loops[0].points) poly.emplace_back(p.x(), p.y());
  Eigen::Vector2d lo = poly[0], hi = poly[0];
  for (const auto& p : poly) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(lo.x() - 5, hi.x() + 5), uy(lo.y() - 5, hi.y() + 5);
  std::vector<Eigen::Vector2d> queries(poly.begin(), poly.end());
  for (int i = 0; i < 20000; ++i) queries.emplace_back(ux(rng), uy(rng));
  for (double margin : {0.0, 0.25, 2.0}) {
    const PolygonClassifier c(poly, margin);
    int near = 0, in = 0;
    for (const auto& q : queries) {
      const double d = distance_to_boundary(q, poly);
      if (margin > 0 && std::abs(d - margin) < 1e-9) continue;  // a rounding tie
      const int expected = margin > 0 && d < margin ? 0 : point_in_polygon(q, poly) ? 1 : -1;
      ASSERT_EQ(c.classify(q), expected) << "margin " << margin << " at " << q.transpose();
      near += expected == 0;
      in += expected == 1;
    }
    EXPECT_GT(in, 1000);  // the queries exercise every answer
    if (margin > 0) {
      EXPECT_GT(near, 100);
    }
  }
  EXPECT_THROW(PolygonClassifier(poly, -1), InvalidInputError);
  EXPECT_THROW(PolygonClassifier(Polygon2(2, Eigen::Vector2d::Zero()), 0), InvalidInputError);
}

TEST(Remeshing, KeptFacesCanBeRemeshedFinerAfterwards) {
  // kept_target_mm: the kept half is remeshed on its own toward 1 mm, the
  // rest toward 2 mm, so its triangles are about a quarter of the size.
  const TriangleMesh& m = crescent_cut();
  auto [lo, hi] = bounding_box(m.vertices);
  const double mid = 0.5 * (lo.x() + hi.x());
  std::vector<std::uint8_t> kept(m.triangles.size(), 0);
  for (std::size_t f = 0; f < m.triangles.size(); ++f) kept[f] = m.vertices[static_cast<std::size_t>(m.triangles[f][0])].x() < mid;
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

TEST(Remeshing, KeptFacesMarkedThreeAreRefinedAtHalfTheKeptTarget) {
  // kept[f] == 3 (where faces refined at half the target folded, the safe
  // driver's next try): toward half of kept_target_mm, so its triangles
  // are about a quarter of the kept[f] == 1 ones' size.
  const TriangleMesh& m = crescent_cut();
  auto [lo, hi] = bounding_box(m.vertices);
  const double mid = 0.5 * (lo.x() + hi.x());
  std::vector<std::uint8_t> kept(m.triangles.size(), 1);
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    if (m.vertices[static_cast<std::size_t>(m.triangles[f][0])].x() < mid) kept[f] = 3;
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
  // four rounds (the limit before 2026-12-14) the frame kept its smoothed
  // cut surface, 1235 triangles below 10 deg.
  const auto contours = read_contours(std::string(RVBENCH_SHARED_DATA) + "/bivme-patient1-dense");
  ReconParams p;
  p.points.sweep_slope = 2;
  p.remesh.enabled = false;
  const FrameReconstruction smoothed = reconstruct_frame(contours, 23, p);
  ASSERT_TRUE(smoothed.validity.valid()) << smoothed.validity.summary();
  EXPECT_FALSE(isotropic_remesh_intersection_free(smoothed.mesh, p.remesh, 4).remeshed);
  const auto r = isotropic_remesh_intersection_free(smoothed.mesh, p.remesh);
  ASSERT_TRUE(r.remeshed);
  EXPECT_EQ(r.rounds, 5);
  EXPECT_TRUE(check_validity(r.mesh).valid());
  EXPECT_GT(mesh_quality(r.mesh).share_min_angle_30, 0.95);
}

TEST(GraphCut, NearDuplicatePointsAreMergedInInputOrder) {
  // An ellipsoid frame's point set with copies appended: one exactly on a
  // point, one 0.6 tolerances off another, and a chain 0.6 and 1.2
  // tolerances off a third (the second link is within the tolerance of the
  // first copy, which is dropped, but not of the point it copies, so it
  // stays). The cut must be that of the original set plus the last link.
  const auto series = test_support::exact_series("ellipsoid");
  const auto sets = frame_point_sets(series.contours, 0);
  const DensePointSet& original = sets.at(0);
  const GraphCutParams params;
  const double tol = params.merge_tolerance_mm;
  const std::size_t n = original.points.size();
  auto with = [&](DensePointSet set, std::size_t of, const Vector3d& offset) {
    set.points.push_back(original.points[of] + offset);
    set.kinds.push_back(original.kinds[of]);
    set.plane_of_point.push_back(original.plane_of_point[of]);
    return set;
  };
  DensePointSet copies = with(original, n / 7, Vector3d::Zero());
  copies = with(copies, n / 3, Vector3d(0.6 * tol, 0, 0));
  copies = with(copies, n / 2, Vector3d(0, 0, 0.6 * tol));
  copies = with(copies, n / 2, Vector3d(0, 0, 1.2 * tol));
  const GraphCutResult merged = graph_cut_surface(copies, params);
  const GraphCutResult expected = graph_cut_surface(with(original, n / 2, Vector3d(0, 0, 1.2 * tol)), params);
  EXPECT_TRUE(check_validity(merged.surface).valid());
  EXPECT_EQ(merged.tetrahedra, expected.tetrahedra);
  EXPECT_EQ(merged.surface.vertices, expected.surface.vertices);
  EXPECT_EQ(merged.surface.triangles, expected.surface.triangles);
  // With no tolerance the exact copy reaches TetGen, which merges it itself.
  GraphCutParams none = params;
  none.merge_tolerance_mm = 0;
  EXPECT_THROW(graph_cut_surface(copies, none), AlgorithmError);
}
