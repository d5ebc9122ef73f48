// Tunnel and cavity filling of a tet labelling (recon/src/cut/tet_topology.h), on a
// Delaunay mesh of a jittered grid labelled by a solid torus and by a
// hollow ball, and end to end: crescent reconstructions are genus 0.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "cut/delaunay.h"
#include "cut/graph_cut.h"
#include "cut/tet_topology.h"
#include "frame_stages.h"
#include "mesh_checks.h"
#include "metrics/quality.h"
#include "metrics/validity.h"
#include "metrics/volume.h"
#include "phantoms/phantom.h"
#include "recon/reconstruct.h"
#include "rvbench/errors.h"
#include "rvbench/json_fields.h"
#include "studies/study.h"
#include "test_paths.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector3d;

namespace {
struct Grid {
  std::vector<Vector3d> points;
  TetMesh mesh;
  std::vector<Vector3d> centroids;
};

// Points 1 mm apart over [-12, 12]^3, jittered by up to 0.2 mm (fixed seed).
const Grid& grid() {
  static const Grid g = [] {
    Grid out;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> jitter(-0.2, 0.2);
    for (int i = -12; i <= 12; ++i)
      for (int j = -12; j <= 12; ++j)
        for (int k = -12; k <= 12; ++k) {
          // One draw per statement: argument evaluation order is unspecified.
          const double x = i + jitter(rng);
          const double y = j + jitter(rng);
          const double z = k + jitter(rng);
          out.points.emplace_back(x, y, z);
        }
    out.mesh = delaunay_tetrahedralize(out.points, DelaunayBackend::TetGen);
    for (const auto& t : out.mesh.tets) {
      Vector3d c = Vector3d::Zero();
      for (int v : t) c += out.points[static_cast<std::size_t>(v)];
      out.centroids.push_back(c / 4);
    }
    return out;
  }();
  return g;
}

// The faces between inside and outside tets, oriented outward, as a mesh.
TriangleMesh boundary_mesh(const Grid& g, const std::vector<std::uint8_t>& inside) {
  TriangleMesh m;
  std::vector<int> index(g.points.size(), -1);
  for (std::size_t t = 0; t < g.mesh.tets.size(); ++t) {
    if (!inside[t]) continue;
    for (int j = 0; j < 4; ++j) {
      const int n = g.mesh.neighbors[t][static_cast<std::size_t>(j)];
      if (n >= 0 && inside[static_cast<std::size_t>(n)]) continue;
      std::array<int, 3> f{};
      int k = 0;
      for (int c = 0; c < 4; ++c)
        if (c != j) f[static_cast<std::size_t>(k++)] = g.mesh.tets[t][static_cast<std::size_t>(c)];
      // Outward: the corner opposite the face lies behind it.
      const Vector3d& a = g.points[static_cast<std::size_t>(f[0])];
      const Vector3d nrm = (g.points[static_cast<std::size_t>(f[1])] - a)
                               .cross(g.points[static_cast<std::size_t>(f[2])] - a);
      if (nrm.dot(g.points[static_cast<std::size_t>(g.mesh.tets[t][static_cast<std::size_t>(j)])] -
                  a) > 0)
        std::swap(f[1], f[2]);
      for (int& v : f) {
        if (index[static_cast<std::size_t>(v)] < 0) {
          index[static_cast<std::size_t>(v)] = static_cast<int>(m.vertices.size());
          m.vertices.push_back(g.points[static_cast<std::size_t>(v)]);
        }
        v = index[static_cast<std::size_t>(v)];
      }
      m.triangles.push_back(f);
    }
  }
  return m;
}

// V - E + F of the faces between inside and outside tets.
int boundary_euler_characteristic(const Grid& g, const std::vector<std::uint8_t>& inside) {
  const TriangleMesh m = boundary_mesh(g, inside);
  std::vector<std::pair<int, int>> edges;
  for (const auto& f : m.triangles)
    for (int k = 0; k < 3; ++k)
      edges.emplace_back(
          std::minmax(f[static_cast<std::size_t>(k)], f[static_cast<std::size_t>((k + 1) % 3)]));
  std::sort(edges.begin(), edges.end());
  const auto E = std::unique(edges.begin(), edges.end()) - edges.begin();
  return static_cast<int>(static_cast<long>(m.vertices.size()) - E +
                          static_cast<long>(m.triangles.size()));
}
}  // namespace

