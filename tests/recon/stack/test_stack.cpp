// The contour stack (recon/src/stack/stack.h): equation (1) with non-square
// pixels, re-orientation, resampling, and the errors it names.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "dense_contours.h"
#include "rvbench/errors.h"
#include "rvbench/image_geometry.h"
#include "rvbench/polygon.h"
#include "stack/stack.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// Three slices 8 mm apart along z; pixels 2 mm along the column direction
// (rows, PixelSpacing[0]) and 0.5 mm along the row direction (columns,
// PixelSpacing[1]). Each holds the pixel rectangle (10, 10)-(40, 40), drawn
// clockwise or counter-clockwise: 30 px x 0.5 mm by 30 px x 2 mm = 15 x 60 mm.
Frame rectangle_frame(bool clockwise) {
  Frame f;
  for (int k = 0; k < 3; ++k) {
    Slice s;
    s.id = std::string("s").append(std::to_string(k));
    s.geometry.image_position_patient = {5, -3, 8.0 * k};
    s.geometry.pixel_spacing = {2.0, 0.5};
    Contour c{"RV", {{10, 10}, {40, 10}, {40, 40}, {10, 40}}};
    if (clockwise) std::reverse(c.points_px.begin(), c.points_px.end());
    s.contours.push_back(c);
    f.slices.push_back(s);
  }
  return f;
}

const StructureGroup kRv{"RV", {"RV"}};

}  // namespace

TEST(Stack, NonSquarePixelsGiveTheAreaOfEquationOne) {
  const ContourStack stack = build_stack(rectangle_frame(false), kRv, "test");
  ASSERT_EQ(stack.layers.size(), 3u);
  EXPECT_NEAR(stack.normal.dot(Vector3d(0, 0, 1)), 1.0, 1e-12);
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& layer = stack.layers[k];
    EXPECT_NEAR(layer.position_mm, 8.0 * static_cast<double>(k), 1e-12);
    ASSERT_EQ(layer.measured.size(), 1u);
    // The drawn corners are kept: the area is exact (15 mm x 60 mm).
    EXPECT_NEAR(signed_area(layer.measured[0]), 900.0, 1e-9);
    // The first corner, pixel (10, 10), in patient space by equation (1):
    // S + X * 0.5 * 10 + Y * 2 * 10.
    const Vector3d expected =
        Vector3d(5, -3, 8.0 * static_cast<double>(k)) + Vector3d(5, 0, 0) + Vector3d(0, 20, 0);
    double nearest = 1e300;
    for (const auto& w : layer.measured[0])
      nearest = std::min(nearest, (stack.to_patient(w, layer.position_mm) - expected).norm());
    EXPECT_LT(nearest, 1e-9);
  }
}

TEST(Stack, ClockwiseContoursAreTurnedCounterClockwise) {
  const ContourStack ccw = build_stack(rectangle_frame(false), kRv, "test");
  const ContourStack cw = build_stack(rectangle_frame(true), kRv, "test");
  for (const auto* stack : {&ccw, &cw})
    for (const auto& layer : stack->layers) {
      EXPECT_GT(signed_area(layer.measured[0]), 0);
      EXPECT_GT(signed_area(layer.contours[0]), 0);
    }
}

TEST(Stack, ResamplingSpacesPointsByArcLength) {
  StackParams p;
  p.resample_spacing_mm = 1.5;
  const ContourStack stack = build_stack(rectangle_frame(false), kRv, "test", p);
  const Polygon2& c = stack.layers[0].contours[0];
  // A 150 mm perimeter at 1.5 mm: 100 points, each step at most the spacing
  // (chords across corners are shorter).
  EXPECT_NEAR(static_cast<double>(c.size()), 150.0 / 1.5, 1.0);
  for (std::size_t i = 0; i < c.size(); ++i)
    EXPECT_LE((c[(i + 1) % c.size()] - c[i]).norm(), 1.5 + 1e-9);
  // Resampling cuts each of the four corners by at most a right triangle
  // whose legs add up to one spacing: (1.5 mm)^2 / 8 each.
  EXPECT_NEAR(signed_area(c), 900.0, 4 * 1.5 * 1.5 / 8);
}

TEST(Stack, OtherStructuresAndOtherViewsAreLeftOut) {
  Frame f = rectangle_frame(false);
  f.slices[0].contours[0].structure = "LV";
  f.slices[1].view = SliceView::LongAxis;
  const ContourStack stack = build_stack(f, kRv, "test");
  ASSERT_EQ(stack.layers.size(), 1u);
  EXPECT_EQ(stack.layers[0].slice_id, "s2");
  EXPECT_TRUE(build_stack(f, StructureGroup{"PA", {"PA"}}, "test").layers.empty());
}

