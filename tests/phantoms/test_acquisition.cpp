// Simulated acquisition: equation (1) order, contour areas, disc summation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "phantoms/acquisition.h"
#include "phantoms/noise.h"
#include "phantoms/shapes.h"
#include "recon/baselines/disc_summation.h"
#include "rvbench/errors.h"
#include "rvbench/image_geometry.h"
#include "rvbench/polygon.h"

using namespace rvbench;
using namespace rvbench::phantoms;
using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

namespace {
Plane plane_of(const SliceGeometry& g, double depth = 0) {
  Plane p;
  p.normal = g.normal();
  p.origin = g.image_position_patient + depth * p.normal;
  p.u = g.row_direction;
  p.v = g.column_direction;
  return p;
}
}  // namespace

TEST(Acquisition, ExactContourAreasMatchExactSectionAreas) {
  // Every exact-mode contour's area within 0.1 % of the exact section area,
  // at the paper's resolution, for all analytic families.
  AcquisitionParams acq;  // 8 mm, 1.46 mm pixels
  for (const auto& family : {"ellipsoid", "truncated-ellipsoid", "crescent-rv", "rv-outflow"}) {
    const auto shape = make_shape(family);
    const auto stack = plan_short_axis_stack(*shape, acq);
    const auto slices = acquire_contours(*shape, stack, acq);
    int contoured = 0;
    for (const auto& s : slices) {
      double area = 0;
      for (const auto& c : s.contours) area += recon::contour_area_mm2(c, s.geometry);
      const double exact = shape->section_area_mm2(plane_of(s.geometry));
      if (exact > 1.0) ++contoured;
      EXPECT_NEAR(area, exact, 1e-3 * exact + 1e-9) << family << " slice " << s.id;
    }
    EXPECT_GE(contoured, 8) << family;
  }
}

TEST(Acquisition, RasterisedAreasStayWithinPixelAndSlabBound) {
  // The traced 50 % iso-line of the slab-averaged coverage against the
  // mid-plane section. Where the boundary moves monotonically through the
  // slab, the 50 % line is the mid-plane's (the median of a monotone
  // function over a symmetric interval is its middle value); what remains
  // is (a) the slab's second-order term |(A(s + t/2) + A(s - t/2)) / 2 -
  // A(s)| where it is not (the apical tip, the caps), and (b) the sub-pixel
  // tracing: linear interpolation of the box-filtered edge moves a boundary
  // point by a fraction of a pixel on a curved edge, bounded here by a
  // quarter pixel over the perimeter P. Measured on the crescent: 0.4-1.9 %
  // of the section below it mid-ventricle (0.02-0.2 mm of boundary offset),
  // at most half the bound on every slice of at least 50 mm^2 but the apical
  // tip (66 mm^2 of section, 0.78 of its bound: the shape ends in its slab).
  AcquisitionParams acq;
  acq.mode = ContourMode::Rasterised;
  const auto shape = make_crescent_rv({});
  const auto stack = plan_short_axis_stack(*shape, acq);
  const auto slices = acquire_contours(*shape, stack, acq);
  const double pixel = std::max(acq.pixel_spacing_mm[0], acq.pixel_spacing_mm[1]);
  int checked = 0;
  for (const auto& s : slices) {
    const double mid = shape->section_area_mm2(plane_of(s.geometry));
    if (mid < 50) continue;  // tiny apical sections: dominated by the slab term
    const double up = shape->section_area_mm2(plane_of(s.geometry, acq.slice_thickness_mm / 2));
    const double down = shape->section_area_mm2(plane_of(s.geometry, -acq.slice_thickness_mm / 2));
    double perimeter = 0;
    for (const auto& l : shape->section(plane_of(s.geometry), 0.5))
      for (std::size_t i = 0; i < l.points.size(); ++i)
        perimeter += (l.points[(i + 1) % l.points.size()] - l.points[i]).norm();
    double area = 0;
    for (const auto& c : s.contours) area += recon::contour_area_mm2(c, s.geometry);
    const double bound = std::abs(0.5 * (up + down) - mid) + perimeter * pixel / 4;
    EXPECT_NEAR(area, mid, bound) << s.id;
    ++checked;
  }
  EXPECT_GE(checked, 6);
}

