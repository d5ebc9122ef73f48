// Long-axis contours as oblique constraint sections
// (recon/src/stack/long_axis_sections.h) and the reconstruction that uses them.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "../phantom_series.h"
#include "frame_stages.h"
#include "mesh_checks.h"
#include "metrics/distance.h"
#include "recon/params.h"
#include "recon/reconstruct.h"
#include "rvbench/errors.h"
#include "rvbench/image_geometry.h"
#include "stack/stack.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

const StructureGroup kRv{"RV", {"RV"}};

StackParams with_long_axis() {
  StackParams p;
  p.long_axis = true;
  return p;
}

// A slice through `origin` spanned by X and Y (1 mm pixels) with one
// contour of `structure` through the patient points `pts`.
Slice slice_of(const std::string& id, const std::string& view, const Vector3d& origin,
               const Vector3d& x, const Vector3d& y, const std::vector<Vector3d>& pts,
               bool closed = true) {
  Slice s;
  s.id = id;
  s.view = slice_view_from_string(view);
  s.geometry.image_position_patient = origin;
  s.geometry.row_direction = x;
  s.geometry.column_direction = y;
  Contour c;
  c.structure = "RV";
  c.closed = closed;
  for (const auto& p : pts) c.points_px.push_back(patient_to_pixel(s.geometry, p));
  s.contours.push_back(c);
  return s;
}

// Circles of radius 20 mm at z = 0, 10, 20 (short axis, normal +z) and a
// long-axis slice in the plane y = 0 holding an open U from (-20, 0, 25)
// down to z = -10 and up to (20, 0, 25): the valve side (z = 25) not drawn.
Frame u_frame() {
  Frame f;
  for (int k = 0; k < 3; ++k) {
    std::vector<Vector3d> circle;
    for (int i = 0; i < 72; ++i) {
      const double a = 2 * std::numbers::pi * i / 72;
      circle.emplace_back(20 * std::cos(a), 20 * std::sin(a), 10.0 * k);
    }
    f.slices.push_back(slice_of("sa-" + std::to_string(k), "SAX", Vector3d(-50, -50, 10.0 * k),
                                Vector3d(1, 0, 0), Vector3d(0, 1, 0), circle));
  }
  std::vector<Vector3d> u;
  for (int i = 0; i <= 60; ++i) {  // half an ellipse, semi-axes 20 (x) and 35 (z)
    const double a = std::numbers::pi * i / 60;
    u.emplace_back(-20 * std::cos(a), 0, 25 - 35 * std::sin(a));
  }
  f.slices.push_back(slice_of("lax-u", "LAX", Vector3d(-50, 0, 60), Vector3d(1, 0, 0),
                              Vector3d(0, 0, -1), u, /*closed=*/false));
  return f;
}

}  // namespace

TEST(LongAxisSections, OpenPolylineIsClosedByItsChord) {
  const Frame f = u_frame();
  const ContourStack stack = build_stack(f, kRv, "u", with_long_axis());
  ASSERT_EQ(stack.layers.size(), 3u);
  ASSERT_EQ(stack.long_axis.size(), 1u);
  const LongAxisSection& sec = stack.long_axis[0];
  EXPECT_EQ(sec.slice_id, "lax-u");
  ASSERT_EQ(sec.regions.size(), 1u);
  // Every point on its plane (y = 0), to rounding.
  for (const auto& p : sec.drawn_points) EXPECT_NEAR(p.y(), 0, 1e-9);
  // The chord points lie on the valve line z = 25 strictly between the ends,
  // about 1.5 mm apart (StackParams::resample_spacing_mm): 40 mm / 1.5 -> 27
  // steps, 26 inner points.
  ASSERT_EQ(sec.chord_points.size(), 26u);
  for (const auto& p : sec.chord_points) {
    EXPECT_NEAR(p.z(), 25, 1e-9);
    EXPECT_LT(std::abs(p.x()), 20);
  }
  // The region: inside the U below the chord, outside above it or beside.
  auto inside = [&](const Vector3d& p) {
    return point_in_polygon(sec.in_plane(p), sec.regions[0]);
  };
  EXPECT_TRUE(inside(Vector3d(0, 0, 24)));
  EXPECT_TRUE(inside(Vector3d(0, 0, -9)));
  EXPECT_FALSE(inside(Vector3d(0, 0, 26)));
  EXPECT_FALSE(inside(Vector3d(21, 0, 10)));
}