namespace {
// Solid torus: ring radius 6 mm, tube radius 3 mm, about the z axis.
std::vector<std::uint8_t> solid_torus(const Grid& g) {
  std::vector<std::uint8_t> inside(g.mesh.tets.size(), 0);
  for (std::size_t t = 0; t < inside.size(); ++t) {
    const Vector3d& c = g.centroids[t];
    const double ring = std::hypot(c.x(), c.y()) - 6;
    inside[t] = ring * ring + c.z() * c.z() < 9;
  }
  return inside;
}
}  // namespace

TEST(TetTopology, PlugsTheHoleOfASolidTorus) {
  const Grid& g = grid();
  std::vector<std::uint8_t> inside = solid_torus(g);
  ASSERT_EQ(boundary_euler_characteristic(g, inside), 0);  // a torus: genus 1
  const auto before = inside;
  const int filled = fill_outside_tunnels(g.mesh, inside);
  EXPECT_EQ(boundary_euler_characteristic(g, inside), 2);  // a sphere
  // A plug, not the hole: the hole (radius 3 mm, 6 mm tall) holds about
  // 170 mm^3, some 1000 tets of 1/6 mm^3; a plug one tet thick across it
  // took 226 here, under a third of the hole.
  EXPECT_GT(filled, 0);
  EXPECT_LT(filled, 300);
  for (std::size_t t = 0; t < inside.size(); ++t)
    if (before[t]) {
      EXPECT_TRUE(inside[t]);  // only outside tets change
    }
}

// Shelling keeps the grown outside's boundary a 2-manifold, so the plugged
// torus is a manifold sphere with no repair; simple growth only promises a
// sphere's Euler characteristic (its boundary may pinch).
TEST(TetTopology, ShellingPlugsTheTorusWithAManifoldSphere) {
  const Grid& g = grid();
  const std::vector<std::uint8_t> torus = solid_torus(g);
  for (TunnelGrowth growth : {TunnelGrowth::Shelling, TunnelGrowth::ShellingThenSimple}) {
    std::vector<std::uint8_t> inside = torus;
    const int filled = fill_outside_tunnels(g.mesh, inside, {}, growth);
    EXPECT_GT(filled, 0);
    EXPECT_EQ(boundary_euler_characteristic(g, inside), 2);
    for (std::size_t t = 0; t < inside.size(); ++t)
      if (torus[t]) {
        EXPECT_TRUE(inside[t]);
      }
    if (growth == TunnelGrowth::Shelling) {
      const MeshValidity v = check_validity(boundary_mesh(g, inside));
      EXPECT_TRUE(v.closed() && v.manifold() && v.oriented()) << v.summary();
      EXPECT_EQ(v.genus, 0);
      EXPECT_EQ(v.components, 1);
    }
  }
}

