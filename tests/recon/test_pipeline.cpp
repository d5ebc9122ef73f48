// The reconstruction against analytic truth, on real data, and on bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <unordered_map>
#include <thread>

#include "metrics/core/errors.h"
#include "metrics/validity.h"
#include "phantoms/phantom.h"
#include "recon/contours/contour_io.h"
#include "recon/points/cut_planes.h"
#include "recon/cut/delaunay.h"
#include "recon/baselines/disc_summation.h"
#include "recon/cut/graph_cut.h"
#include "recon/points/medial_axis.h"
#include "recon/geometry/polygon.h"
#include "recon/reconstruct.h"
#include "recon/stack/stack.h"
#include "phantom_series.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {
// A case of the phantom-accuracy study: one subject of 150 / 60 mL, 10
// frames, exact contours at the given slice spacing.
phantoms::PhantomSeries accuracy_case(const char* family, double slice_mm) {
  phantoms::PhantomSpec spec;
  spec.family = family;
  spec.motion.frames = 10;
  spec.acquisition.slice_thickness_mm = slice_mm;
  return phantoms::generate_series(spec, phantoms::Subject{"phantom", 'F', 30, 1.6, 900, 150, 60});
}
}  // namespace

TEST(PointSet, DensePointsLieOnTheTrueSurface) {
  // Issue 3 acceptance where it holds today: measured points within 0.05 mm
  // (plus the phantom's own distance bound at creases), interpolated points
  // within 1 mm and the apex within 3 mm, for the ellipsoidal shapes.
  for (const auto& family : {"ellipsoid", "truncated-ellipsoid"}) {
    const auto series = test_support::exact_series(family);
    const auto shape = series.truth.frame_shape(0);
    const auto sets = frame_point_sets(series.contours, 0);
    ASSERT_EQ(sets.size(), 1u);
    const auto& ps = sets[0];
    double worst[2] = {0, 0};
    for (std::size_t i = 0; i < ps.points.size(); ++i) {
      const int k = static_cast<int>(ps.kinds[i]);
      if (k > 1) continue;
      worst[k] = std::max(worst[k], std::abs(shape->closest_surface_point(ps.points[i]).signed_distance_mm));
    }
    EXPECT_LT(worst[0], 0.05 + shape->distance_bound_mm()) << family;
    EXPECT_LT(worst[1], 1.0) << family;
    ASSERT_TRUE(ps.has_apex);
    EXPECT_LT((ps.apex - shape->apex()).norm(), 3.0) << family;
  }
}

TEST(PointSet, CrescentUnderAFlatValvePlaneInterpolatesWithinOneMillimetre) {
  // Issue 3's 1 mm for interpolated points, on the crescent with its valve
  // plane parallel to the slices (measured 0.27 mm with matched normals).
  // With the default 15 deg tilt the plane crosses three gaps, 30 mm across
  // per 8 mm slice, and the septal crease moves along the septal arc between
  // two slices: a straight (or cubic) path between corresponding points cuts
  // the arc's sagitta, 3.5 mm, whatever the correspondence; the plane found
  // from the basal chords removes it (the next test, recon/points/cut_planes.h).
  phantoms::PhantomSpec spec;
  spec.family = "crescent-rv";
  spec.shape_params = {{"base_tilt_deg", 0}};
  spec.motion.frames = 1;
  const auto series = test_support::exact_series(spec);
  const auto shape = series.truth.frame_shape(0);
  const auto sets = frame_point_sets(series.contours, 0);
  ASSERT_EQ(sets.size(), 1u);
  double worst[2] = {0, 0};
  int interpolated = 0;
  for (std::size_t i = 0; i < sets[0].points.size(); ++i) {
    const int k = static_cast<int>(sets[0].kinds[i]);
    if (k > 1) continue;
    interpolated += k == 1;
    worst[k] = std::max(worst[k], std::abs(shape->closest_surface_point(sets[0].points[i]).signed_distance_mm));
  }
  EXPECT_GT(interpolated, 5000);
  EXPECT_LT(worst[0], 0.05 + shape->distance_bound_mm());
  EXPECT_LT(worst[1], 1.0);
}