TEST(Acquisition, DiscSummationOfEllipsoidAtMidpointsMatchesFormula) {
  // (4/3) pi a b c (1 + h^2 / (8 c^2)) for slices at interval midpoints
  // (REFERENCE-VALUES.md); 2c/h = 9 intervals, so the midpoint rule is exact
  // for the quadratic area profile. Tolerance 1e-5: polygon chordal deficit
  // at 0.05 mm point spacing.
  const double a = 30, b = 25, c = 45, h = 10;
  const auto shape = make_ellipsoid({Vector3d(a, b, c), {}});
  AcquisitionParams acq;
  acq.slice_thickness_mm = h;
  acq.contour_spacing_mm = 0.05;
  const auto stack = plan_short_axis_stack(*shape, acq);
  Frame frame;
  frame.slices = acquire_contours(*shape, stack, acq);
  const auto ds = recon::disc_summation_volume(frame);
  const double expected = 4.0 / 3.0 * kPi * a * b * c * (1 + h * h / (8 * c * c)) / 1000.0;
  EXPECT_NEAR(ds.slice_spacing_mm, h, 1e-9);
  EXPECT_NEAR(ds.volume_ml, expected, 1e-5 * expected);
}

TEST(Acquisition, ObliqueStackAndNonSquarePixelsRoundTrip) {
  AcquisitionParams acq;
  acq.pixel_spacing_mm = {1.2, 1.7};
  acq.stack_tilt_deg = 20;
  const auto shape = make_crescent_rv({});
  const auto stack = plan_short_axis_stack(*shape, acq);
  const auto slices = acquire_contours(*shape, stack, acq);
  for (const auto& s : slices)
    for (const auto& c : s.contours)
      for (const auto& px : c.points_px) {
        const Vector3d p = pixel_to_patient(s.geometry, px);
        // Every contour point lies on the true surface (exact mode); corners on
        // creases are resolved to within the stated distance bound.
        EXPECT_LT(std::abs(shape->closest_surface_point(p).signed_distance_mm),
                  shape->distance_bound_mm() + 1e-6);
      }
}

TEST(Acquisition, BadParametersAreRejected) {
  const auto shape = make_ellipsoid({});
  AcquisitionParams acq;
  acq.stack_offset_mm = 500;  // every slice beyond the apex
  EXPECT_THROW(plan_short_axis_stack(*shape, acq), InvalidInputError);
  acq = {};
  acq.slice_thickness_mm = 0;
  EXPECT_THROW(plan_short_axis_stack(*shape, acq), InvalidInputError);
  acq = {};
  acq.pixel_spacing_mm = {1.0, -1.0};
  EXPECT_THROW(plan_short_axis_stack(*shape, acq), InvalidInputError);
  acq = {};
  acq.rows = acq.columns = 16;  // the shape leaves a 16 x 16 matrix
  const auto stack = plan_short_axis_stack(*shape, acq);
  EXPECT_THROW(acquire_contours(*shape, stack, acq), AlgorithmError);
}