// A solid torus (ring radius 8 mm) whose tube narrows from 3.5 mm radius
// at theta = pi to 2.5 mm at theta = 0: depth is the distance to the
// tube's wall. Cutting the handle grows the inside from its thickest part,
// so the fronts meet, and the cut falls, at the neck; plugging the tunnel
// spans the hole (radius 4.5-5.5 mm) instead.
TEST(TetTopology, CutsAHandleAcrossItsNarrowestPart) {
  const Grid& g = grid();
  const std::size_t T = g.mesh.tets.size();
  std::vector<std::uint8_t> torus(T, 0);
  std::vector<double> depth(T, 0.0);
  for (std::size_t t = 0; t < T; ++t) {
    const Vector3d& c = g.centroids[t];
    const double theta = std::atan2(c.y(), c.x());
    const double tube = 2.5 + 0.5 * (1 - std::cos(theta));
    const double rho = std::hypot(std::hypot(c.x(), c.y()) - 8, c.z());
    torus[t] = rho < tube;
    depth[t] = torus[t] ? tube - rho : 0.0;
  }
  ASSERT_EQ(boundary_euler_characteristic(g, torus), 0);
  for (TunnelGrowth growth :
       {TunnelGrowth::Shelling, TunnelGrowth::ShellingThenSimple, TunnelGrowth::Simple}) {
    std::vector<std::uint8_t> inside = torus;
    const int cut = cut_inside_handles(g.mesh, inside, depth, growth);
    EXPECT_EQ(boundary_euler_characteristic(g, inside), 2) << enum_to_string(growth);
    // Only inside tets change, and all of them deeper than 0.5 mm within
    // 30 deg of the neck: the fronts from theta = pi meet there. (Shelling
    // also leaves rim tets that no shelling step reaches: see the ball.)
    double worst = 0;
    for (std::size_t t = 0; t < T; ++t) {
      if (!torus[t]) {
        EXPECT_FALSE(inside[t]);
      }
      if (!torus[t] || inside[t]) continue;
      const double theta = std::abs(std::atan2(g.centroids[t].y(), g.centroids[t].x()));
      if (growth != TunnelGrowth::Shelling || depth[t] > 0.5) worst = std::max(worst, theta);
    }
    EXPECT_LT(worst, M_PI / 6) << enum_to_string(growth);
    // One tet thick across the neck's 19.6 mm^2 disc: a few hundred tets
    // of 1/6 mm^3; the torus holds about 10000.
    EXPECT_GT(cut, 0);
    EXPECT_LT(cut, 400) << enum_to_string(growth);
    if (growth == TunnelGrowth::Shelling) {
      const MeshValidity v = check_validity(boundary_mesh(g, inside));
      EXPECT_TRUE(v.closed() && v.manifold() && v.oriented()) << v.summary();
      EXPECT_EQ(v.genus, 0);
      EXPECT_EQ(v.components, 1);
    }
  }
  // The plug spans the hole: more tets than the cut of the neck.
  std::vector<std::uint8_t> plugged = torus;
  std::vector<std::uint8_t> cut = torus;
  EXPECT_GT(fill_outside_tunnels(g.mesh, plugged, {}, TunnelGrowth::Shelling),
            2 * cut_inside_handles(g.mesh, cut, depth, TunnelGrowth::Shelling));
  // A ball is left alone, but for rim tets (depth below 0.5 mm; 26 of
  // them here) that shelling does not reach; wrong sizes and non-finite
  // depths are rejected.
  std::vector<std::uint8_t> ball(T, 0);
  for (std::size_t t = 0; t < T; ++t) ball[t] = g.centroids[t].norm() < 7;
  std::vector<double> ball_depth(T, 0.0);
  for (std::size_t t = 0; t < T; ++t) ball_depth[t] = ball[t] ? 7 - g.centroids[t].norm() : 0.0;
  auto once = ball;
  fill_outside_tunnels(g.mesh, once);  // the rim's stray cavities
  for (TunnelGrowth growth :
       {TunnelGrowth::Shelling, TunnelGrowth::ShellingThenSimple, TunnelGrowth::Simple}) {
    auto again = once;
    const int cut = cut_inside_handles(g.mesh, again, ball_depth, growth);
    EXPECT_EQ(boundary_euler_characteristic(g, again), 2);
    if (growth != TunnelGrowth::Shelling) {
      EXPECT_EQ(cut, 0);
      EXPECT_EQ(again, once);
    }
    for (std::size_t t = 0; t < T; ++t)
      if (again[t] != once[t]) {
        EXPECT_TRUE(once[t]);
        EXPECT_LT(ball_depth[t], 0.5);
      }
  }
  auto again = once;
  std::vector<double> short_depth(3, 0.0);
  EXPECT_THROW(cut_inside_handles(g.mesh, again, short_depth), InvalidInputError);
  ball_depth[0] = std::nan("");
  EXPECT_THROW(cut_inside_handles(g.mesh, again, ball_depth), InvalidInputError);
  std::vector<std::uint8_t> empty(T, 0);  // nothing inside: still checked
  EXPECT_THROW(cut_inside_handles(g.mesh, empty, ball_depth), InvalidInputError);
  ball_depth[0] = 0;
  EXPECT_EQ(cut_inside_handles(g.mesh, empty, ball_depth), 0);
}