TEST(PointSet, CrescentUnderItsTiltedValvePlaneInterpolatesWithinOneMillimetre) {
  // Issue 3's 1 mm on the crescent with its default 15 deg valve plane, over
  // a beating cycle (10 frames): the plane is found from the chords of the
  // basal contours and the gaps it crosses are interpolated across it
  // (recon/points/cut_planes.h). Measured (2026-12-15): worst 0.72-0.85 mm per
  // frame, near the apex. Along the correspondence alone (points.cut_planes
  // off) the same frames reach 2.6-5.4 mm, 1.5-3 % of points beyond 1 mm.
  const auto series = test_support::exact_series("crescent-rv", 10);
  double worst_any = 0;
  int over = 0;
  for (int frame = 0; frame < 10; ++frame) {
    const auto shape = series.truth.frame_shape(frame);
    const auto sets = frame_point_sets(series.contours, frame);
    ASSERT_EQ(sets.size(), 1u);
    EXPECT_EQ(sets[0].cut_planes.size(), 1u) << "frame " << frame;
    double worst_measured = 0;
    for (std::size_t i = 0; i < sets[0].points.size(); ++i) {
      const int k = static_cast<int>(sets[0].kinds[i]);
      if (k > 1) continue;
      const double d = std::abs(shape->closest_surface_point(sets[0].points[i]).signed_distance_mm);
      if (k == 0) {
        worst_measured = std::max(worst_measured, d);
      } else {
        worst_any = std::max(worst_any, d);
        over += d > 1.0;
      }
    }
    EXPECT_LT(worst_measured, 0.05 + shape->distance_bound_mm()) << "frame " << frame;
  }
  EXPECT_EQ(over, 0);
  EXPECT_LT(worst_any, 1.0);
  // Without the planes the same frames are off by more (the test would not
  // notice the rule going away otherwise).
  ReconParams off;
  off.points.cut_planes.enabled = false;
  const auto sets = frame_point_sets(series.contours, 0, off);
  const auto shape = series.truth.frame_shape(0);
  double worst_off = 0;
  for (std::size_t i = 0; i < sets[0].points.size(); ++i)
    if (sets[0].kinds[i] == PointKind::Interpolated)
      worst_off = std::max(worst_off, std::abs(shape->closest_surface_point(sets[0].points[i]).signed_distance_mm));
  EXPECT_GT(worst_off, 2.0);
}

TEST(PointSet, OutflowBodyValvePlaneIsFollowedAsAPartialPlane) {
  // The RV with outflow tract (8 mm slices, exact contours, its own size):
  // the tube rises through the body's 15 deg valve plane, so that plane
  // does not bound the shape and was not found before partial planes; the
  // basal gaps were interpolated along the correspondence, whose paths cut
  // the septal arc (worst interpolated point 6.28 mm off the true surface).
  // Found as a partial plane and followed (cut_planes.h, off by default):
  // measured 2.85 mm, the rest at the body's top and the tube's lower end
  // (issue 3's 1 mm is not met on this phantom). The 2.85 mm point is the
  // septal horn's tip at 9.6 mm, where the plane's line runs along the
  // horn and clips it lengthwise (README, "Known gaps").
  const auto series = test_support::exact_series("rv-outflow");
  const auto shape = series.truth.frame_shape(0);
  auto worst_interpolated = [&](const ReconParams& p, std::vector<CutPlane>* planes) {
    const auto sets = frame_point_sets(series.contours, 0, p);
    if (planes) *planes = sets.at(0).cut_planes;
    double worst = 0;
    for (std::size_t i = 0; i < sets.at(0).points.size(); ++i)
      if (sets[0].kinds[i] == PointKind::Interpolated)
        worst = std::max(worst, std::abs(shape->closest_surface_point(sets[0].points[i]).signed_distance_mm));
    return worst;
  };
  std::vector<CutPlane> planes;
  const double with = worst_interpolated(ReconParams{}, &planes);  // on by default since 2026-12-20
  const Vector3d body(0, -std::sin(15 * std::numbers::pi / 180), std::cos(15 * std::numbers::pi / 180));
  int partial = 0;
  for (const auto& cp : planes) partial += cp.partial && cp.normal.dot(body) > std::cos(0.01 * std::numbers::pi / 180);
  EXPECT_EQ(partial, 1);
  ReconParams off;
  off.points.cut_planes.partial_planes = false;
  const double without = worst_interpolated(off, nullptr);
  EXPECT_LT(with, 3.0);
  EXPECT_GT(without, 6.0);
}

TEST(PointSet, OutflowBodyValvePlaneIsFoundOverTheCycle) {
  // The same phantom over a beating cycle (10 frames). Toward end systole the
  // body's 15 deg valve plane, whose line moves 30 mm across a section per
  // 8 mm slice, meets the body on layers that the tract does not cross:
  // both its chords are whole, and the tract crosses the plane elsewhere.
  // Such a plane is partial when it bounds one side (every contour on the
  // apical side inside, only the tract on a layer of the other), and it was
  // not found in 6 of the 10 frames before 2026-12-21; those gaps went
  // along the correspondence, up to 9.17 mm off the true surface.
  // Measured: found in 8 frames (not 3 and 7, where only one layer meets
  // the plane along 8 mm or more); their worst interpolated points 2.79-4.47
  // mm, against 3.86-9.17 mm in frames 1, 2, 5 and 8 before (issue 3's 1 mm
  // is not met on this phantom; README, "Known gaps").
  const auto series = test_support::exact_series("rv-outflow", 10);
  const Vector3d body(0, -std::sin(15 * std::numbers::pi / 180), std::cos(15 * std::numbers::pi / 180));
  int found = 0;
  for (int frame = 0; frame < 10; ++frame) {
    const auto sets = frame_point_sets(series.contours, frame);
    ASSERT_EQ(sets.size(), 1u);
    bool body_plane = false;
    for (const auto& cp : sets[0].cut_planes) body_plane = body_plane || (cp.partial && cp.normal.dot(body) > std::cos(1.0 * std::numbers::pi / 180));
    found += body_plane;
    if (frame == 3 || frame == 7) continue;
    EXPECT_TRUE(body_plane) << "frame " << frame;
    if (frame != 1 && frame != 5) continue;  // two of the four frames it gained (distances take a while)
    const auto shape = series.truth.frame_shape(frame);
    double worst = 0;
    for (std::size_t i = 0; i < sets[0].points.size(); ++i)
      if (sets[0].kinds[i] == PointKind::Interpolated)
        worst = std::max(worst, std::abs(shape->closest_surface_point(sets[0].points[i]).signed_distance_mm));
    EXPECT_LT(worst, frame == 1 ? 3.0 : 3.5) << "frame " << frame << " (measured 2.79 and 3.13 mm; 4.40 and 9.17 without the plane)";
  }
  EXPECT_GE(found, 8);
}

