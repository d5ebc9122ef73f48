// self_intersecting_face_pairs against CGAL's PMP::self_intersections, whose
// rule it applies to the triangle list directly: the answers must be the
// same pair sets, on clean meshes, on meshes crumpled until tens of thousands
// of pairs intersect, and on the shared-edge and shared-corner cases the
// rule treats apart.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>

#include "metrics/validity.h"
#include "phantoms/shapes.h"
#include "rvbench/errors.h"
#include "sphere_mesh.h"

using namespace rvbench;
using Eigen::Vector3d;

namespace {
using Pairs = std::vector<std::pair<int, int>>;

Pairs cgal_pairs(const TriangleMesh& m) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using SM = CGAL::Surface_mesh<K::Point_3>;
  SM sm;
  std::vector<SM::Vertex_index> vi;
  for (const auto& p : m.vertices) vi.push_back(sm.add_vertex(K::Point_3(p.x(), p.y(), p.z())));
  for (const auto& t : m.triangles) {
    const auto f =
        sm.add_face(vi[static_cast<std::size_t>(t[0])], vi[static_cast<std::size_t>(t[1])],
                    vi[static_cast<std::size_t>(t[2])]);
    if (f == SM::null_face()) ADD_FAILURE() << "test mesh is not a halfedge mesh";
  }
  std::vector<std::pair<SM::Face_index, SM::Face_index>> found;
  CGAL::Polygon_mesh_processing::self_intersections(sm, std::back_inserter(found));
  Pairs out;
  for (const auto& [a, b] : found) {
    const int x = static_cast<int>(static_cast<SM::size_type>(a)),
              y = static_cast<int>(static_cast<SM::size_type>(b));
    out.emplace_back(std::min(x, y), std::max(x, y));
  }
  std::sort(out.begin(), out.end());
  return out;
}

// An ellipsoid (semi-axes 30, 20, 15 mm) from an octahedron whose faces are
// split `n` times into four: convex, so free of self-intersections.
TriangleMesh convex_ellipsoid(int n) {
  TriangleMesh m;
  m.vertices = {Vector3d(1, 0, 0),  Vector3d(-1, 0, 0), Vector3d(0, 1, 0),
                Vector3d(0, -1, 0), Vector3d(0, 0, 1),  Vector3d(0, 0, -1)};
  m.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                 {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  m = test_support::subdivide_onto_sphere(std::move(m), n, 1.0);
  for (auto& v : m.vertices) v = v.cwiseProduct(Vector3d(30, 20, 15));
  return m;
}

// A flat open strip: vertices 0 (0,0,0), 1 (1,0,0), 2 (0.5,1,0), and a
// fourth vertex 3 across edge 0-1 from vertex 2 as given.
TriangleMesh hinge(const Vector3d& fourth) {
  TriangleMesh m;
  m.vertices = {Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0.5, 1, 0), fourth};
  m.triangles = {{0, 1, 2}, {1, 0, 3}};
  return m;
}
}  // namespace

TEST(SelfIntersections, SameAsCgalOnCleanAndCrumpledMeshes) {
  const TriangleMesh convex = convex_ellipsoid(5);  // 8192 faces
  EXPECT_TRUE(self_intersecting_face_pairs(convex).empty());
  EXPECT_TRUE(cgal_pairs(convex).empty());
  // The phantoms' reference meshes (a grid contouring, valid); the noise
  // below makes faces with collinear corners and crossing slivers.
  const auto crescent = phantoms::make_crescent_rv({})->reference_mesh(2.0);
  const auto ellipsoid = phantoms::make_ellipsoid({})->reference_mesh(3.0);
  std::mt19937 rng(7);
  int crumpled = 0;
  for (const TriangleMesh* base : {&convex, &crescent, &ellipsoid}) {
    EXPECT_EQ(self_intersecting_face_pairs(*base), cgal_pairs(*base));
    // Vertex noise of about 0.1 to 3 edge lengths: from a few intersections
    // to most faces crossing a neighbour, many of them sharing an edge or a
    // corner with it.
    for (double sd : {0.2, 0.6, 2.0, 6.0}) {
      TriangleMesh m = *base;
      std::normal_distribution<double> n(0, sd);
      for (auto& v : m.vertices) v += Vector3d(n(rng), n(rng), n(rng));
      const Pairs ours = self_intersecting_face_pairs(m);
      EXPECT_EQ(ours, cgal_pairs(m)) << "sd " << sd << " mm";
      crumpled += ours.empty() ? 0 : 1;
    }
  }
  EXPECT_EQ(crumpled, 12);  // every noisy mesh had intersections to compare
}

