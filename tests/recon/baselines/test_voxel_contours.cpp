// The voxel-contours peer (recon/baselines/voxel_contours.h): VTK's contour
// stacking on analytic stacks, uneven slice spacing, and its parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "circle_stack.h"
#include "metrics/validity.h"
#include "phantom_series.h"
#include "recon/baselines/voxel_contours.h"
#include "rvbench/errors.h"
#include "scratch.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector2d;

namespace {

// Circles of radius r (mm) at the given positions along z.
Frame cylinder(double r, const std::vector<double>& z) {
  return test_support::circle_stack(std::vector<double>(z.size(), r), z);
}

}  // namespace

TEST(VoxelContours, ACylinderEndsAtItsEndContours) {
  // The filter closes the surface at the end contours (no half slab beyond
  // them, unlike disc summation): pi r^2 (z_last - z_first). Rounding the
  // points to the 0.5 mm grid moves the boundary by up to 0.35 mm, unbiased;
  // measured +0.10 %. Bound 0.5 %.
  const double r = 20, exact_ml = std::numbers::pi * r * r * 32 / 1000;
  const VoxelContoursResult even = voxel_contours_surface(cylinder(r, {0, 8, 16, 24, 32}), "c");
  EXPECT_FALSE(even.uneven_spacing);
  EXPECT_EQ(even.contoured_slices, 5);
  EXPECT_NEAR(even.volume_ml, exact_ml, 5e-3 * exact_ml);
  const MeshValidity v = check_validity(even.mesh);
  EXPECT_TRUE(v.valid()) << v.summary();
  EXPECT_EQ(v.genus, 0);
  // Every vertex on the cylinder or its end planes, within the grid's
  // half-diagonal (0.35 mm) and marching cubes' cut corners at the rims.
  for (const auto& p : even.mesh.vertices) {
    const double radial = std::hypot(p.x() - 100, p.y() - 100);
    const double off =
        std::min(std::abs(radial - r), std::min(std::abs(p.z()), std::abs(p.z() - 32)));
    EXPECT_LT(off, 1.0) << p.transpose();
  }
}

TEST(VoxelContours, ALeftOutSliceIsMappedBackThroughThePositions) {
  // Slice 16 left out: the filter sees four slices on z = 0..3; mapped back
  // through the positions the volume stays pi r^2 32 (integer z times the
  // median gap would give 24 mm of height, -25 %), and the result says so.
  const double r = 20, exact_ml = std::numbers::pi * r * r * 32 / 1000;
  const VoxelContoursResult gap = voxel_contours_surface(cylinder(r, {0, 8, 24, 32}), "c");
  EXPECT_TRUE(gap.uneven_spacing);
  ASSERT_FALSE(gap.warnings.empty());
  EXPECT_NE(gap.warnings.back().find("slice gaps from 8"), std::string::npos)
      << gap.warnings.back();
  EXPECT_NEAR(gap.volume_ml, exact_ml, 5e-3 * exact_ml);
  EXPECT_TRUE(check_validity(gap.mesh).valid());
}

TEST(VoxelContours, APhantomEllipsoidIsAClosedSurfaceNearTheTruth) {
  const auto series = test_support::exact_series("ellipsoid");
  const VoxelContoursResult r = voxel_contours_surface(series.contours.frames[0], "ellipsoid");
  const MeshValidity v = check_validity(r.mesh);
  EXPECT_TRUE(v.valid()) << v.summary();
  // The caps beyond the end contours are left out: below the truth
  // (measured -3.07 % on this ellipsoid at 8 mm). Bound: the measured value
  // plus or minus 0.5 points.
  const double truth = series.truth.frames[0].volume_ml;
  EXPECT_NEAR(100 * (r.volume_ml - truth) / truth, -3.07, 0.5);
  const auto shape = series.truth.frame_shape(0);
  double sum = 0;
  for (const auto& p : r.mesh.vertices)
    sum += std::abs(shape->closest_surface_point(p).signed_distance_mm);
  // Mean vertex distance measured 0.62 mm (the capped ends): bound 0.75.
  EXPECT_LT(sum / static_cast<double>(r.mesh.vertices.size()), 0.75);
}

TEST(VoxelContours, ParametersAndTooFewSlices) {
  VoxelContoursParams p;
  p.resolution_mm = 0;
  EXPECT_THROW(voxel_contours_surface(cylinder(20, {0, 8}), "c", p), InvalidInputError);
  p.resolution_mm = 0.5;
  p.structures.clear();
  EXPECT_THROW(voxel_contours_surface(cylinder(20, {0, 8}), "c", p), InvalidInputError);
  EXPECT_NE(test_support::invalid_input_message([] {
              voxel_contours_surface(cylinder(20, {0}), "c");
            }).find("fewer than two"),
            std::string::npos);
}
