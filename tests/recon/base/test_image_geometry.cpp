// Equation (1): the PixelSpacing order shows only with non-square pixels.
#include <gtest/gtest.h>

#include "rvbench/image_geometry.h"

using namespace rvbench;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {
SliceGeometry oblique() {
  SliceGeometry g;
  g.image_position_patient = {-151.54, -183.64, -33.49};
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  g.row_direction = R.col(0);
  g.column_direction = R.col(1);
  g.pixel_spacing = {1.2, 1.9};  // rows 1.2 mm apart (along Y), columns 1.9 mm apart (along X)
  return g;
}
}  // namespace

TEST(ImageGeometry, PixelSpacingOrderIsDicom) {
  const SliceGeometry g = oblique();
  // One step in i (next column) moves along X by the column spacing, PixelSpacing[1].
  const Vector3d di = pixel_to_patient(g, {1, 0}) - pixel_to_patient(g, {0, 0});
  const Vector3d dj = pixel_to_patient(g, {0, 1}) - pixel_to_patient(g, {0, 0});
  EXPECT_NEAR((di - g.row_direction * 1.9).norm(), 0.0, 1e-12);
  EXPECT_NEAR((dj - g.column_direction * 1.2).norm(), 0.0, 1e-12);
}

TEST(ImageGeometry, RoundTripWithin1e9mm) {
  const SliceGeometry g = oblique();
  for (const Vector2d& ij :
       {Vector2d(0, 0), Vector2d(12.25, 200.5), Vector2d(255, 3), Vector2d(-4, 77.125)}) {
    const Vector3d p = pixel_to_patient(g, ij);
    EXPECT_NEAR(distance_from_plane(g, p), 0.0, 1e-9);
    const Vector2d back = patient_to_pixel(g, p);
    EXPECT_NEAR((pixel_to_patient(g, back) - p).norm(), 0.0, 1e-9);
    EXPECT_NEAR((back - ij).norm(), 0.0, 1e-9);
  }
}
