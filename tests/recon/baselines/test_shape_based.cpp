// The shape-based interpolation peer (recon/baselines/shape_based.h) on
// stacks whose interpolated surface is known exactly: a circle's signed
// distance is |p - c| - r, so linear interpolation between two concentric
// circles of radii r0 and r1 gives the cone frustum between them.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "circle_stack.h"
#include "metrics/validity.h"
#include "phantom_series.h"
#include "recon/baselines/shape_based.h"
#include "rvbench/errors.h"
#include "scratch.h"

using namespace rvbench;
using namespace rvbench::recon;

namespace {

constexpr double kPi = std::numbers::pi;

Frame circles(const std::vector<double>& r, const std::vector<double>& z) {
  return test_support::circle_stack(r, z);
}

double frustum_ml(double r0, double r1, double h) {
  return kPi * h * (r0 * r0 + r0 * r1 + r1 * r1) / 3 / 1000;
}

// Marching cubes on a 0.5 mm grid cuts a circle of radius 20 mm by chords
// and the contour polygons (0.25 mm sides) lie inside the circle: both
// shrink the volume by well under 0.1 % (measured below); bound 0.3 %.
constexpr double kGridTolerance = 3e-3;

}  // namespace

TEST(ShapeBased, ACylinderIsExtrudedHalfASliceBeyondEachEnd) {
  const double r = 20;
  const ShapeBasedResult half =
      shape_based_surface(circles({r, r, r, r, r}, {0, 8, 16, 24, 32}), "c");
  const double exact = kPi * r * r * (32 + 8) / 1000;  // disc summation's convention
  EXPECT_NEAR(half.volume_ml, exact, kGridTolerance * exact);
  const MeshValidity v = check_validity(half.mesh);
  EXPECT_TRUE(v.valid()) << v.summary();
  EXPECT_EQ(v.genus, 0);
  EXPECT_EQ(half.contoured_slices, 5);
  // The caps lie half a gap beyond the end contours (moved by the 5e-3 mm
  // that keeps samples off the level set).
  double zmin = 1e9, zmax = -1e9;
  for (const auto& p : half.mesh.vertices) {
    zmin = std::min(zmin, p.z());
    zmax = std::max(zmax, p.z());
  }
  EXPECT_NEAR(zmin, -4, 0.01);
  EXPECT_NEAR(zmax, 36, 0.01);

  ShapeBasedParams flat;
  flat.end_extension_slices = 0;
  const ShapeBasedResult ends =
      shape_based_surface(circles({r, r, r, r, r}, {0, 8, 16, 24, 32}), "c", flat);
  const double exact_ends = kPi * r * r * 32 / 1000;
  EXPECT_NEAR(ends.volume_ml, exact_ends, kGridTolerance * exact_ends);
  EXPECT_TRUE(check_validity(ends.mesh).valid());
}

TEST(ShapeBased, LinearRadiiGiveConeFrustaAndALeftOutSliceChangesNothing) {
  // Radii 10, 20, 30 mm at z 0, 10, 20: two frusta, exact under linear
  // interpolation of the distance images; with no extension beyond the ends.
  ShapeBasedParams p;
  p.end_extension_slices = 0;
  const double exact = frustum_ml(10, 20, 10) + frustum_ml(20, 30, 10);
  const ShapeBasedResult all = shape_based_surface(circles({10, 20, 30}, {0, 10, 20}), "c", p);
  EXPECT_NEAR(all.volume_ml, exact, kGridTolerance * exact);
  // The middle slice left out: one frustum from 10 to 30 mm, the same cone.
  const ShapeBasedResult gap = shape_based_surface(circles({10, 30}, {0, 20}), "c", p);
  EXPECT_NEAR(gap.volume_ml, exact, kGridTolerance * exact);
  // Uneven gaps: radii 10, 15, 30 at z 0, 5, 20 lie on the same cone.
  const ShapeBasedResult uneven = shape_based_surface(circles({10, 15, 30}, {0, 5, 20}), "c", p);
  EXPECT_NEAR(uneven.volume_ml, exact, kGridTolerance * exact);
  EXPECT_TRUE(check_validity(uneven.mesh).valid()) << check_validity(uneven.mesh).summary();
}

TEST(ShapeBased, APhantomEllipsoidIsAClosedSurfaceNearTheTruth) {
  const auto series = test_support::exact_series("ellipsoid");
  const ShapeBasedResult r = shape_based_surface(series.contours.frames[0], "ellipsoid");
  const MeshValidity v = check_validity(r.mesh);
  EXPECT_TRUE(v.closed() && v.manifold() && v.oriented() && v.outward) << v.summary();
  EXPECT_EQ(v.genus, 0);
  // Half a slab beyond the end contours and linear interpolation between
  // them: close to the truth (measured -0.28 % at 8 mm on the study's
  // 150 mL ellipsoid); bound 2 %.
  const double truth = series.truth.frames[0].volume_ml;
  EXPECT_NEAR(r.volume_ml, truth, 0.02 * truth);
  const auto shape = series.truth.frame_shape(0);
  double sum = 0;
  for (const auto& q : r.mesh.vertices)
    sum += std::abs(shape->closest_surface_point(q).signed_distance_mm);
  EXPECT_LT(sum / static_cast<double>(r.mesh.vertices.size()), 1.0);
}

TEST(ShapeBased, ParametersTooFewSlicesAndTooLargeAGrid) {
  ShapeBasedParams p;
  p.resolution_mm = 0;
  EXPECT_THROW(shape_based_surface(circles({20, 20}, {0, 8}), "c", p), InvalidInputError);
  p = {};
  p.end_extension_slices = -0.1;
  EXPECT_THROW(shape_based_surface(circles({20, 20}, {0, 8}), "c", p), InvalidInputError);
  p = {};
  p.structures.clear();
  EXPECT_THROW(shape_based_surface(circles({20, 20}, {0, 8}), "c", p), InvalidInputError);
  EXPECT_NE(test_support::invalid_input_message([] {
              shape_based_surface(circles({20}, {0}), "c");
            }).find("fewer than two"),
            std::string::npos);
  p = {};
  p.resolution_mm = 0.01;
  EXPECT_NE(test_support::invalid_input_message([&] {
              shape_based_surface(circles({20, 20}, {0, 8}), "c", p);
            }).find("coarser"),
            std::string::npos);
}