TEST(Stack, ErrorsNameTheSourceFrameAndSlice) {
  auto message = [](const Frame& f, const StackParams& p = {}) {
    try {
      build_stack(f, kRv, "file.json", p);
    } catch (const InvalidInputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  Frame tilted = rectangle_frame(false);
  const double a = 5 * std::numbers::pi / 180;
  tilted.slices[1].geometry.column_direction = Vector3d(0, std::cos(a), std::sin(a));
  const std::string t = message(tilted);
  EXPECT_NE(t.find("'file.json': frame 0, slice 's1'"), std::string::npos) << t;
  EXPECT_NE(t.find("not parallel"), std::string::npos) << t;
  // Within the tolerance it is accepted.
  StackParams wide;
  wide.parallel_tolerance_deg = 6;
  EXPECT_EQ(message(tilted, wide), "no error");

  Frame same_plane = rectangle_frame(false);
  same_plane.slices[2].geometry.image_position_patient =
      same_plane.slices[1].geometry.image_position_patient;
  EXPECT_NE(message(same_plane).find("lie in the same plane"), std::string::npos);

  Frame overlapping = rectangle_frame(false);
  overlapping.slices[0].contours.push_back({"RV", {{20, 20}, {50, 20}, {50, 50}, {20, 50}}});
  EXPECT_NE(message(overlapping).find("two overlapping RV contours"), std::string::npos);

  Frame degenerate = rectangle_frame(false);
  degenerate.slices[2].contours[0].points_px = {{10, 10}, {20, 20}, {30, 30}};
  const std::string d = message(degenerate);
  EXPECT_NE(d.find("slice 's2', contour 0 (RV)"), std::string::npos) << d;
}

TEST(Stack, AFigureEightIsReplacedByItsOutlineOrRejected) {
  // A bow tie: two triangles of 15 x 60 / 4 mm^2 each meeting at the centre.
  Frame f = rectangle_frame(false);
  f.slices[1].contours[0].points_px = {{10, 10}, {40, 40}, {40, 10}, {10, 40}};
  const ContourStack stack = build_stack(f, kRv, "test");
  ASSERT_EQ(stack.warnings.size(), 1u);
  EXPECT_NE(stack.warnings[0].find("slice 's1'"), std::string::npos);
  EXPECT_NE(stack.warnings[0].find("replaced by the outline"), std::string::npos);
  // The largest loop of the region it encloses: one triangle (225 mm^2),
  // traced on a 0.25 mm grid.
  EXPECT_NEAR(signed_area(stack.layers[1].measured[0]), 225.0, 0.02 * 225.0);
  StackParams strict;
  strict.repair_self_intersections = false;
  EXPECT_THROW(build_stack(f, kRv, "test", strict), InvalidInputError);
}

TEST(Stack, DenseContoursAreThinnedToTheMinimumPointSpacing) {
  // 20,000 points on each curve (0.005-0.01 mm apart): kept points are at
  // least min_point_spacing_mm apart, so at most perimeter / spacing of
  // them; every input point lies within that spacing of a kept one (the
  // radial-distance rule); the region is the D's within perimeter x d^2 / 48
  // mm^2 (d = 0.1 mm): the sagitta bound d^2 / 8R per unit length with R =
  // 6 mm, a third of the D's radius, which leaves room for its two corners
  // (at most d^2 / 2 each).
  const ContourSet set = test_support::dense_contour_set(test_support::DenseShape::D, 20000);
  const Frame& f = set.frames[0];
  StackParams params;
  const ContourStack stack = build_stack(f, kRv, "dense", params);
  ASSERT_EQ(stack.layers.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const Polygon2& kept = stack.layers[static_cast<std::size_t>(k)].measured.at(0);
    const double perimeter_mm = test_support::dense_perimeter(test_support::DenseShape::D, k);
    EXPECT_LE(static_cast<double>(kept.size()), perimeter_mm / params.min_point_spacing_mm + 1);
    EXPECT_GE(static_cast<double>(kept.size()), 0.5 * perimeter_mm / params.min_point_spacing_mm);
    for (std::size_t q = 0; q < kept.size(); ++q)
      EXPECT_GT((kept[(q + 1) % kept.size()] - kept[q]).norm(), params.min_point_spacing_mm);
    // The input in the stack's frame, as the stack computes it.
    const Slice& s = f.slices[static_cast<std::size_t>(k)];
    double worst = 0;
    for (std::size_t q = 0; q < s.contours[0].points_px.size(); q += 7) {
      const Vector3d d = pixel_to_patient(s.geometry, s.contours[0].points_px[q]) - stack.origin;
      const Vector2d w(d.dot(stack.u), d.dot(stack.v));
      double nearest = std::numeric_limits<double>::infinity();
      for (const auto& p : kept) nearest = std::min(nearest, (p - w).norm());
      worst = std::max(worst, nearest);
    }
    EXPECT_LE(worst, params.min_point_spacing_mm + 1e-9) << "slice " << k;
    const double a = test_support::kDenseSemiAxes[k][0];
    const double exact_mm2 = std::numbers::pi * a * a / 2;
    EXPECT_NEAR(std::abs(signed_area(kept)), exact_mm2, perimeter_mm * 0.1 * 0.1 / (8 * 6.0));
  }
  // 0 keeps every distinct point (the duplicate tolerance still applies).
  params.min_point_spacing_mm = 0;
  EXPECT_EQ(build_stack(f, kRv, "dense", params).layers[0].measured[0].size(), 20000u);
  params.min_point_spacing_mm = -1;
  EXPECT_THROW(build_stack(f, kRv, "dense", params), InvalidInputError);
}