TEST(PointSet, OutflowTractJunctionRemeshesWithoutLowAngles) {
  // phantom-accuracy's outflow case at 8 mm, ED (150 mL): with partial
  // planes the cut has a thin blade of tets where the tube's lower end
  // leaves the body, and remeshing folded there even at half the target;
  // its faces stayed cut facets and 7 triangles below 10 deg survived the
  // clean-up. Refined at a quarter of the target (2026-12-20), none do.
  const auto series = accuracy_case("rv-outflow", 8);
  const auto r = reconstruct_frame(series.contours, 0);
  ASSERT_TRUE(r.validity.valid()) << r.validity.summary();
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_GT(r.groups[0].remesh_kept_faces, 0);  // the fold is still met ...
  EXPECT_EQ(r.groups[0].remesh_unrefined_kept_faces, 0);  // ... and remeshed finer
  EXPECT_EQ(r.groups[0].low_angle_after, 0);
  EXPECT_NEAR(r.volume_ml, 148.6, 0.1);  // -0.95 % against the exact 150 mL
}

TEST(PointSet, ObliqueApicalCrescentsArePairedByProximity) {
  // The crescent's last two sections (8 mm apart, the apical one about 4 mm
  // thick) do not overlap in projection: the apical shell is oblique. Paired
  // by proximity, the gap gets interpolated layers and the apex is
  // extrapolated from the right contour: within 3 mm of the true apex
  // (measured 0.4 mm; 4.6 mm when the gap was left open), and the
  // reconstructed surface reaches it within half a slice spacing.
  const auto series = test_support::exact_series("crescent-rv");
  const auto shape = series.truth.frame_shape(0);
  const auto sets = frame_point_sets(series.contours, 0);
  ASSERT_EQ(sets.size(), 1u);
  const auto& ps = sets[0];
  int proximity = 0, ends = 0;
  for (const auto& g : ps.gaps) {
    proximity += g.proximity_pairs;
    ends += g.ends;
  }
  EXPECT_EQ(proximity, 1);
  EXPECT_EQ(ends, 0);
  ASSERT_TRUE(ps.has_apex);
  EXPECT_LT((ps.apex - shape->apex()).norm(), 3.0);
  const auto r = reconstruct_frame(series.contours, 0);
  double nearest = 1e300;
  for (const auto& v : r.mesh.vertices) nearest = std::min(nearest, (v - shape->apex()).norm());
  EXPECT_LT(nearest, 4.0);
  // Without proximity matching the apical contour is a branch end.
  ReconParams p;
  p.points.proximity_match_fraction = 0;
  int ends_without = 0;
  const auto without = frame_point_sets(series.contours, 0, p);
  for (const auto& g : without.at(0).gaps) ends_without += g.ends;
  EXPECT_EQ(ends_without, 2);
}

TEST(MedialAxis, CrescentAxisIsInsideWhileCentroidIsNot) {
  const auto shape = phantoms::make_crescent_rv({});
  const auto loops = shape->section(phantoms::Plane::from_normal(Vector3d(0, 0, -10), Vector3d::UnitZ()), 0.5);
  ASSERT_EQ(loops.size(), 1u);
  Polygon2 poly;
  for (const auto& p : loops[0].points) poly.emplace_back(p.x(), p.y());
  EXPECT_FALSE(point_in_polygon(area_centroid(poly), poly));
  const auto axis = medial_axis(poly, 0.5);
  ASSERT_GT(axis.size(), 10u);
  for (const auto& m : axis) {
    EXPECT_TRUE(point_in_polygon(m.point, poly));
    // Each medial point is the centre of an inscribed circle: its radius
    // equals its distance to the boundary within the sampling (0.5 mm).
    EXPECT_NEAR(m.radius_mm, distance_to_boundary(m.point, poly), 0.5);
  }
  EXPECT_TRUE(point_in_polygon(medial_pole(axis).point, poly));
}