TEST(TetTopology, FillsTheCavityOfAHollowBall) {
  const Grid& g = grid();
  std::vector<std::uint8_t> inside(g.mesh.tets.size(), 0);
  for (std::size_t t = 0; t < inside.size(); ++t) {
    const double r = g.centroids[t].norm();
    inside[t] = r > 4 && r < 8;
  }
  // Two spheres (V - E + F = 4), give or take pinches of the centroid
  // labelling at the rims.
  EXPECT_GE(boundary_euler_characteristic(g, inside), 4);
  fill_outside_tunnels(g.mesh, inside);
  EXPECT_EQ(boundary_euler_characteristic(g, inside), 2);
  for (std::size_t t = 0; t < inside.size(); ++t) {
    const double r = g.centroids[t].norm();
    if (r < 4) {
      EXPECT_TRUE(inside[t]) << "cavity tet " << t << " at r = " << r;
    }
    if (r > 8.5) {
      EXPECT_FALSE(inside[t]) << "outside tet " << t << " at r = " << r;
    }
  }
}

TEST(TetTopology, LeavesABallAloneAndRejectsWrongSizes) {
  const Grid& g = grid();
  std::vector<std::uint8_t> inside(g.mesh.tets.size(), 0);
  for (std::size_t t = 0; t < inside.size(); ++t) inside[t] = g.centroids[t].norm() < 7;
  // A ball labelled by centroids may enclose a stray tet at its rim (all
  // its faces inside): that is a cavity and is filled, nothing else.
  auto once = inside;
  const int filled = fill_outside_tunnels(g.mesh, once);
  EXPECT_LE(filled, 5);
  for (std::size_t t = 0; t < inside.size(); ++t)
    if (once[t] != inside[t]) {
      EXPECT_NEAR(g.centroids[t].norm(), 7, 1.0) << "tet " << t;
    }
  EXPECT_EQ(boundary_euler_characteristic(g, once), 2);
  // Filling a ball changes nothing.
  auto twice = once;
  EXPECT_EQ(fill_outside_tunnels(g.mesh, twice), 0);
  EXPECT_EQ(twice, once);
  std::vector<std::uint8_t> wrong(3, 0);
  EXPECT_THROW(fill_outside_tunnels(g.mesh, wrong), InvalidInputError);
  EXPECT_THROW(fill_outside_tunnels(g.mesh, inside, wrong), InvalidInputError);
}

TEST(TetTopology, CrescentReconstructionsAreTopologicalSpheres) {
  // The crescent's thin horns gave the cut surface handles (genus 2-3 on
  // these frames before tunnels were filled); a ventricle has none. The
  // handles come with the arc-length correspondence; with matched normals
  // (the default) frame 4 has none, so both are checked.
  phantoms::PhantomSpec spec;
  spec.family = "crescent-rv";
  spec.motion.frames = 10;
  const auto series =
      phantoms::generate_series(spec, phantoms::Subject{"s", 'F', 30, 1.6, 900, 150, 60});
  for (int frame : {0, 4}) {
    const FrameReconstruction d = reconstruct_frame(series.contours, frame);
    EXPECT_TRUE(test_support::is_closed_sphere(d.mesh)) << frame << ": " << d.validity.summary();
    EXPECT_EQ(d.validity.genus, 0) << "frame " << frame;
    ReconParams arc;
    arc.points.correspondence = CorrespondenceMethod::ArcLength;
    // Interpolated across the valve plane (points.cut_planes) the basal
    // horns make no handle either: the handles come from the paths that
    // cut the septal arc there.
    arc.points.cut_planes.enabled = false;
    const FrameReconstruction r = reconstruct_frame(series.contours, frame, arc);
    EXPECT_TRUE(test_support::is_closed_sphere(r.mesh)) << frame << ": " << r.validity.summary();
    EXPECT_EQ(r.validity.genus, 0) << "frame " << frame;
    ReconParams off = arc;
    off.cut.fill_tunnels = false;
    EXPECT_GT(reconstruct_frame(series.contours, frame, off).validity.genus, 0)
        << "frame " << frame << " had no handle to remove: the test checks nothing";
  }
}