TEST(SelfIntersections, SharedEdgeAndCornerCases) {
  // Across a shared edge: coplanar and folded onto the same side intersects;
  // coplanar on opposite sides, or bent out of the plane, does not.
  EXPECT_EQ(self_intersecting_face_pairs(hinge(Vector3d(0.3, 0.5, 0))), (Pairs{{0, 1}}));
  EXPECT_TRUE(self_intersecting_face_pairs(hinge(Vector3d(0.3, -0.5, 0))).empty());
  EXPECT_TRUE(self_intersecting_face_pairs(hinge(Vector3d(0.3, 0.5, 0.01))).empty());
  for (const Vector3d& q :
       {Vector3d(0.3, 0.5, 0), Vector3d(0.3, -0.5, 0), Vector3d(0.3, 0.5, 0.01)})
    EXPECT_EQ(self_intersecting_face_pairs(hinge(q)), cgal_pairs(hinge(q)));

  // A fan of three faces about corner 0; the first and the last share only
  // that corner. The last one's far edge, 3-4, pierces the first face, or
  // passes beside it.
  TriangleMesh fan;
  fan.vertices = {Vector3d(0, 0, 0), Vector3d(2, 0, 0), Vector3d(0, 2, 0), Vector3d(0.5, 0.5, 1),
                  Vector3d(0.5, 0.5, -1)};
  fan.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}};
  EXPECT_EQ(self_intersecting_face_pairs(fan), (Pairs{{0, 2}}));
  EXPECT_EQ(cgal_pairs(fan), (Pairs{{0, 2}}));
  fan.vertices[3] = Vector3d(-0.5, -0.5, 1);
  fan.vertices[4] = Vector3d(-0.5, -0.5, -1);
  EXPECT_TRUE(self_intersecting_face_pairs(fan).empty());
  EXPECT_TRUE(cgal_pairs(fan).empty());

  // Collinear corners: reported as (f, f), as CGAL does.
  TriangleMesh flat = hinge(Vector3d(0.3, -0.5, 0));
  flat.vertices[2] = Vector3d(0.5, 0, 0);
  EXPECT_EQ(self_intersecting_face_pairs(flat), (Pairs{{0, 0}}));
  EXPECT_EQ(cgal_pairs(flat), (Pairs{{0, 0}}));
}

TEST(SelfIntersections, FansAreSkippedOnlyWhereTheyWindOnce) {
  // Pairs of faces around a vertex whose star projects along an axis to a
  // fan winding once are not tested (see validity.cpp). A closed fan whose
  // link spirals up twice around the vertex projects to positively oriented
  // triangles too, but winds twice: its last face comes down through the
  // sector of face 3 and meets it, which only the exact test finds.
  TriangleMesh helix;
  helix.vertices.emplace_back(0, 0, 0);
  const double pi = std::acos(-1.0);
  for (int i = 0; i < 8; ++i)
    helix.vertices.emplace_back(std::cos(pi / 2 * i), std::sin(pi / 2 * i), 0.3 * i);
  for (int i = 0; i < 8; ++i) helix.triangles.push_back({0, 1 + i, 1 + (i + 1) % 8});
  const Pairs ours = self_intersecting_face_pairs(helix);
  EXPECT_EQ(ours, cgal_pairs(helix));
  EXPECT_NE(std::find(ours.begin(), ours.end(), std::make_pair(3, 7)), ours.end());
  // Flattened into a fan that winds once (four faces), nothing intersects.
  TriangleMesh once;
  once.vertices.emplace_back(0, 0, 0);
  for (int i = 0; i < 4; ++i)
    once.vertices.emplace_back(std::cos(pi / 2 * i), std::sin(pi / 2 * i), 0.1 * (i % 2));
  for (int i = 0; i < 4; ++i) once.triangles.push_back({0, 1 + i, 1 + (i + 1) % 4});
  EXPECT_TRUE(self_intersecting_face_pairs(once).empty());
  EXPECT_TRUE(cgal_pairs(once).empty());
}