TEST(MedialAxis, TipCentreAndElongationOfEllipseAndCrescent) {
  // An ellipse 30 x 12 mm: its thin ends are the two ends of the axis, so
  // their midpoint is the centre (within the 0.5 mm sampling); elongation
  // 2 (a/b - b/a) = 4.2 (the axis ends at the centres of curvature of the
  // vertices, radius b^2/a = 0.4 b, above the 0.2 pruning), within 0.1 for
  // the Voronoi vertices of 0.5 mm boundary samples.
  Polygon2 ellipse;
  for (int i = 0; i < 400; ++i) {
    const double t = 2 * std::numbers::pi * i / 400;
    ellipse.emplace_back(5 + 30 * std::cos(t), -3 + 12 * std::sin(t));
  }
  const auto ae = medial_axis(ellipse, 0.5);
  EXPECT_LT((medial_tip_centre(ae) - Vector2d(5, -3)).norm(), 0.5);
  EXPECT_NEAR(medial_elongation(ae), 4.2, 0.1);
  // A circle: no thin end, the pole; elongation near 0.
  Polygon2 circle;
  for (int i = 0; i < 400; ++i) {
    const double t = 2 * std::numbers::pi * i / 400;
    circle.emplace_back(20 * std::cos(t), 20 * std::sin(t));
  }
  const auto ac = medial_axis(circle, 0.5);
  EXPECT_LT(medial_tip_centre(ac).norm(), 0.5);
  EXPECT_LT(medial_elongation(ac), 0.5);
  // The crescent phantom near its apex: the tip centre lies between the
  // horns, outside the crescent, the pole inside it.
  const auto shape = phantoms::make_crescent_rv({});
  const auto loops = shape->section(phantoms::Plane::from_normal(Vector3d(0, 0, -60), Vector3d::UnitZ()), 0.5);
  ASSERT_EQ(loops.size(), 1u);
  Polygon2 crescent;
  for (const auto& p : loops[0].points) crescent.emplace_back(p.x(), p.y());
  const auto ax = medial_axis(crescent, 0.5);
  EXPECT_GT(medial_elongation(ax), 4.0);
  EXPECT_FALSE(point_in_polygon(medial_tip_centre(ax), crescent));
  EXPECT_TRUE(point_in_polygon(medial_pole(ax).point, crescent));
  EXPECT_THROW(medial_tip_centre(ax, 0.0), InvalidInputError);
  EXPECT_THROW(medial_tip_centre({}), InvalidInputError);
}

TEST(PointSet, ApexOfCrescentAndOutflowPhantoms) {
  // Issue 3: the extrapolated apex within 3 mm of the true apex, here for
  // the crescent and the RV with outflow tract at two sizes (the slices fall
  // differently toward the apex). Measured 0.38-0.69 mm; 2.5-6.5 mm when
  // the apex stood over the medial pole, the middle of the crescent's arc.
  // The cut reaches it: the dome's axis is constrained inside.
  for (const char* family : {"crescent-rv", "rv-outflow"})
    for (double edv : {0.0, 150.0}) {
      phantoms::PhantomSpec spec;
      spec.family = family;
      spec.motion.frames = 1;
      const auto series = phantoms::generate_series(spec, phantoms::Subject{"s", 'F', 30, 1.6, 900, edv, 0.4 * edv});
      const auto shape = series.truth.frame_shape(0);
      const auto sets = frame_point_sets(series.contours, 0);
      ASSERT_TRUE(sets.at(0).has_apex);
      EXPECT_LT((sets[0].apex - shape->apex()).norm(), 3.0) << family << " " << edv;
      const auto cut = graph_cut_surface(sets[0], GraphCutParams{});
      double nearest = 1e300;
      for (const auto& v : cut.surface.vertices) nearest = std::min(nearest, (v - shape->apex()).norm());
      // The constraint ends at apex_axis_end_fraction of the foot-apex
      // segment; beyond it the energy may round the tip off. So the cut
      // comes within 1 mm of the true apex (measured 0.38-0.69 mm with the
      // constraint to 95 %) plus that unconstrained stretch (measured
      // 1.58 mm for the outflow phantom at its own size, against a bound of
      // 1 + 0.15 x the segment's length).
      const double unconstrained = (1 - GraphCutParams{}.apex_axis_end_fraction) * (sets[0].apex - sets[0].apex_foot).norm();
      EXPECT_LT(nearest, 1.0 + unconstrained) << family << " " << edv << ", unconstrained end " << unconstrained << " mm";
      GraphCutParams off;
      off.apex_axis_inside = false;
      if (std::string(family) == "rv-outflow" && edv == 0) {
        // Without the axis constraint the area term cut this dome 4 mm short.
        const auto short_cut = graph_cut_surface(sets[0], off);
        double n2 = 1e300;
        for (const auto& v : short_cut.surface.vertices) n2 = std::min(n2, (v - shape->apex()).norm());
        EXPECT_GT(n2, 3.0);
      }
    }
}