TEST(LongAxisSections, OnByDefaultNothingWithoutShortAxisContours) {
  const Frame f = u_frame();
  EXPECT_EQ(build_stack(f, kRv, "u").long_axis.size(), 1u);
  StackParams off;
  off.long_axis = false;
  EXPECT_TRUE(build_stack(f, kRv, "u", off).long_axis.empty());
  Frame lax_only;
  lax_only.slices.push_back(f.slices.back());
  const ContourStack s = build_stack(lax_only, kRv, "u", with_long_axis());
  EXPECT_TRUE(s.layers.empty());
  EXPECT_TRUE(s.long_axis.empty());
}

TEST(LongAxisSections, ParallelAndFarSlicesAreNamedAndLeftOut) {
  Frame f = u_frame();
  Slice parallel = f.slices[1];
  parallel.id = "lax-parallel";
  parallel.view = SliceView::LongAxis;
  parallel.geometry.image_position_patient.z() += 5;
  Slice far = f.slices.back();
  far.id = "lax-far";
  far.geometry.image_position_patient.x() += 300;
  f.slices.push_back(parallel);
  f.slices.push_back(far);
  const ContourStack stack = build_stack(f, kRv, "u.json", with_long_axis());
  ASSERT_EQ(stack.long_axis.size(), 1u);
  EXPECT_EQ(stack.long_axis[0].slice_id, "lax-u");
  bool named_parallel = false, named_far = false;
  for (const auto& w : stack.warnings) {
    named_parallel = named_parallel || (w.find("'u.json': frame 0, slice 'lax-parallel'") == 0 &&
                                        w.find("short-axis planes") != std::string::npos);
    named_far = named_far || (w.find("'u.json': frame 0, slice 'lax-far'") == 0 &&
                              w.find("come no nearer than") != std::string::npos);
  }
  EXPECT_TRUE(named_parallel);
  EXPECT_TRUE(named_far);
}

TEST(LongAxisSections, FewerThanThreePointsIsAnErrorNamingTheSlice) {
  Frame f = u_frame();
  f.slices.back().contours[0].points_px.resize(2);
  try {
    build_stack(f, kRv, "u.json", with_long_axis());
    FAIL() << "no error";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("slice 'lax-u', contour 0 (RV): fewer than 3"),
              std::string::npos)
        << e.what();
  }
}

TEST(LongAxisReconstruction, ThreePlanesBringTheSurfaceCloserOnTheCrescent) {
  // The crescent at 12 mm slices, exact contours, three long-axis planes.
  // Surface distance to the exact surface as the studies measure it (area
  // samples of the mesh and points of the truth, both ways). Measured:
  // mean 0.214 mm, volume -1.98 % from the short-axis contours alone;
  // 0.193 mm, -0.59 % with the long-axis ones. The test asks for 5 % less in
  // mean distance, a tenth less in Hausdorff distance and no larger volume
  // error. Both with the paper's parameters: with the apical dome held
  // inside (the default) the short axis alone comes to 0.182 mm and
  // +0.50 %, and the long-axis contours' apex (they reach beyond the apical
  // slice, so they replace the dome) is then the worse one: 0.193 mm,
  // Hausdorff 7.9 against 4.9 mm (recon/docs/limitations.md).
  phantoms::PhantomSpec spec;
  spec.family = "crescent-rv";
  spec.motion.frames = 1;
  spec.acquisition.slice_thickness_mm = 12;
  spec.long_axis.angles_deg = {0, 60, 120};
  const auto series = test_support::exact_series(spec);
  ReconParams sa = recon_params_from_json("paper", "paper"), lax = sa;
  sa.stack.long_axis = false;
  const auto r_sa = reconstruct_frame(series.contours, 0, sa);
  const auto r_lax = reconstruct_frame(series.contours, 0, lax);
  ASSERT_TRUE(test_support::is_closed_sphere(r_lax.mesh));
  EXPECT_EQ(r_lax.validity.genus, 0);
  const auto shape = series.truth.frame_shape(0);
  const auto truth_points = shape->surface_samples(1.0);
  auto distance = [&](const TriangleMesh& m) {
    return surface_distance_to_truth(
        m, [&](const Vector3d& x) { return shape->closest_surface_point(x).signed_distance_mm; },
        shape->distance_bound_mm(), truth_points, std::sqrt(3.0));
  };
  const auto d_sa = distance(r_sa.mesh), d_lax = distance(r_lax.mesh);
  RecordProperty("sa_only_mean_mm", std::to_string(d_sa.mean_mm));
  RecordProperty("sa_lax_mean_mm", std::to_string(d_lax.mean_mm));
  RecordProperty("sa_only_hausdorff_mm", std::to_string(d_sa.hausdorff_mm));
  RecordProperty("sa_lax_hausdorff_mm", std::to_string(d_lax.hausdorff_mm));
  EXPECT_LT(d_lax.mean_mm, 0.95 * d_sa.mean_mm);
  EXPECT_LT(d_lax.hausdorff_mm, 0.9 * d_sa.hausdorff_mm);
  const double truth = series.truth.frames[0].volume_ml;
  RecordProperty("sa_only_error_percent", std::to_string(100 * (r_sa.volume_ml / truth - 1)));
  RecordProperty("sa_lax_error_percent", std::to_string(100 * (r_lax.volume_ml / truth - 1)));
  EXPECT_LE(std::abs(r_lax.volume_ml - truth), std::abs(r_sa.volume_ml - truth));
}