TEST(TetTopology, FillsWhoseRepairFailsOrInflatesAreUndone) {
  // The sensitivity study's subject 3 with a 3 mm breath-hold shift. At ED
  // without interpolation the repair after the first fill could not make
  // the surface manifold (83 edges, 10 vertices left) and failed the frame;
  // at ES with alpha 1 mm the repair after the second fill grew the inside
  // by 5.7 %. In the g++ release build both now take the undo path
  // (tunnel_fill_undone); other compilers round differently
  // and may not meet these defects, so the test checks what must hold in
  // any case: a manifold cut, and a volume within 1 % of the cut without
  // tunnel filling.
  const studies::Study study =
      studies::read_study(test_paths::source_dir() + "/studies/sensitivity.json");
  const auto variant =
      std::find_if(study.variants.begin(), study.variants.end(),
                   [](const studies::Variant& v) { return v.name == "shift-3mm"; });
  ASSERT_NE(variant, study.variants.end());
  ASSERT_GE(study.subjects.size(), 3u);
  const auto series = phantoms::generate_series(variant->spec, study.subjects[2], 2);
  auto check = [&](int frame, ReconParams p) {
    SCOPED_TRACE("frame " + std::to_string(frame));
    const auto sets = frame_point_sets(series.contours, frame, p);
    ASSERT_EQ(sets.size(), 1u);
    const GraphCutResult filled = graph_cut_surface(sets[0], p.cut);
    const MeshValidity v = check_validity(filled.surface);
    EXPECT_TRUE(v.closed() && v.manifold() && v.oriented() && v.outward) << v.summary();
    p.cut.fill_tunnels = false;
    const GraphCutResult plain = graph_cut_surface(sets[0], p.cut);
    EXPECT_NEAR(mesh_volume_ml(filled.surface), mesh_volume_ml(plain.surface),
                0.01 * mesh_volume_ml(plain.surface));
  };
  ReconParams ed;
  ed.points.interpolate = false;
  check(0, ed);
  ReconParams es;
  es.cut.alpha_mm = 1.0;
  check(8, es);
}

// On the paper cohort the simple fill left handles in three frames: its
// repair opened them again, or the fill was undone for adding more than 1 %
// volume. Subject 7 frame 12 (genus 5 before) is closed by the retry
// (a shelling plug, or a handle cut where that costs less), within the volume allowance.
namespace {
// A paper-cohort frame (subject index as in the study, from 0), its point
// set, and the graph cut of it, checked valid and genus 0.
struct CohortCut {
  phantoms::PhantomSeries series;
  std::vector<DensePointSet> sets;
  GraphCutResult cut;
};
CohortCut cohort_cut(std::size_t subject, int frame) {
  const auto study = studies::read_study(test_paths::source_dir() + "/studies/paper-cohort.json");
  CohortCut c;
  c.series = phantoms::generate_series(study.variants.at(0).spec, study.subjects.at(subject),
                                       static_cast<int>(subject));
  c.sets = frame_point_sets(c.series.contours, frame);
  EXPECT_EQ(c.sets.size(), 1u);
  c.cut = graph_cut_surface(c.sets.at(0));
  const MeshValidity v = check_validity(c.cut.surface);
  EXPECT_TRUE(v.valid()) << v.summary();
  EXPECT_EQ(v.genus, 0);
  return c;
}
}  // namespace

TEST(TetTopology, RetryWithShellingClosesWhatTheSimpleFillLeft) {
  const auto [series, sets, r] = cohort_cut(6, 12);
  EXPECT_NE(r.stats.repair.tunnel_growth, TunnelGrowth::Simple);
  EXPECT_FALSE(r.stats.repair.tunnel_fill_undone);
  // The frame's record says which growth was kept; the final mesh is genus 0.
  const FrameReconstruction fr = reconstruct_frame(series.contours, 12);
  ASSERT_EQ(fr.groups.size(), 1u);
  EXPECT_EQ(fr.groups[0].cut.repair.tunnel_growth, r.stats.repair.tunnel_growth);
  EXPECT_EQ(fr.groups[0].cut.repair.tunnel_tets, r.stats.repair.tunnel_tets);
  EXPECT_EQ(fr.validity.genus, 0);
  // Without tunnel filling the handles are there: the test checks something.
  GraphCutParams off;
  off.fill_tunnels = false;
  EXPECT_GT(check_validity(graph_cut_surface(sets[0], off).surface).genus, 0);
}