TEST(Reconstruction, PhantomVolumesSurfacesAndValidity) {
  // Targets of issue 4 that hold today (8 mm slices, 1.46 mm pixels, exact
  // contours): ellipsoid within 1 %, truncated ellipsoid and crescent within
  // 2 %; every vertex within 4 mm (half the slice spacing) of the true
  // surface and mean distance <= 1 mm; every mesh closed, manifold, outward,
  // self-intersection free.
  struct Case {
    const char* family;
    double max_error_percent;
  };
  for (const Case c : {Case{"ellipsoid", 1.0}, Case{"truncated-ellipsoid", 2.0}, Case{"crescent-rv", 2.0}}) {
    const auto series = test_support::exact_series(c.family);
    const auto shape = series.truth.frame_shape(0);
    const auto r = reconstruct_frame(series.contours, 0);
    EXPECT_TRUE(r.validity.valid()) << c.family << ": " << r.validity.summary();
    const double truth = series.truth.frames[0].volume_ml;
    EXPECT_LT(std::abs(100 * (r.volume_ml - truth) / truth), c.max_error_percent) << c.family << " " << r.volume_ml;
    double worst = 0, sum = 0;
    for (const auto& v : r.mesh.vertices) {
      const double d = std::abs(shape->closest_surface_point(v).signed_distance_mm);
      worst = std::max(worst, d);
      sum += d;
    }
    EXPECT_LT(worst, 4.0) << c.family;
    EXPECT_LT(sum / r.mesh.vertices.size(), 1.0) << c.family;
    EXPECT_GT(r.disc_volume_ml, 0);
  }
}

TEST(Reconstruction, BackendsGiveTheSameLabellingProblem) {
  const auto series = test_support::exact_series("ellipsoid");
  ReconParams p;
  const auto a = reconstruct_frame(series.contours, 0, p);
  p.cut.backend = DelaunayBackend::Cgal;
  const auto b = reconstruct_frame(series.contours, 0, p);
  // Same points, same Delaunay (up to co-spherical ties): volumes agree closely.
  EXPECT_NEAR(a.groups[0].volume_cut_ml, b.groups[0].volume_cut_ml, 0.002 * a.groups[0].volume_cut_ml);
}

// The flow is the energy of the cut: on the ellipsoid, where no repair or
// fill changes the labels (checked), the surface is the cut, and
// sum over its facets of (d + alpha) * area, with d the distance from the
// facet's centroid to the nearest dense point (brute force here), equals
// the maximum flow. Tolerance 1e-9 relative (about 1e-5 mm^3 here): the
// flow is a sum of augmentations in doubles, this a sum over facets, each
// exact to about 1e-16 relative per term. A cut that left out a crossed
// edge, or weighed a facet otherwise, would miss by whole facets (more
// than 1e-3 mm^3).
TEST(GraphCut, FlowIsTheEnergyOfTheCutSurface) {
  const auto series = test_support::exact_series("ellipsoid");
  const auto sets = frame_point_sets(series.contours, 0);
  ASSERT_EQ(sets.size(), 1u);
  const GraphCutParams params;
  const GraphCutResult r = graph_cut_surface(sets[0], params);
  ASSERT_EQ(r.repaired_tets, 0);
  ASSERT_EQ(r.tunnel_tets, 0);
  ASSERT_EQ(r.handle_cut_tets, 0);
  double energy = 0;
  for (const auto& t : r.surface.triangles) {
    const Vector3d& a = r.surface.vertices[static_cast<std::size_t>(t[0])];
    const Vector3d& b = r.surface.vertices[static_cast<std::size_t>(t[1])];
    const Vector3d& c = r.surface.vertices[static_cast<std::size_t>(t[2])];
    const Vector3d centroid = (a + b + c) / 3.0;
    double d2 = std::numeric_limits<double>::infinity();
    for (const auto& q : sets[0].points) d2 = std::min(d2, (q - centroid).squaredNorm());
    energy += (std::sqrt(d2) + params.alpha_mm) * 0.5 * (b - a).cross(c - a).norm();
  }
  EXPECT_GT(energy, 1000.0);
  EXPECT_NEAR(r.flow, energy, 1e-9 * energy);
  // Edges between two tets held to one terminal (most of the padded box)
  // are left out of the graph: fewer edges than tets, against about two
  // interior facets per tet.
  EXPECT_LT(r.graph_edges, r.tetrahedra);
  EXPECT_GT(r.graph_edges, static_cast<int>(r.surface.triangles.size()));
}