TEST(Noise, RadialPerturbationHasTheRequestedSD) {
  const auto shape = make_ellipsoid({Vector3d(30, 30, 45), {}});
  AcquisitionParams acq;
  const auto stack = plan_short_axis_stack(*shape, acq);
  const auto clean = acquire_contours(*shape, stack, acq);
  ObserverNoiseParams noise;
  noise.radial_sd_mm = 1.5;
  double sum2 = 0;
  std::size_t n = 0;
  for (int frame = 0; frame < 40; ++frame) {
    auto noisy = clean;
    apply_observer_noise(noisy, noise, 99, 0, frame);
    for (std::size_t s = 0; s < clean.size(); ++s)
      for (std::size_t c = 0; c < clean[s].contours.size(); ++c) {
        const auto& a = clean[s].contours[c].points_px;
        const auto& b = noisy[s].contours[c].points_px;
        // Sample one point per contour: displacements along a contour are correlated.
        const Eigen::Vector2d d =
            (b[0] - a[0])
                .cwiseProduct(Eigen::Vector2d(acq.pixel_spacing_mm[1], acq.pixel_spacing_mm[0]));
        sum2 += d.squaredNorm();
        ++n;
      }
  }
  // Each displacement is N(0, sd^2) along the normal. With n ~ 400 samples the
  // RMS estimate has relative SE ~ 1/sqrt(2n) ~ 3.5 %; allow 15 %.
  EXPECT_NEAR(std::sqrt(sum2 / n), noise.radial_sd_mm, 0.15 * noise.radial_sd_mm);
}

TEST(Noise, ShiftIsPerSliceAndSameInEveryFrame) {
  const auto shape = make_ellipsoid({});
  AcquisitionParams acq;
  const auto stack = plan_short_axis_stack(*shape, acq);
  const auto clean = acquire_contours(*shape, stack, acq);
  ObserverNoiseParams noise;
  noise.shift_sd_mm = 2.0;
  auto f0 = clean, f1 = clean;
  apply_observer_noise(f0, noise, 5, 0, 0);
  apply_observer_noise(f1, noise, 5, 0, 1);
  for (std::size_t s = 0; s < clean.size(); ++s)
    if (!clean[s].contours.empty()) {
      EXPECT_EQ(f0[s].contours[0].points_px[3], f1[s].contours[0].points_px[3]);
      EXPECT_NE(f0[s].contours[0].points_px[3], clean[s].contours[0].points_px[3]);
    }
  ObserverNoiseParams bad;
  bad.basal_drop_probability = 1.5;
  auto copy = clean;
  EXPECT_THROW(apply_observer_noise(copy, bad, 1, 0, 0), InvalidInputError);
}

TEST(Noise, TwoRegionsOfOneStructureStayApart) {
  // The RV with outflow tract cuts some short-axis slices in two RV regions
  // a few mm apart. The paper cohort's observer noise (0.8 mm radial, 0.8 mm
  // bias) moved them into each other on 6 of 60 noisy method-comparison
  // frames; an observer keeps them apart, and so must the noise model.
  const auto shape = make_shape("rv-outflow", nlohmann::json::object());
  int pairs = 0;
  for (double slice_mm : {5.0, 8.0, 10.0, 12.0}) {
    AcquisitionParams acq;
    acq.slice_thickness_mm = slice_mm;
    const auto stack = plan_short_axis_stack(*shape, acq);
    const auto clean = acquire_contours(*shape, stack, acq);
    ObserverNoiseParams noise;
    noise.radial_sd_mm = 0.8;
    noise.bias_sd_mm = 0.8;
    for (int subject = 0; subject < 10; ++subject) {
      auto slices = clean;
      apply_observer_noise(slices, noise, 11, subject, 0);
      for (const auto& s : slices) {
        const Eigen::Vector2d px(s.geometry.pixel_spacing[1], s.geometry.pixel_spacing[0]);
        for (std::size_t a = 0; a < s.contours.size(); ++a)
          for (std::size_t b = a + 1; b < s.contours.size(); ++b) {
            Polygon2 pa, pb;
            for (const auto& q : s.contours[a].points_px) pa.push_back(q.cwiseProduct(px));
            for (const auto& q : s.contours[b].points_px) pb.push_back(q.cwiseProduct(px));
            ++pairs;
            EXPECT_FALSE(regions_overlap(pa, pb))
                << slice_mm << " mm, subject " << subject << ", slice " << s.id;
          }
      }
    }
  }
  EXPECT_GT(pairs, 0);  // the shape does give slices with two regions
}
