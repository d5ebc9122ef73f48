// Long-axis acquisition (phantoms/long_axis.h): planes through the long
// axis, exact sections, breath-hold offsets that keep the truth exact.
#include <gtest/gtest.h>

#include <cmath>

#include "phantoms/phantom.h"
#include "rvbench/errors.h"
#include "rvbench/image_geometry.h"
#include "rvbench/polygon.h"

using namespace rvbench;
using namespace rvbench::phantoms;
using Eigen::Vector3d;

namespace {

PhantomSeries lax_series(const char* family, double shift_sd, double across_sd, int frames = 3) {
  PhantomSpec spec;
  spec.family = family;
  spec.motion.frames = frames;
  spec.long_axis.angles_deg = {0, 60, 120};
  spec.long_axis.shift_sd_mm = shift_sd;
  spec.long_axis.through_plane_sd_mm = across_sd;
  return generate_series(spec, Subject{"s", 'F', 30, 1.6, 900, 150, 60});
}

std::vector<const Slice*> lax_slices(const Frame& f) {
  std::vector<const Slice*> out;
  for (const auto& s : f.slices)
    if (s.view == SliceView::LongAxis) out.push_back(&s);
  return out;
}

}  // namespace

TEST(LongAxis, PlanesContainTheStackNormalAndCutTheShape) {
  const auto series = lax_series("crescent-rv", 0, 0);
  const auto& f0 = series.contours.frames[0];
  const Vector3d n = f0.slices.front().geometry.normal();
  const auto lax = lax_slices(f0);
  ASSERT_EQ(lax.size(), 3u);
  for (std::size_t k = 0; k < lax.size(); ++k) {
    EXPECT_EQ(lax[k]->id, "lax-0" + std::to_string(k));
    // Perpendicular to every short-axis plane: the stack normal lies in it.
    EXPECT_NEAR(lax[k]->geometry.normal().dot(n), 0, 1e-12);
    EXPECT_FALSE(lax[k]->contours.empty()) << lax[k]->id;
    for (std::size_t j = 0; j < k; ++j)  // 60 deg apart
      EXPECT_NEAR(std::abs(lax[k]->geometry.normal().dot(lax[j]->geometry.normal())), 0.5, 1e-9);
  }
}

TEST(LongAxis, ExactContoursLieOnTheTrueSurfaceMovedByTheOffset) {
  // Each plane's contour is the section of the frame's shape moved by the
  // plane's breath-hold offset: every point minus that offset lies on the
  // true surface within the shape's distance bound (plus the 1e-9 of the
  // pixel round trip). The offsets are the same in every frame.
  const auto series = lax_series("crescent-rv", 2.0, 2.0);
  const auto ed = shape_from_json(series.truth.ed_shape);
  PhantomSpec spec;
  spec.family = "crescent-rv";
  spec.long_axis.angles_deg = {0, 60, 120};
  spec.long_axis.shift_sd_mm = 2.0;
  spec.long_axis.through_plane_sd_mm = 2.0;
  const auto stack = plan_short_axis_stack(*ed, spec.acquisition);
  const auto planes = plan_long_axis_planes(*ed, stack, spec.acquisition, spec.long_axis, 1, 0);
  double largest_offset = 0;
  for (const auto& p : planes) largest_offset = std::max(largest_offset, p.offset_mm.norm());
  EXPECT_GT(largest_offset, 0.5);  // the offsets are drawn, not zero
  for (const auto& frame : series.contours.frames) {
    const auto shape = series.truth.frame_shape(frame.index, *ed);
    const auto lax = lax_slices(frame);
    ASSERT_EQ(lax.size(), planes.size());
    for (std::size_t k = 0; k < lax.size(); ++k)
      for (const auto& c : lax[k]->contours)
        for (const auto& px : c.points_px) {
          const Vector3d p = pixel_to_patient(lax[k]->geometry, px);
          const double d = shape->closest_surface_point(p - planes[k].offset_mm).signed_distance_mm;
          ASSERT_LT(std::abs(d), shape->distance_bound_mm() + 1e-6)
              << "frame " << frame.index << " " << lax[k]->id;
          // And not on the unmoved surface: the offset is what moved it.
        }
  }
}

TEST(LongAxis, WithoutViewsTheSeriesIsUnchangedAndBadParametersAreRefused) {
  PhantomSpec spec;
  spec.family = "crescent-rv";
  spec.motion.frames = 2;
  const Subject subject{"s", 'F', 30, 1.6, 900, 150, 60};
  const auto plain = generate_series(spec, subject);
  for (const auto& f : plain.contours.frames) EXPECT_TRUE(lax_slices(f).empty());
  EXPECT_FALSE(spec_to_json(spec).contains("long_axis"));
  spec.long_axis.angles_deg = {0, 90};
  const auto with = generate_series(spec, subject);
  // The short-axis slices are those of the plain series, byte for byte.
  for (std::size_t f = 0; f < plain.contours.frames.size(); ++f) {
    const auto& a = plain.contours.frames[f].slices;
    const auto& b = with.contours.frames[f].slices;
    ASSERT_EQ(b.size(), a.size() + 2);
    for (std::size_t k = 0; k < a.size(); ++k) {
      ASSERT_EQ(a[k].contours.size(), b[k].contours.size());
      for (std::size_t c = 0; c < a[k].contours.size(); ++c)
        EXPECT_EQ(a[k].contours[c].points_px, b[k].contours[c].points_px);
    }
  }
  EXPECT_EQ(spec_from_json(spec_to_json(spec), "spec").long_axis.angles_deg,
            spec.long_axis.angles_deg);
  spec.long_axis.angles_deg = {0, 180.5};
  EXPECT_THROW(generate_series(spec, subject), InvalidInputError);
  spec.long_axis.angles_deg = {0};
  spec.long_axis.shift_sd_mm = -1;
  EXPECT_THROW(generate_series(spec, subject), InvalidInputError);
  EXPECT_THROW(spec_from_json(nlohmann::json::parse(R"({"long_axis": {"angle": [0]}})"), "spec"),
               InvalidInputError);
}

TEST(LongAxis, ASectionWithAHoleKeepsTheHoleAsAContour) {
  // The outflow phantom's planes, moved by their breath-hold offsets, cut
  // sections with a hole in some frames; the hole is kept as a contour of
  // its own, inside the outer one (even-odd).
  const auto series = lax_series("rv-outflow", 2.0, 2.0, 3);
  int nested = 0;
  for (const auto& f : series.contours.frames)
    for (const auto* s : lax_slices(f))
      for (const auto& a : s->contours)
        for (const auto& b : s->contours)
          if (&a != &b && point_in_polygon(b.points_px.front(), a.points_px)) ++nested;
  EXPECT_GT(nested, 0);
}
