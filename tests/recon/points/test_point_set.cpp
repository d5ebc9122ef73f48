// The dense point set (recon/src/points/point_set.h) against the phantoms' exact surfaces.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <thread>
#include <unordered_map>

#include "cut/delaunay.h"
#include "cut/graph_cut.h"
#include "frame_stages.h"
#include "mesh_checks.h"
#include "metrics/validity.h"
#include "metrics/volume.h"
#include "phantom_series.h"
#include "phantoms/phantom.h"
#include "points/cut_planes.h"
#include "points/medial_axis.h"
#include "recon/baselines/disc_summation.h"
#include "recon/contours/contour_io.h"
#include "recon/reconstruct.h"
#include "rvbench/errors.h"
#include "rvbench/polygon.h"
#include "stack/stack.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector2d;
using Eigen::Vector3d;
using test_support::accuracy_case;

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
      worst[k] = std::max(worst[k],
                          std::abs(shape->closest_surface_point(ps.points[i]).signed_distance_mm));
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
  // from the basal chords removes it (the next test, recon/src/points/cut_planes.h).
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
    worst[k] = std::max(
        worst[k], std::abs(shape->closest_surface_point(sets[0].points[i]).signed_distance_mm));
  }
  EXPECT_GT(interpolated, 5000);
  EXPECT_LT(worst[0], 0.05 + shape->distance_bound_mm());
  EXPECT_LT(worst[1], 1.0);
}

TEST(PointSet, CrescentUnderItsTiltedValvePlaneInterpolatesWithinOneMillimetre) {
  // Issue 3's 1 mm on the crescent with its default 15 deg valve plane, over
  // a beating cycle (10 frames): the plane is found from the chords of the
  // basal contours and the gaps it crosses are interpolated across it
  // (recon/src/points/cut_planes.h). Measured: worst 0.72-0.85 mm per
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
      worst_off = std::max(
          worst_off, std::abs(shape->closest_surface_point(sets[0].points[i]).signed_distance_mm));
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
        worst = std::max(
            worst, std::abs(shape->closest_surface_point(sets[0].points[i]).signed_distance_mm));
    return worst;
  };
  std::vector<CutPlane> planes;
  const ReconParams defaults;
  const double with = worst_interpolated(defaults, &planes);  // on by default
  const Vector3d body(0, -std::sin(15 * std::numbers::pi / 180),
                      std::cos(15 * std::numbers::pi / 180));
  int partial = 0;
  for (const auto& cp : planes)
    partial += cp.partial && cp.normal.dot(body) > std::cos(0.01 * std::numbers::pi / 180);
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
  // apical side inside, only the tract on a layer of the other); a rule
  // that wants a partial chord misses it in 6 of the 10 frames, whose gaps
  // then go along the correspondence, up to 9.17 mm off the true surface.
  // Measured: found in 8 frames (not 3 and 7, where only one layer meets
  // the plane along 8 mm or more); their worst interpolated points 2.79-4.47
  // mm, against 3.86-9.17 mm in frames 1, 2, 5 and 8 before (issue 3's 1 mm
  // is not met on this phantom; README, "Known gaps").
  const auto series = test_support::exact_series("rv-outflow", 10);
  const Vector3d body(0, -std::sin(15 * std::numbers::pi / 180),
                      std::cos(15 * std::numbers::pi / 180));
  int found = 0;
  for (int frame = 0; frame < 10; ++frame) {
    const auto sets = frame_point_sets(series.contours, frame);
    ASSERT_EQ(sets.size(), 1u);
    bool body_plane = false;
    for (const auto& cp : sets[0].cut_planes)
      body_plane = body_plane ||
                   (cp.partial && cp.normal.dot(body) > std::cos(1.0 * std::numbers::pi / 180));
    found += body_plane;
    if (frame == 3 || frame == 7) continue;
    EXPECT_TRUE(body_plane) << "frame " << frame;
    if (frame != 1 && frame != 5)
      continue;  // two of the four frames it gained (distances take a while)
    const auto shape = series.truth.frame_shape(frame);
    double worst = 0;
    for (std::size_t i = 0; i < sets[0].points.size(); ++i)
      if (sets[0].kinds[i] == PointKind::Interpolated)
        worst = std::max(
            worst, std::abs(shape->closest_surface_point(sets[0].points[i]).signed_distance_mm));
    EXPECT_LT(worst, frame == 1 ? 3.0 : 3.5)
        << "frame " << frame << " (measured 2.79 and 3.13 mm; 4.40 and 9.17 without the plane)";
  }
  EXPECT_GE(found, 8);
}