// TetGen keeps global state per call (among it its predicates' static
// filter bounds, set from the call's bounding box): two calls at once on
// point sets of different extent gave other tetrahedra than either alone,
// or aborted on an assertion inside TetGen. rvbench recon --jobs and study
// runs tetrahedralise frames concurrently; both backends must give each
// call's own result. (Without the serialisation, 5 rounds here differed or
// aborted every time on this machine; a race cannot be forced, so this test
// can only fail when the calls are unsafe, never pass a safe build by luck.)
TEST(Reconstruction, ConcurrentDelaunayCallsGiveTheirOwnResult) {
  const auto series = test_support::exact_series("crescent-rv");
  const auto big = frame_point_sets(series.contours, 0).at(0).points;
  std::vector<Eigen::Vector3d> small;
  for (const auto& x : big) small.push_back(0.05 * x + Eigen::Vector3d(3, -2, 1));
  for (DelaunayBackend backend : {DelaunayBackend::TetGen, DelaunayBackend::Cgal}) {
    SCOPED_TRACE(to_string(backend));
    const TetMesh ref_big = delaunay_tetrahedralize(big, backend), ref_small = delaunay_tetrahedralize(small, backend);
    int differ_big = 0, differ_small = 0;
    for (int round = 0; round < 5; ++round) {
      TetMesh a, b;
      std::thread other([&] {
        for (int k = 0; k < 2; ++k) b = delaunay_tetrahedralize(small, backend);
      });
      a = delaunay_tetrahedralize(big, backend);
      other.join();
      differ_big += a.tets != ref_big.tets || a.neighbors != ref_big.neighbors;
      differ_small += b.tets != ref_small.tets || b.neighbors != ref_small.neighbors;
    }
    EXPECT_EQ(differ_big, 0);
    EXPECT_EQ(differ_small, 0);
  }
}

TEST(RealData, EveryFrameOfBothBivmeCasesLoads) {
  for (const auto* name : {"bivme-patient1-dense", "bivme-patient1-sparse"}) {
    const auto set = read_contours(std::string(RVBENCH_SHARED_DATA) + "/" + name);
    EXPECT_EQ(set.frames.size(), 25u) << name;
    for (const auto& f : set.frames) EXPECT_GE(frame_point_sets(set, f.index).size(), 1u) << name << " frame " << f.index;
  }
  const auto dense = read_contours(std::string(RVBENCH_SHARED_DATA) + "/bivme-patient1-dense");
  int rv = 0;
  for (const auto& s : dense.frame(0).slices)
    if (s.view == "SAX")
      for (const auto& c : s.contours) rv += c.structure == "RV";
  EXPECT_TRUE(rv == 13 || rv == 14) << rv;
  // Slices 18 and 19 are coplanar (one kept), slice 4 is off the stack.
  EXPECT_NE(dense.metadata.at("reader_notes").find("coplanar"), std::string::npos);
  EXPECT_NE(dense.metadata.at("reader_notes").find("slice 4"), std::string::npos);
  // Frame 6 holds 6 slices where its neighbours hold about 13: flagged, so
  // ED/ES detection skips it.
  const auto lacking = incomplete_frames(dense);
  EXPECT_NE(std::find(lacking.begin(), lacking.end(), 6), lacking.end());
  EXPECT_EQ(std::find(lacking.begin(), lacking.end(), 0), lacking.end());
  // The data notes: a short-axis disc summation (area x 8 mm) gives about
  // 250 mL at frame 0; our contour areas reproduce it within 2 %.
  const auto ds = disc_summation_volume(dense.frame(0));
  EXPECT_NEAR(ds.slice_spacing_mm, 8.0, 0.5);
  EXPECT_NEAR(ds.volume_ml, 250.0, 5.0);
}

TEST(DiscSummation, ShorteningAtEndSystoleIsNotAnIncompleteFrame) {
  // The phantom-accuracy study's 5 mm ellipsoid (150 / 60 mL, 10 frames):
  // at end-systole (frame 4) the apical slice loses its contour while
  // frames 3 and 5 keep it. That is motion, so the frame stays in ED/ES
  // detection (it used to be skipped, and ESV came out equal to EDV).
  const auto series = accuracy_case("ellipsoid", 5);
  auto count = [&](int f) {
    int n = 0;
    for (const auto& sl : series.contours.frame(f).slices) n += !sl.contours.empty();
    return n;
  };
  const int es = series.truth.es_frame;
  ASSERT_LT(count(es), std::min(count(es - 1), count(es + 1)));
  EXPECT_TRUE(incomplete_frames(series.contours).empty());
  // An observer who leaves out an interior slice, or two at one end, still
  // makes the frame incomplete.
  auto gap = series.contours;
  auto& slices = gap.frames[2].slices;
  slices[slices.size() / 2].contours.clear();
  auto ends = series.contours;
  auto& e = ends.frames[7].slices;
  std::size_t cleared = 0;
  for (auto it = e.rbegin(); it != e.rend() && cleared < 2; ++it)
    if (!it->contours.empty()) {
      it->contours.clear();
      ++cleared;
    }
  EXPECT_EQ(incomplete_frames(gap), std::vector<int>{2});
  EXPECT_EQ(incomplete_frames(ends), std::vector<int>{7});
}