// Paper cohort subject 3, frame 9: genus 4 after the first repair, and the
// simple fill's repair opened a handle again. Plugging by shelling closed
// it with a membrane one tet thick across the handle, a blade about 20 mm
// long that remeshing could not shape: 42 of the cohort's 51 triangles
// below 10 degrees. Cutting the handles instead takes 28 tets
// (about 3 mm^3) and has the lower energy, so it is kept: no triangle
// below 10 degrees is left in the frame.
TEST(TetTopology, RetryCutsHandlesWherePluggingCostsMore) {
  const auto [series, sets, r] = cohort_cut(2, 9);
  EXPECT_GT(r.stats.repair.handle_cut_tets, 0);
  EXPECT_LT(r.stats.repair.handle_cut_tets, 100);
  EXPECT_EQ(r.stats.repair.tunnel_tets, 0);
  EXPECT_FALSE(r.stats.repair.tunnel_fill_undone);
  // The handles cost little volume: within 1 % of the cut with them.
  GraphCutParams off;
  off.fill_tunnels = false;
  const GraphCutResult plain = graph_cut_surface(sets[0], off);
  EXPECT_GT(check_validity(plain.surface).genus, 0);
  EXPECT_NEAR(mesh_volume_ml(r.surface), mesh_volume_ml(plain.surface),
              0.01 * mesh_volume_ml(plain.surface));
  const FrameReconstruction fr = reconstruct_frame(series.contours, 9);
  ASSERT_EQ(fr.groups.size(), 1u);
  EXPECT_EQ(fr.groups[0].cut.repair.handle_cut_tets, r.stats.repair.handle_cut_tets);
  EXPECT_TRUE(test_support::is_closed_sphere(fr.mesh)) << fr.validity.summary();
  EXPECT_EQ(fr.validity.genus, 0);
  EXPECT_EQ(mesh_quality(fr.mesh).count_min_angle_below_10, 0);
}

namespace {
// The RV with outflow tract at 6 mm slices as phantom-accuracy draws it
// (150 mL ED, 60 mL ES, 10 frames).
phantoms::PhantomSeries outflow_6mm() {
  phantoms::PhantomSpec spec;
  spec.family = "rv-outflow";
  spec.acquisition.slice_thickness_mm = 6;
  spec.motion.frames = 10;
  return phantoms::generate_series(spec, phantoms::Subject{"phantom", 'F', 30, 1.6, 900, 150, 60});
}
// Its dense points without partial planes (once the default):
// the point set on which the repair paths below were met. With partial
// planes the cut there needs neither.
ReconParams without_partial_planes() {
  ReconParams p;
  p.points.cut_planes.partial_planes = false;
  return p;
}
}  // namespace

// The RV with outflow tract at 6 mm slices (phantom-accuracy's case, ED):
// the simple fill plugged the slit between tube and body with 7 tets of the
// padded box (sink, and empty of data), so a box corner 38 mm from every
// data point became a surface vertex. A fill that reaches the box is
// undone like one that inflates, and the retries are tried from
// there: the handle is cut instead. Every vertex of the cut surface is then
// a dense point, so none is farther from the truth than the worst point.
TEST(TetTopology, FillsThatReachThePaddedBoxAreUndone) {
  const auto series = outflow_6mm();
  const auto sets = frame_point_sets(series.contours, 0, without_partial_planes());
  ASSERT_EQ(sets.size(), 1u);
  const auto& pts = sets[0].points;
  const GraphCutResult r = graph_cut_surface(sets[0]);
  EXPECT_TRUE(check_validity(r.surface).valid());
  EXPECT_EQ(check_validity(r.surface).genus, 0);
  EXPECT_GT(r.stats.repair.handle_cut_tets, 0);
  int off_data = 0;
  for (const auto& v : r.surface.vertices) {
    double nearest = 1e300;
    for (const auto& q : pts) nearest = std::min(nearest, (q - v).squaredNorm());
    off_data += nearest > 0;
  }
  EXPECT_EQ(off_data, 0);
  const auto shape = series.truth.frame_shape(0);
  double worst_point = 0, worst_vertex = 0;
  for (const auto& q : pts)
    worst_point =
        std::max(worst_point, std::abs(shape->closest_surface_point(q).signed_distance_mm));
  for (const auto& v : r.surface.vertices)
    worst_vertex =
        std::max(worst_vertex, std::abs(shape->closest_surface_point(v).signed_distance_mm));
  EXPECT_LE(worst_vertex, worst_point);
}