TEST(PointSet, OutflowTractJunctionRemeshesWithoutLowAngles) {
  // phantom-accuracy's outflow case at 8 mm, ED (150 mL): with partial
  // planes the cut has a thin blade of tets where the tube's lower end
  // leaves the body, and remeshing folded there even at half the target;
  // its faces stayed cut facets and 7 triangles below 10 deg survived the
  // clean-up. Refined at a quarter of the target, none do.
  const auto series = accuracy_case("rv-outflow", 8);
  const auto r = reconstruct_frame(series.contours, 0);
  ASSERT_TRUE(test_support::is_closed_sphere(r.mesh)) << r.validity.summary();
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_GT(r.groups[0].remesh.kept_faces, 0);            // the fold is still met ...
  EXPECT_EQ(r.groups[0].remesh.unrefined_kept_faces, 0);  // ... and remeshed finer
  EXPECT_EQ(r.groups[0].low_angle.below_after, 0);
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
      const auto series = phantoms::generate_series(
          spec, phantoms::Subject{"s", 'F', 30, 1.6, 900, edv, 0.4 * edv});
      const auto shape = series.truth.frame_shape(0);
      const auto sets = frame_point_sets(series.contours, 0);
      ASSERT_TRUE(sets.at(0).has_apex);
      EXPECT_LT((sets[0].apex - shape->apex()).norm(), 3.0) << family << " " << edv;
      const auto cut = graph_cut_surface(sets[0], GraphCutParams{});
      double nearest = 1e300;
      for (const auto& v : cut.surface.vertices)
        nearest = std::min(nearest, (v - shape->apex()).norm());
      // The constraint ends at apex_axis_end_fraction of the foot-apex
      // segment; beyond it the energy may round the tip off. So the cut
      // comes within 1 mm of the true apex (measured 0.38-0.69 mm with the
      // constraint to 95 %) plus that unconstrained stretch (measured
      // 1.58 mm for the outflow phantom at its own size, against a bound of
      // 1 + 0.15 x the segment's length).
      const double unconstrained =
          (1 - GraphCutParams{}.apex_axis_end_fraction) * (sets[0].apex - sets[0].apex_foot).norm();
      EXPECT_LT(nearest, 1.0 + unconstrained)
          << family << " " << edv << ", unconstrained end " << unconstrained << " mm";
      GraphCutParams off;  // nothing holds the dome: neither its axis nor its tets
      off.apex_axis_inside = false;
      off.dome_inside = false;
      if (std::string(family) == "rv-outflow" && edv == 0) {
        // Without the axis constraint the area term cut this dome 4 mm short.
        const auto short_cut = graph_cut_surface(sets[0], off);
        double n2 = 1e300;
        for (const auto& v : short_cut.surface.vertices)
          n2 = std::min(n2, (v - shape->apex()).norm());
        EXPECT_GT(n2, 3.0);
      }
    }
}

TEST(PointSet, EndDomeDepthIsTheParaboloidOverTheMedialAxis) {
  // A circle of radius 10 mm, dome 6 mm high: over the centre (r = 1) the
  // dome stands 6 mm, at 5 mm from the rim (r = 0.5) 6 * 0.5 * 1.5 = 4.5 mm.
  EndDome dome;
  for (int i = 0; i < 360; ++i) {
    const double a = 2 * std::numbers::pi * i / 360;
    dome.contour.emplace_back(10 * std::cos(a), 10 * std::sin(a));
  }
  dome.height_mm = 6;
  dome.depth_mm = 10;
  // The polygon's rim lies within 10 * (1 - cos(0.5 deg)) = 4e-4 mm of the circle.
  EXPECT_NEAR(dome.depth_below({0, 0}, 2.0), 4.0, 1e-3);
  EXPECT_NEAR(dome.depth_below({5, 0}, 1.5), 3.0, 1e-3);
  EXPECT_LT(dome.depth_below({5, 0}, 5.0), 0);     // above the dome there
  EXPECT_EQ(dome.depth_below({11, 0}, 0.5), 0.0);  // beside the contour
  EXPECT_EQ(dome.depth_below({0, 0}, -1.0), 0.0);  // below its plane
  // Leaning by (2, 0) mm: at half height the dome's section is centred on (1, 0).
  dome.lean = {2, 0};
  EXPECT_NEAR(dome.depth_below({1, 0}, 3.0), 3.0, 1e-3);
}

TEST(PointSet, TheCutKeepsTheApicalDomeHeldInside) {
  // The outflow phantom at 8 mm: its apex lies 6.9 mm beyond the apical
  // slice, the dome's height from the sections' area trend likewise. Left
  // free (the preset "paper") the area term cuts the dome down to a cone
  // around its axis: the cut surface held 22 of the dome's 114 points and
  // 1.35 mL less than the truth (115.65 mL). With the dome's tets held
  // inside (cut.dome_inside, the default) the cut keeps the dome: measured
  // 0.66 mL more in the cut (recon/docs/decisions/end-domes.md). The test
  // asks for half of that, and for a cut still short of the truth (the
  // dome is inscribed: its points lie on the truth's surface).
  phantoms::PhantomSpec spec;
  spec.family = "rv-outflow";
  spec.motion.frames = 1;
  spec.acquisition.slice_thickness_mm = 8;
  const auto series = phantoms::generate_series(spec, phantoms::Subject{});
  const auto sets = frame_point_sets(series.contours, 0);
  ASSERT_EQ(sets.size(), 1u);
  ASSERT_FALSE(sets[0].domes.empty());
  GraphCutParams free_dome;
  free_dome.dome_inside = false;
  const double held = mesh_volume_ml(graph_cut_surface(sets[0], GraphCutParams{}).surface);
  const double free = mesh_volume_ml(graph_cut_surface(sets[0], free_dome).surface);
  const double truth = series.truth.frames[0].volume_ml;
  RecordProperty("held_ml", std::to_string(held));
  RecordProperty("free_ml", std::to_string(free));
  EXPECT_GT(held - free, 0.33) << held << " vs " << free << " mL, truth " << truth;
  EXPECT_LT(held, truth);
}