namespace {
// Issue 4: every frame of a real case reconstructs to a valid mesh, and its
// volume agrees with disc summation on the same contours within 6 %
// (measured: dense -4.4 to +2.9 %, sparse -3.3 to +0.1 %; the two methods
// differ at the base and apex, where the slab convention and the dome
// extrapolation part ways).
// Where remeshing folded, the faces kept out of its main pass are refined on
// their own except near refined faces that folded too: on the dense case
// 201 of 844 kept faces stay cut facets (2026-12-14); before, a fold among
// the refined faces left all of a frame's kept faces unrefined (792).
struct KeptFaces {
  int kept = 0, unrefined = 0;
};
KeptFaces every_frame_reconstructs(const char* name) {
  KeptFaces k;
  const auto set = read_contours(std::string(RVBENCH_SHARED_DATA) + "/" + name);
  EXPECT_EQ(set.frames.size(), 25u);
  for (const auto& frame : set.frames) {
    const auto r = reconstruct_frame(set, frame.index);
    EXPECT_TRUE(r.validity.valid()) << name << " frame " << frame.index << ": " << r.validity.summary();
    EXPECT_NEAR(r.volume_ml, r.disc_volume_ml, 0.06 * r.disc_volume_ml) << name << " frame " << frame.index;
    // Every measured contour point has a mesh vertex within 5 mm (2.5
    // target edges; the worst found otherwise is 3.1 mm, dense frame 10),
    // or the frame warns that its slice's contour was left out: dense
    // frame 9's apical contour (slice-7, 27 mm from the next one's centre)
    // lay 15-19 mm from the surface without a word until 2026-12-20.
    {
      std::unordered_map<long long, std::vector<Eigen::Vector3d>> grid;
      auto key = [](const Eigen::Vector3d& x, int di, int dj, int dk) {
        return ((static_cast<long long>(std::floor(x.x() / 5.0)) + di) * 73856093LL) ^
               ((static_cast<long long>(std::floor(x.y() / 5.0)) + dj) * 19349663LL) ^
               ((static_cast<long long>(std::floor(x.z() / 5.0)) + dk) * 83492791LL);
      };
      for (const auto& v : r.mesh.vertices) grid[key(v, 0, 0, 0)].push_back(v);
      for (const auto& ps : frame_point_sets(set, frame.index))
        for (std::size_t i = 0; i < ps.points.size(); ++i) {
          if (ps.kinds[i] != PointKind::Measured) continue;
          const Eigen::Vector3d& x = ps.points[i];
          bool near = false;
          for (int di = -1; di <= 1 && !near; ++di)
            for (int dj = -1; dj <= 1 && !near; ++dj)
              for (int dk = -1; dk <= 1 && !near; ++dk) {
                auto it = grid.find(key(x, di, dj, dk));
                if (it == grid.end()) continue;
                for (const auto& v : it->second) near = near || (v - x).norm() <= 5.0;
              }
          if (near) continue;
          char at[32];
          std::snprintf(at, sizeof at, "at %.1f mm", ps.planes[static_cast<std::size_t>(ps.plane_of_point[i])].position_mm);
          bool warned = false;
          for (const auto& w : r.warnings)
            warned = warned || (w.find("is not connected") != std::string::npos && w.find(at) != std::string::npos);
          EXPECT_TRUE(warned) << name << " frame " << frame.index << ": measured point " << i << " (plane " << at
                              << ") is more than 5 mm from the surface and no warning names its slice";
          if (!warned) break;
        }
    }
    for (const auto& g : r.groups) {
      EXPECT_LE(g.remesh_unrefined_kept_faces, g.remesh_kept_faces);
      if (!g.remesh_refined_kept) {
        EXPECT_EQ(g.remesh_unrefined_kept_faces, g.remesh_kept_faces);
      }
      k.kept += g.remesh_kept_faces;
      k.unrefined += g.remesh_unrefined_kept_faces;
    }
  }
  return k;
}
}  // namespace

TEST(RealData, EveryDenseFrameReconstructsToAValidMesh) {
  const KeptFaces k = every_frame_reconstructs("bivme-patient1-dense");
  EXPECT_GT(k.kept, 0);  // the dense case folds in a few frames
  EXPECT_LT(k.unrefined, k.kept / 2);
}
TEST(RealData, EverySparseFrameReconstructsToAValidMesh) { every_frame_reconstructs("bivme-patient1-sparse"); }

TEST(RealData, RvContoursStoredInPiecesAreJoined) {
  // Frame 24, slice 15 of the dense case: the free wall is stored in three
  // pieces (jumps of 84 and 45 mm). Joined by nearest ends the contour is
  // simple with the area of its neighbours; restarting after the largest
  // jump only left a chord that collapsed it to ~0 mm^2 and cut the stack
  // in two (119 mL against 212 mL by disc summation).
  const auto dense = read_contours(std::string(RVBENCH_SHARED_DATA) + "/bivme-patient1-dense");
  EXPECT_NE(dense.metadata.at("reader_notes").find("more than two pieces"), std::string::npos);
  const auto& frame = dense.frame(24);
  const auto stack = build_stack(frame, StructureGroup{"RV", {"RV"}}, dense.source);
  for (const auto& layer : stack.layers)
    for (const auto& c : layer.contours) EXPECT_GT(std::abs(signed_area(c)), 300.0) << "layer at " << layer.position_mm;
  for (const auto& w : stack.warnings) EXPECT_EQ(w.find("slice-15'"), std::string::npos) << w;
}