// The same frame: the manifold repair's local rule cycles at a pinch where
// the tube's wall meets the body's, and the blunt rule takes over. It used
// to fill every tet around the defect, tets that a contour plane cuts
// outside every contour among them, and the defect walked along the crease:
// 180 such tets over 20 mm, a fin whose faces (edges up to 36 mm) reached
// 10.7 mm outside the truth while every vertex stayed a dense point
// under the fill-first rule. The blunt rule fills or empties around each
// defect, whichever costs less (held tets ten times their volume): it empties there. No face
// of the cut surface is then farther from the truth than the worst dense
// point (measured: face centroids 3.54 mm, points 3.83 mm).
TEST(TetTopology, BluntRepairLeavesTetsHeldOutside) {
  const auto series = outflow_6mm();
  const auto sets = frame_point_sets(series.contours, 0, without_partial_planes());
  ASSERT_EQ(sets.size(), 1u);
  const GraphCutResult r = graph_cut_surface(sets[0]);
  ASSERT_TRUE(check_validity(r.surface).valid());
  EXPECT_EQ(check_validity(r.surface).genus, 0);
  const auto shape = series.truth.frame_shape(0);
  double worst_point = 0, worst_face = 0;
  for (const auto& q : sets[0].points)
    worst_point =
        std::max(worst_point, std::abs(shape->closest_surface_point(q).signed_distance_mm));
  const auto& m = r.surface;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d c =
        (m.vertices[static_cast<std::size_t>(t[0])] + m.vertices[static_cast<std::size_t>(t[1])] +
         m.vertices[static_cast<std::size_t>(t[2])]) /
        3;
    worst_face = std::max(worst_face, std::abs(shape->closest_surface_point(c).signed_distance_mm));
  }
  EXPECT_LE(worst_face, worst_point);
}

namespace {
// The properties CleanLabelCheck vouches for, looked at globally: the inside
// tets are face-connected, and every outside tet reaches an anchor tet
// through outside tets.
bool globally_clean(const TetMesh& m, const std::vector<std::uint8_t>& inside,
                    const std::vector<std::uint8_t>& anchor) {
  const std::size_t T = m.tets.size();
  auto reach = [&](std::uint8_t label, const std::vector<int>& from) {
    std::vector<std::uint8_t> seen(T, 0);
    std::vector<int> todo = from;
    for (int t : from) seen[static_cast<std::size_t>(t)] = 1;
    while (!todo.empty()) {
      const int t = todo.back();
      todo.pop_back();
      for (int n : m.neighbors[static_cast<std::size_t>(t)])
        if (n >= 0 && inside[static_cast<std::size_t>(n)] == label &&
            !seen[static_cast<std::size_t>(n)]) {
          seen[static_cast<std::size_t>(n)] = 1;
          todo.push_back(n);
        }
    }
    for (std::size_t t = 0; t < T; ++t)
      if (inside[t] == label && !seen[t]) return false;
    return true;
  };
  std::vector<int> one_inside, anchors_outside;
  for (std::size_t t = 0; t < T; ++t) {
    if (inside[t] && one_inside.empty()) one_inside.push_back(static_cast<int>(t));
    if (!inside[t] && anchor[t]) anchors_outside.push_back(static_cast<int>(t));
  }
  return !one_inside.empty() && reach(1, one_inside) && reach(0, anchors_outside);
}
}  // namespace