TEST(SelfIntersections, NearChangedFacesFindsEveryPairWithAChangedFace) {
  TriangleMesh m = convex_ellipsoid(4);
  const Pairs before = self_intersecting_face_pairs(m);
  ASSERT_TRUE(before.empty());
  // Push one vertex through the opposite wall (past its mirror image in the
  // centroid): its faces are the changed ones.
  Vector3d centre = Vector3d::Zero();
  for (const auto& p : m.vertices) centre += p;
  centre /= static_cast<double>(m.vertices.size());
  const int v = 0;
  auto& x = m.vertices[static_cast<std::size_t>(v)];
  x = centre - 1.3 * (x - centre);
  std::vector<int> changed;
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    if (std::count(m.triangles[f].begin(), m.triangles[f].end(), v))
      changed.push_back(static_cast<int>(f));
  const Pairs all = self_intersecting_face_pairs(m);
  ASSERT_FALSE(all.empty());
  EXPECT_EQ(self_intersecting_face_pairs_near(m, changed), all);
  EXPECT_THROW(self_intersecting_face_pairs_near(m, {static_cast<int>(m.triangles.size())}),
               InvalidInputError);
}

TEST(SelfIntersections, BeyondManifoldsTheSameRuleAndBadFacesThrow) {
  // Three faces on edge 0-1: the third folds onto the first.
  TriangleMesh fin = hinge(Vector3d(0.5, -1, 0));
  fin.vertices.emplace_back(0.2, 0.6, 0);
  fin.triangles.push_back({0, 1, 4});
  EXPECT_EQ(self_intersecting_face_pairs(fin), (Pairs{{0, 2}}));
  // Two faces touching at one corner only (a bow tie), apart or crossing.
  TriangleMesh bow;
  bow.vertices = {Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(1, 1, 0), Vector3d(-1, 0, 0),
                  Vector3d(-1, -1, 0)};
  bow.triangles = {{0, 1, 2}, {0, 3, 4}};
  EXPECT_TRUE(self_intersecting_face_pairs(bow).empty());
  bow.vertices[3] = Vector3d(0.8, 0.3, -1);
  bow.vertices[4] = Vector3d(0.8, 0.3, 1);
  EXPECT_EQ(self_intersecting_face_pairs(bow), (Pairs{{0, 1}}));
  // The same face twice.
  TriangleMesh twice = hinge(Vector3d(0.3, -0.5, 0));
  twice.triangles[1] = twice.triangles[0];
  EXPECT_EQ(self_intersecting_face_pairs(twice), (Pairs{{0, 1}}));

  TriangleMesh bad = hinge(Vector3d(0.3, -0.5, 0));
  bad.triangles[1] = {1, 1, 3};
  EXPECT_THROW(self_intersecting_face_pairs(bad), InvalidInputError);
  bad.triangles[1] = {1, 0, 7};
  EXPECT_THROW(self_intersecting_face_pairs(bad), InvalidInputError);
  TriangleMesh nan = hinge(Vector3d(0.3, -0.5, 0));
  nan.vertices[3].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(self_intersecting_face_pairs(nan), InvalidInputError);
}