TEST(LongAxisReconstruction, ShortAxisOnlyInputGivesTheSameSurface) {
  // With long_axis on but no long-axis contours, nothing changes: the same
  // vertices, bit for bit.
  const auto series = test_support::exact_series("crescent-rv");
  ReconParams off, on;
  off.stack.long_axis = false;
  const auto a = reconstruct_frame(series.contours, 0, off);
  const auto b = reconstruct_frame(series.contours, 0, on);
  ASSERT_EQ(a.mesh.vertices.size(), b.mesh.vertices.size());
  for (std::size_t i = 0; i < a.mesh.vertices.size(); ++i)
    ASSERT_EQ(a.mesh.vertices[i], b.mesh.vertices[i]);
  EXPECT_EQ(a.volume_ml, b.volume_ml);
}

TEST(BaseLandmarks, ValvePointsNearTheContoursBoundTheBaseFarOnesAreNamed) {
  // The U frame's LAX contour reaches 5 mm beyond the top circle (z = 20 to
  // its valve chord at 25). Two tricuspid points on the chord are used; a
  // pulmonary point 63.2 mm from the nearest drawn point is named in a warning and left out.
  Frame f = u_frame();
  Slice& lax = f.slices.back();
  for (const Vector3d& p : {Vector3d(-15, 0, 25), Vector3d(15, 0, 25)})
    lax.landmarks.push_back({"TRICUSPID_VALVE", patient_to_pixel(lax.geometry, p)});
  lax.landmarks.push_back({"PULMONARY_VALVE", patient_to_pixel(lax.geometry, Vector3d(0, 0, 85))});
  lax.landmarks.push_back({"APEX_POINT", patient_to_pixel(lax.geometry, Vector3d(0, 0, -10))});
  const ContourStack stack = build_stack(f, kRv, "u.json");
  ASSERT_EQ(stack.base_landmarks.size(), 2u);
  for (const auto& l : stack.base_landmarks) {
    EXPECT_EQ(l.name, "TRICUSPID_VALVE");
    EXPECT_NEAR(l.point.z(), 25, 1e-9);
  }
  bool named = false;
  for (const auto& w : stack.warnings)
    named = named || w.find(
                         "'u.json': frame 0, slice 'lax-u', landmark PULMONARY_VALVE: 63.2 mm "
                         "from every contour of group RV") == 0;
  EXPECT_TRUE(named);
  // Any group holding the landmarks' structure takes them; with another
  // structure named, none.
  EXPECT_EQ(build_stack(f, {"RV-RA", {"RA", "RV"}}, "u.json").base_landmarks.size(), 2u);
  StackParams other;
  other.base_landmarks_structure = "LV";
  EXPECT_TRUE(build_stack(f, kRv, "u.json", other).base_landmarks.empty());
}

TEST(BaseLandmarks, TheBaseStopsAtTheValvePoints) {
  // The base at z = 20 (metadata base_end "last"). One LAX section crosses
  // the circles, too few for the extension (two are needed): the flat cap
  // stands half a slice (5 mm) above the basal slice, and with valve points
  // 3 mm above it, at their height. The highest short-axis-derived point
  // (the LAX contour's own points aside) is the cap's.
  Frame f = u_frame();
  Slice& lax = f.slices.back();
  auto top = [&](const Frame& frame) {
    const auto sets = frame_point_sets(ContourSet{"u", {{"base_end", "last"}}, {frame}}, 0);
    double z = -1e300;
    for (std::size_t i = 0; i < sets.at(0).points.size(); ++i)
      if (sets[0].plane_of_point[i] != kLongAxisPointPlane) z = std::max(z, sets[0].points[i].z());
    return z;
  };
  EXPECT_NEAR(top(f), 25, 1e-6);
  for (const Vector3d& p : {Vector3d(-18, 0, 23), Vector3d(18, 0, 23)})
    lax.landmarks.push_back({"TRICUSPID_VALVE", patient_to_pixel(lax.geometry, p)});
  EXPECT_NEAR(top(f), 23, 1e-6);
}