TEST(TetTopology, CleanLabelCheckOnlyVouchesForCleanLabels) {
  const Grid& g = grid();
  const std::size_t T = g.mesh.tets.size();
  // Anchors: the tets on the grid's outer layer (as the padded box's tets
  // in the graph cut).
  std::vector<std::uint8_t> anchor(T, 0);
  for (std::size_t t = 0; t < T; ++t)
    for (int v : g.mesh.tets[t])
      anchor[t] = anchor[t] || g.points[static_cast<std::size_t>(v)].cwiseAbs().maxCoeff() > 11.5;
  // A ball, its stray rim cavities filled: clean.
  std::vector<std::uint8_t> clean(T, 0);
  for (std::size_t t = 0; t < T; ++t) clean[t] = g.centroids[t].norm() < 7;
  fill_outside_tunnels(g.mesh, clean);
  ASSERT_TRUE(globally_clean(g.mesh, clean, anchor));
  CleanLabelCheck check(T);
  EXPECT_TRUE(check.holds(g.mesh, clean, clean, anchor));

  auto nearest = [&](const Vector3d& x, std::uint8_t label) {
    std::size_t best = 0;
    double d = 1e300;
    for (std::size_t t = 0; t < T; ++t)
      if (clean[t] == label && (g.centroids[t] - x).norm() < d)
        d = (g.centroids[t] - x).norm(), best = t;
    return best;
  };
  auto flipped = [&](std::initializer_list<std::size_t> tets) {
    auto l = clean;
    for (auto t : tets) l[t] = !l[t];
    return l;
  };
  // A tet deep inside emptied: a cavity. Not clean, and not vouched for.
  const auto cavity = flipped({nearest(Vector3d(0.3, 0.2, 0.1), 1)});
  EXPECT_FALSE(globally_clean(g.mesh, cavity, anchor));
  EXPECT_FALSE(check.holds(g.mesh, cavity, clean, anchor));
  // A lone tet far outside filled: a second inside component.
  const auto island = flipped({nearest(Vector3d(10, 0.2, 0.1), 0)});
  EXPECT_FALSE(globally_clean(g.mesh, island, anchor));
  EXPECT_FALSE(check.holds(g.mesh, island, clean, anchor));
  // An anchor tet changed: never vouched for.
  std::size_t an = 0;
  while (!anchor[an]) ++an;
  EXPECT_FALSE(check.holds(g.mesh, flipped({an}), clean, anchor));
  // Rim tets changed either way: still clean, and shown locally.
  const auto rim_out = flipped({nearest(Vector3d(6.8, 0, 0), 1)});
  // (an outside tet sharing a face with the ball)
  auto on_rim = [&](const Vector3d& x) {
    std::size_t best = 0;
    double d = 1e300;
    for (std::size_t t = 0; t < T; ++t) {
      if (clean[t]) continue;
      bool touches = false;
      for (int n : g.mesh.neighbors[t])
        touches = touches || (n >= 0 && clean[static_cast<std::size_t>(n)]);
      if (touches && (g.centroids[t] - x).norm() < d) d = (g.centroids[t] - x).norm(), best = t;
    }
    return best;
  };
  const auto rim_in = flipped({on_rim(Vector3d(0, 7.2, 0))});
  EXPECT_TRUE(globally_clean(g.mesh, rim_out, anchor));
  EXPECT_TRUE(check.holds(g.mesh, rim_out, clean, anchor));
  EXPECT_TRUE(globally_clean(g.mesh, rim_in, anchor));
  EXPECT_TRUE(check.holds(g.mesh, rim_in, clean, anchor));

  // Random flips of 1-30 tets within 5.5-8.5 mm of the centre (repair-sized
  // edits at the surface, each of a tet with a face on the current
  // boundary): whenever the check vouches, the labels are clean.
  std::vector<std::size_t> shell;
  for (std::size_t t = 0; t < T; ++t)
    if (const double r = g.centroids[t].norm(); r > 5.5 && r < 8.5) shell.push_back(t);
  std::mt19937 rng(11);
  int vouched = 0, clean_but_not_shown = 0, not_clean = 0;
  for (int trial = 0; trial < 300; ++trial) {
    auto l = clean;
    const int k = 1 + static_cast<int>(rng() % 30);
    // Clustered edits (as a repair's): around one shell tet.
    const Vector3d centre = g.centroids[shell[rng() % shell.size()]];
    std::vector<std::size_t> near;
    for (auto t : shell)
      if ((g.centroids[t] - centre).norm() < 2.0) near.push_back(t);
    for (int i = 0; i < k; ++i) {
      std::vector<std::size_t> boundary;
      for (auto t : near)
        for (int n : g.mesh.neighbors[t])
          if (n >= 0 && l[static_cast<std::size_t>(n)] != l[t]) {
            boundary.push_back(t);
            break;
          }
      if (boundary.empty()) break;
      const auto t = boundary[rng() % boundary.size()];
      l[t] = !l[t];
    }
    const bool shown = check.holds(g.mesh, l, clean, anchor);
    const bool truth = globally_clean(g.mesh, l, anchor);
    if (shown) {
      ++vouched;
      EXPECT_TRUE(truth) << "trial " << trial;
    } else if (truth) {
      ++clean_but_not_shown;
    } else {
      ++not_clean;
    }
  }
  // The trials exercise both answers.
  EXPECT_GT(vouched, 30);
  EXPECT_GT(not_clean, 30);
  std::cout << "vouched " << vouched << ", clean but not shown " << clean_but_not_shown
            << ", not clean " << not_clean << "\n";
  EXPECT_THROW(check.holds(g.mesh, std::vector<std::uint8_t>(3, 0), clean, anchor),
               InvalidInputError);
}