namespace {
ContourSet square_stack(int slices, double tilt = 0) {
  ContourSet set;
  set.source = "test";
  Frame f;
  for (int k = 0; k < slices; ++k) {
    Slice s;
    s.id = std::string(1, 's').append(std::to_string(k));  // not "s" + ...: g++ 12's -Wrestrict false positive
    s.geometry.image_position_patient = {0, 0, 8.0 * k};
    if (k == 1 && tilt != 0) {
      s.geometry.column_direction = Vector3d(0, std::cos(tilt), std::sin(tilt));
    }
    s.contours.push_back({"RV", {{10, 10}, {40, 10}, {40, 40}, {10, 40}}});
    f.slices.push_back(s);
  }
  set.frames.push_back(f);
  return set;
}
}  // namespace

TEST(Pipeline, AContourLeftOutOfTheSurfaceIsNamed) {
  // Four 30 px squares and, on a fifth slice, a small square far to the
  // side (no overlap, beyond proximity matching): a branch end of its own.
  // The surface keeps one component, so that contour's part is dropped, and
  // the frame must say so, naming the slice.
  auto set = square_stack(4);
  Slice far;
  far.id = "far";
  far.geometry.image_position_patient = {0, 0, 32.0};
  far.contours.push_back({"RV", {{110, 110}, {120, 110}, {120, 120}, {110, 120}}});
  set.frames[0].slices.push_back(far);
  const auto r = reconstruct_frame(set, 0);
  ASSERT_TRUE(r.validity.valid());
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_GT(r.groups[0].dropped_inside_ml, 0.0);
  int named = 0;
  for (const auto& w : r.warnings)
    named += w.find("slice 'far'") != std::string::npos && w.find("is not connected") != std::string::npos;
  EXPECT_EQ(named, 1) << r.groups[0].dropped_inside_ml << " mL; " << (r.warnings.empty() ? "" : r.warnings[0]);
  // The four squares alone drop nothing and warn of nothing.
  const auto clean = reconstruct_frame(square_stack(4), 0);
  EXPECT_EQ(clean.groups.at(0).dropped_inside_ml, 0.0);
  for (const auto& w : clean.warnings) EXPECT_EQ(w.find("is not connected"), std::string::npos) << w;
}

TEST(BadInput, ClearErrors) {
  auto one = square_stack(1);
  EXPECT_THROW(reconstruct_frame(one, 0), InvalidInputError);
  auto tilted = square_stack(3, 0.3);
  try {
    reconstruct_frame(tilted, 0);
    ADD_FAILURE() << "non-parallel slices accepted";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("not parallel"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("slice 's1'"), std::string::npos) << e.what();
  }
  auto bowtie = square_stack(3);
  bowtie.frames[0].slices[1].contours[0].points_px = {{10, 10}, {40, 40}, {40, 10}, {10, 40}};
  ReconParams strict;
  strict.stack.repair_self_intersections = false;
  try {
    reconstruct_frame(bowtie, 0, strict);
    ADD_FAILURE() << "self-intersecting contour accepted";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("intersects itself"), std::string::npos) << e.what();
  }
  auto overlapping = square_stack(3);
  overlapping.frames[0].slices[1].contours.push_back({"RV", {{20, 20}, {50, 20}, {50, 50}, {20, 50}}});
  EXPECT_THROW(reconstruct_frame(overlapping, 0), InvalidInputError);
  auto collinear = square_stack(3);
  collinear.frames[0].slices[1].contours[0].points_px = {{10, 10}, {20, 20}, {30, 30}};
  EXPECT_THROW(reconstruct_frame(collinear, 0), InvalidInputError);
  auto empty = square_stack(3);
  for (auto& s : empty.frames[0].slices) s.contours[0].structure = "LV";
  EXPECT_THROW(reconstruct_frame(empty, 0), InvalidInputError);
}

TEST(BadInput, FarFromTheOriginStillReconstructs) {
  auto far = square_stack(4);
  for (auto& s : far.frames[0].slices) s.geometry.image_position_patient += Vector3d(1e5, -1e5, 1e5);
  const auto r = reconstruct_frame(far, 0);
  EXPECT_TRUE(r.validity.valid());
  EXPECT_GT(r.volume_ml, 0);
}

TEST(BadInput, ApexAxisAndSpikeParametersRoundTripAndAreChecked) {
  ReconParams p;
  p.cut.apex_axis_end_fraction = 0.7;
  p.low_angle.spike_angle_sum_deg = 90;
  p.low_angle.max_spike_volume_mm3 = 0.3;
  const ReconParams q = recon_params_from_json(to_json(p), "test");
  EXPECT_EQ(q.cut.apex_axis_end_fraction, 0.7);
  EXPECT_EQ(q.low_angle.spike_angle_sum_deg, 90);
  EXPECT_EQ(q.low_angle.max_spike_volume_mm3, 0.3);
  auto stack = square_stack(3);
  for (double bad : {0.0, 0.05, 1.5}) {
    ReconParams r;
    r.cut.apex_axis_end_fraction = bad;
    EXPECT_THROW(reconstruct_frame(stack, 0, r), InvalidInputError) << bad;
  }
}
